// Tests for algorithms/nn/gaussian_ensemble.h: the NLL gradient with learned soft log-variance
// bounds against a double finite-difference reference, fitting a heteroscedastic function,
// sampling, per-column members, scaler, and determinism.
#include "algorithms/models/gaussian_ensemble.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "engine/core/rng.h"
#include "tests/algorithms/nn/reference_mlp.h"

namespace im3hrl::algorithms::models {
namespace {

using nn::testing::FiniteDifferences;
using nn::testing::MaxScaledError;
using nn::testing::ReferenceForward;

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng, double lo = -1, double hi = 1) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(lo, hi));
  return m;
}

double SoftplusD(double x) { return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))); }

// The loss of docs/im3hrl.md for one member, in double, as a function of the
// member's flat parameters and the bounds [maxlv; minlv].
double ReferenceLoss(const nn::MlpConfig& shape, const Eigen::VectorXd& params,
                     const Eigen::VectorXd& bounds, const Eigen::MatrixXd& x,
                     const Eigen::MatrixXd& y, const std::vector<double>& decay) {
  const int s = static_cast<int>(y.rows());
  const Eigen::MatrixXd out = ReferenceForward(shape, params, x);
  double sum = 0;
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    for (int i = 0; i < s; ++i) {
      const double max_lv = bounds[i], min_lv = bounds[s + i];
      double lv = max_lv - SoftplusD(max_lv - out(s + i, j));
      lv = min_lv + SoftplusD(lv - min_lv);
      const double e = out(i, j) - y(i, j);
      sum += e * e * std::exp(-lv) + lv;
    }
  }
  double loss = sum / (static_cast<double>(s) * y.cols());
  Eigen::Index offset = 0;
  for (size_t l = 0; l + 1 < shape.widths.size(); ++l) {
    const Eigen::Index w = Eigen::Index{shape.widths[l]} * shape.widths[l + 1];
    if (!decay.empty()) loss += decay[l] * params.segment(offset, w).squaredNorm() / 2;
    offset += w + shape.widths[l + 1];
  }
  return loss;
}

GaussianEnsembleConfig SmallConfig() {
  GaussianEnsembleConfig config;
  config.members = 2;
  config.hidden_units = {6, 5};
  return config;
}

// Bounds are set near the raw outputs (maxlv 0.2, minlv −0.6) so that both softplus clamps are
// in their curved range and every term of the chain rule matters. Weight decay is on.
TEST(GaussianEnsembleTest, NllGradientsIncludingBoundsMatchDoubleFiniteDifferences) {
  GaussianEnsembleConfig config = SmallConfig();
  config.weight_decay = {0.01, 0.02, 0.03};
  engine::Rng rng(3, "ensemble_gradient_test");
  GaussianEnsemble ensemble(config, 2, 1, rng);
  ensemble.bounds() << 0.2f, 0.3f, -0.6f, -0.5f;
  for (int l = 0; l < 3; ++l) {
    ensemble.member(1).bias(l) = Uniform(ensemble.member(1).bias(l).size(), 1, rng, -0.5, 0.5);
  }
  const Eigen::MatrixXf x = Uniform(3, 5, rng, -2, 2);
  const Eigen::MatrixXf y = Uniform(2, 5, rng);
  ensemble.ZeroGradients();
  const double nll = ensemble.AccumulateGradients(1, x, y);

  const nn::MlpConfig& shape = ensemble.member(1).config();
  const Eigen::VectorXd params = ensemble.member(1).params().cast<double>();
  const Eigen::VectorXd bounds = ensemble.bounds().cast<double>();
  const Eigen::MatrixXd xd = x.cast<double>(), yd = y.cast<double>();
  EXPECT_NEAR(nll, ReferenceLoss(shape, params, bounds, xd, yd, {}), 1e-5);
  const Eigen::VectorXd fd_params = FiniteDifferences(
      [&](const Eigen::VectorXd& p) {
        return ReferenceLoss(shape, p, bounds, xd, yd, config.weight_decay);
      },
      params);
  EXPECT_LT(MaxScaledError(ensemble.member(1).grads().cast<double>(), fd_params), 1e-4);
  const Eigen::VectorXd fd_bounds = FiniteDifferences(
      [&](const Eigen::VectorXd& b) {
        return ReferenceLoss(shape, params, b, xd, yd, config.weight_decay);
      },
      bounds);
  EXPECT_LT(MaxScaledError(ensemble.bound_grads().cast<double>(), fd_bounds), 1e-4);
  EXPECT_GT(ensemble.bound_grads().cwiseAbs().minCoeff(), 1e-3f);     // the bounds are active
  EXPECT_EQ(ensemble.member(0).grads().cwiseAbs().maxCoeff(), 0.0f);  // other members untouched

  // The 0.01·Σmaxlv − 0.01·Σminlv penalty adds exactly ±0.01.
  const Eigen::VectorXf before = ensemble.bound_grads();
  ensemble.AddBoundPenaltyGradient();
  EXPECT_NEAR(ensemble.bound_grads()[0] - before[0], 0.01f, 1e-7f);
  EXPECT_NEAR(ensemble.bound_grads()[3] - before[3], -0.01f, 1e-7f);
}

// A noisy, heteroscedastic 1-D system: Δs = 0.5·sin(3s) + 0.3·a + σ(s)·ε with σ rising linearly
// from 0.02 at s = −1 to 0.10 at s = 1. After training, (a) each member's mean tracks the
// noise-free function — holdout MSE below 1.5× the average noise variance (0.0041) — and
// (b) the predicted σ tracks the true σ: within ±35 % at s = −0.8, 0 and 0.8, a range that
// a homoscedastic model (one σ for all s, off by 2.3× at the ends) cannot meet.
TEST(GaussianEnsembleTest, FitsANoisyFunctionAndItsVarianceTracksTheNoiseLevel) {
  engine::Rng rng(7, "ensemble_fit_test");
  auto sigma = [](double s) { return 0.02 + 0.08 * (s + 1) / 2; };
  auto make = [&](int n) {
    TransitionSet data{Uniform(1, n, rng), Uniform(1, n, rng), Eigen::MatrixXf(1, n)};
    for (int j = 0; j < n; ++j) {
      const double s = data.state(0, j);
      data.next_state(0, j) = static_cast<float>(s + 0.5 * std::sin(3 * s) +
                                                 0.3 * data.action(0, j) + sigma(s) * rng.Normal());
    }
    return data;
  };
  const TransitionSet train = make(4000);
  const TransitionSet holdout = make(1000);
  GaussianEnsembleConfig config;
  config.members = 2;
  config.hidden_units = {32, 32};
  config.learning_rate = 3e-3;
  GaussianEnsemble ensemble(config, 1, 1, rng);
  ensemble.Train(train, EnsembleTrainOptions{60, 64, 0}, rng);

  double noise_variance = 0;
  for (int j = 0; j < holdout.size(); ++j)
    noise_variance += std::pow(sigma(holdout.state(0, j)), 2);
  noise_variance /= holdout.size();
  Eigen::MatrixXf state(1, 3), action = Eigen::MatrixXf::Zero(1, 3), mean(1, 3), logvar(1, 3);
  state << -0.8f, 0.0f, 0.8f;
  for (int m = 0; m < 2; ++m) {
    // The holdout MSE includes the irreducible noise (×1.0); the model error adds the rest.
    EXPECT_LT(ensemble.HoldoutMse(m, holdout), 1.5 * noise_variance) << "member " << m;
    ensemble.PredictDelta(m, state, action, mean, logvar);
    for (int k = 0; k < 3; ++k) {
      const double predicted = std::exp(0.5 * logvar(0, k));
      const double truth = sigma(state(0, k));
      EXPECT_NEAR(predicted / truth, 1.0, 0.35) << "member " << m << " at s = " << state(0, k);
      EXPECT_NEAR(mean(0, k), 0.5 * std::sin(3 * state(0, k)), 0.05);
    }
  }
}

// Sampling adds exp(lv/2)·ε: over 4000 draws for one input, the sample mean is within 0.05σ of
// s + μ (3 standard errors, σ/√4000 = 0.016σ) and the sample std within 5 % of exp(lv/2)
// (4.5 standard errors); using the variance instead of the std would be off by far more.
TEST(GaussianEnsembleTest, SampledNextStatesHaveThePredictedMeanAndSpread) {
  engine::Rng rng(9, "ensemble_sample_test");
  GaussianEnsemble ensemble(SmallConfig(), 2, 1, rng);
  const int n = 4000;
  const Eigen::MatrixXf state = Eigen::MatrixXf::Constant(2, n, 0.3f);
  const Eigen::MatrixXf action = Eigen::MatrixXf::Constant(1, n, -0.2f);
  Eigen::MatrixXf mean(2, n), logvar(2, n), next(2, n);
  ensemble.PredictDelta(1, state, action, mean, logvar);
  engine::Rng noise(10, "ensemble_sample_noise");
  ensemble.PredictNextState(std::vector<int>(n, 1), state, action, PredictMode::kSample, &noise,
                            next);
  for (int i = 0; i < 2; ++i) {
    const double expected_mean = state(i, 0) + mean(i, 0);
    const double expected_std = std::exp(0.5 * logvar(i, 0));
    const double sample_mean = next.row(i).cast<double>().mean();
    const double sample_std =
        std::sqrt((next.row(i).cast<double>().array() - sample_mean).square().mean());
    EXPECT_NEAR(sample_mean, expected_mean, 0.05 * expected_std);
    EXPECT_NEAR(sample_std / expected_std, 1.0, 0.05);
  }
  // Mean mode is the deterministic s + μ.
  ensemble.PredictNextState(std::vector<int>(n, 1), state, action, PredictMode::kMean, nullptr,
                            next);
  EXPECT_FLOAT_EQ(next(0, 17), state(0, 17) + mean(0, 17));
}

// Column j uses member_of_column[j]: mixing members in one call equals calling each member.
TEST(GaussianEnsembleTest, PerColumnMembersMatchSingleMemberPredictions) {
  engine::Rng rng(11, "ensemble_members_test");
  GaussianEnsemble ensemble(SmallConfig(), 2, 1, rng);
  const Eigen::MatrixXf state = Uniform(2, 6, rng), action = Uniform(1, 6, rng);
  const std::vector<int> members = {0, 1, 1, 0, 1, 0};
  Eigen::MatrixXf mixed(2, 6);
  ensemble.PredictNextState(members, state, action, PredictMode::kMean, nullptr, mixed);
  for (int m = 0; m < 2; ++m) {
    Eigen::MatrixXf mean(2, 6), logvar(2, 6);
    ensemble.PredictDelta(m, state, action, mean, logvar);
    for (int j = 0; j < 6; ++j) {
      if (members[j] == m) {
        EXPECT_LT((mixed.col(j) - state.col(j) - mean.col(j)).norm(), 1e-6f);
      }
    }
  }
}

// The members' forwards of a chunk run on several threads: the same next states (sampled, over
// several 256-column chunks) and the stream left where one thread leaves it.
TEST(GaussianEnsembleTest, SampledNextStatesDoNotDependOnTheThreadCount) {
#if !IM3HRL_HAVE_OPENMP
  GTEST_SKIP() << "this build has no OpenMP: predictions run on one thread";
#endif
  engine::Rng data(12, "ensemble_threads_data");
  GaussianEnsembleConfig config;
  config.members = 5;
  config.hidden_units = {40, 40};
  const int n = 700;
  const Eigen::MatrixXf state = Uniform(6, n, data), action = Uniform(2, n, data);
  std::vector<int> members(n);
  for (int& m : members) m = static_cast<int>(data.UniformInt(5));
  auto predict = [&](int threads, uint64_t* draws) {
    engine::Rng init(13, "ensemble_threads_init"), noise(14, "ensemble_threads_noise");
    GaussianEnsemble ensemble(config, 6, 2, init);
    ensemble.set_threads(threads);
    Eigen::MatrixXf next(6, n);
    ensemble.PredictNextState(members, state, action, PredictMode::kSample, &noise, next);
    *draws = noise.NextU64();
    return next;
  };
  uint64_t draws_1 = 0;
  const Eigen::MatrixXf one = predict(1, &draws_1);
  for (int threads : {2, 3, 8}) {
    uint64_t draws = 0;
    const Eigen::MatrixXf many = predict(threads, &draws);
    EXPECT_EQ(std::memcmp(one.data(), many.data(), sizeof(float) * one.size()), 0) << threads;
    EXPECT_EQ(draws, draws_1) << threads;
  }
}

// A replica of another initialisation given the original's parameters (CopyParametersFrom,
// FGRS's lanes) predicts the original's bits, samples included.
TEST(GaussianEnsembleTest, AReplicaPredictsTheOriginalsBits) {
  engine::Rng data(15, "ensemble_replica_data");
  GaussianEnsembleConfig config;
  config.hidden_units = {40, 40};
  const int n = 300;
  const Eigen::MatrixXf state = Uniform(6, n, data), action = Uniform(2, n, data);
  std::vector<int> members(n);
  for (int& m : members) m = static_cast<int>(data.UniformInt(5));
  engine::Rng init_a(16, "a"), init_b(17, "b");
  GaussianEnsemble original(config, 6, 2, init_a), replica(config, 6, 2, init_b);
  original.FitInputScaler(state, action);
  original.set_threads(2);
  auto predict = [&](GaussianEnsemble& e) {
    engine::Rng noise(18, "noise");
    Eigen::MatrixXf next(6, n);
    e.PredictNextState(members, state, action, PredictMode::kSample, &noise, next);
    return next;
  };
  const Eigen::MatrixXf want = predict(original);
  EXPECT_NE(std::memcmp(want.data(), predict(replica).data(), sizeof(float) * want.size()), 0);
  replica.CopyParametersFrom(original);
  const Eigen::MatrixXf got = predict(replica);
  EXPECT_EQ(std::memcmp(want.data(), got.data(), sizeof(float) * want.size()), 0);
}

// Training with the members at once: every member's parameters, the bounds and the returned NLL
// have the bits of one thread (members' terms summed in member order), weight decay included.
TEST(GaussianEnsembleTest, TrainingDoesNotDependOnTheThreadCount) {
#if !IM3HRL_HAVE_OPENMP
  GTEST_SKIP() << "this build has no OpenMP: training runs on one thread";
#endif
  engine::Rng data(15, "ensemble_train_threads_data");
  GaussianEnsembleConfig config;
  config.members = 5;
  config.hidden_units = {40, 40};
  config.weight_decay = {1e-4, 2e-4, 3e-4};
  TransitionSet set;
  set.state = Uniform(6, 300, data);
  set.action = Uniform(2, 300, data);
  set.next_state = set.state + 0.1f * Uniform(6, 300, data);
  auto train = [&](int threads, double* nll) {
    engine::Rng init(16, "ensemble_train_threads_init"), rng(17, "ensemble_train_threads");
    GaussianEnsemble ensemble(config, 6, 2, init);
    ensemble.set_threads(threads);
    *nll = ensemble.Train(set, EnsembleTrainOptions{2, 64, 0}, rng);
    Eigen::VectorXf all(ensemble.bounds().size() + 5 * ensemble.member(0).num_params());
    all.head(ensemble.bounds().size()) = ensemble.bounds();
    for (int m = 0; m < 5; ++m) {
      all.segment(ensemble.bounds().size() + m * ensemble.member(0).num_params(),
                  ensemble.member(0).num_params()) = ensemble.member(m).params();
    }
    return all;
  };
  double nll_1 = 0;
  const Eigen::VectorXf one = train(1, &nll_1);
  for (int threads : {2, 3, 8}) {
    double nll = 0;
    const Eigen::VectorXf many = train(threads, &nll);
    EXPECT_EQ(std::memcmp(one.data(), many.data(), sizeof(float) * one.size()), 0) << threads;
    EXPECT_EQ(nll, nll_1) << threads;
  }
}

TEST(GaussianEnsembleTest, InputScalerUsesPopulationStdAndGuardsConstantDims) {
  engine::Rng rng(12, "ensemble_scaler_test");
  GaussianEnsemble ensemble(SmallConfig(), 2, 1, rng);
  Eigen::MatrixXf state(2, 4), action(1, 4);
  state << 1, 2, 3, 4, 5, 5, 5, 5;
  action << 0, 0, 2, 2;
  ensemble.FitInputScaler(state, action);
  EXPECT_FLOAT_EQ(ensemble.input_mean()[0], 2.5f);
  EXPECT_FLOAT_EQ(ensemble.input_std()[0], std::sqrt(1.25f));  // ddof = 0
  EXPECT_EQ(ensemble.input_std()[1], 1.0f);                    // σ = 0 < 1e-12 → 1
  EXPECT_FLOAT_EQ(ensemble.input_std()[2], 1.0f);
}

Eigen::VectorXf TrainedParams(uint64_t seed) {
  engine::Rng rng(seed, "ensemble_determinism");
  TransitionSet data{Uniform(2, 200, rng), Uniform(1, 200, rng), Uniform(2, 200, rng)};
  GaussianEnsemble ensemble(SmallConfig(), 2, 1, rng);
  ensemble.Train(data, EnsembleTrainOptions{2, 32, 0}, rng);
  ensemble.TrainStep(1, data.state.leftCols(16), data.action.leftCols(16),
                     data.next_state.leftCols(16));
  Eigen::VectorXf all(ensemble.member(0).num_params() + ensemble.member(1).num_params() + 4);
  all << ensemble.member(0).params(), ensemble.member(1).params(), ensemble.bounds();
  return all;
}

TEST(GaussianEnsembleTest, TrainingIsBitIdenticalForASeedAndMembersDiffer) {
  const Eigen::VectorXf a = TrainedParams(1), b = TrainedParams(1), c = TrainedParams(2);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * a.size()), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), sizeof(float) * a.size()), 0);
}

// Max-bound learning: with targets far noisier than exp(maxlv_init) allows, the penalty-balanced
// gradient pushes maxlv up, which only happens if the bounds are in the optimiser.
TEST(GaussianEnsembleTest, LearnedMaxLogvarRisesForVeryNoisyTargets) {
  engine::Rng rng(13, "ensemble_bounds_test");
  TransitionSet data{Uniform(1, 512, rng), Uniform(1, 512, rng), Eigen::MatrixXf(1, 512)};
  for (int j = 0; j < 512; ++j)
    data.next_state(0, j) = static_cast<float>(data.state(0, j) + 5 * rng.Normal());
  GaussianEnsembleConfig config = SmallConfig();
  config.members = 1;
  config.learning_rate = 1e-2;
  GaussianEnsemble ensemble(config, 1, 1, rng);
  ensemble.Train(data, EnsembleTrainOptions{20, 64, 0}, rng);
  // From 0.5 towards log(25) ≈ 3.2; 160 Adam steps of at most ≈ lr each allow up to ≈ 2.1.
  EXPECT_GT(ensemble.bounds()[0], 1.0f);
}

// MemberDisagreement = mean over dims of the population std over members of the mean delta, on
// 300 columns (two 256-column chunks), against a double two-pass reference. Output weights are
// scaled up so that the members' means differ by more than rounding.
TEST(GaussianEnsembleTest, MemberDisagreementIsTheMeanOverDimsOfTheStdOverMembers) {
  engine::Rng rng(14, "ensemble_disagreement_test");
  GaussianEnsembleConfig config = SmallConfig();
  config.members = 3;
  GaussianEnsemble ensemble(config, 4, 2, rng);
  for (int m = 0; m < 3; ++m) ensemble.member(m).weight(2) *= 10.0f;
  const int n = 300;
  const Eigen::MatrixXf state = Uniform(4, n, rng), action = Uniform(2, n, rng);
  Eigen::MatrixXf spread(1, n);
  ensemble.MemberDisagreement(state, action, spread);
  std::vector<Eigen::MatrixXf> means;
  for (int m = 0; m < 3; ++m) {
    Eigen::MatrixXf mean(4, n), logvar(4, n);
    ensemble.PredictDelta(m, state, action, mean, logvar);
    means.push_back(mean);
  }
  for (int j = 0; j < n; ++j) {
    double total = 0;
    for (int i = 0; i < 4; ++i) {
      double sum = 0, squares = 0;
      for (const Eigen::MatrixXf& mean : means) sum += mean(i, j);
      for (const Eigen::MatrixXf& mean : means) squares += std::pow(mean(i, j) - sum / 3, 2);
      total += std::sqrt(squares / 3);
    }
    ASSERT_GT(total, 1e-3);
    EXPECT_NEAR(spread(0, j), total / 4, 1e-5 * total / 4) << "column " << j;
  }
  // One member: no spread at all.
  config.members = 1;
  GaussianEnsemble single(config, 4, 2, rng);
  single.MemberDisagreement(state, action, spread);
  EXPECT_EQ(spread.cwiseAbs().maxCoeff(), 0.0f);
}

}  // namespace
}  // namespace im3hrl::algorithms::models
