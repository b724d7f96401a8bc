// Steady-state allocation test (its own binary: allocation_counter.h replaces malloc). After one
// warm-up call at a given batch size, the network, optimiser, ensemble and DDPG hot paths must
// allocate nothing.
#include <gtest/gtest.h>

#include <cstdio>

#include "algorithms/learners/ddpg.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/nn/normalizer.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/rng.h"
#include "tests/algorithms/allocation_counter.h"

namespace im3hrl::algorithms::nn {
namespace {

using allocation_counter::CountAllocations;

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

// The counter works: Eigen's public GEMM allocates its packing buffers, an Eigen temporary and a
// std::vector allocate.
TEST(AllocationTest, CounterSeesEigenAndStandardLibraryAllocations) {
  engine::Rng rng(1, "allocation_counter");
  const Eigen::MatrixXf a = Uniform(256, 256, rng), b = Uniform(256, 256, rng);
  Eigen::MatrixXf c(256, 256);
  EXPECT_GT(CountAllocations([&] { c.noalias() = a * b; }), 0);
  EXPECT_GT(CountAllocations([&] { std::vector<int> v(10); }), 0);
}

TEST(AllocationTest, MlpForwardBackwardAndActingAllocateNothingInSteadyState) {
  engine::Rng rng(2, "allocation_mlp");
  Mlp mlp({{96, 256, 256, 256, 4}, Activation::kRelu, Activation::kTanh});
  mlp.InitGlorotUniform(rng);
  Mlp swish({{10, 32, 32, 6}, Activation::kSwish, Activation::kLinear});
  swish.InitGlorotUniform(rng);
  Adam adam(mlp.num_params(), AdamConfig{});
  Eigen::VectorXf target = mlp.params();
  const Eigen::MatrixXf x = Uniform(96, 256, rng), g = Uniform(4, 256, rng);
  const Eigen::MatrixXf xs = Uniform(10, 256, rng), gs = Uniform(6, 256, rng);
  float action[4];
  auto work = [&] {
    mlp.Forward(x);
    mlp.ZeroGradients();
    mlp.Backward(g);
    mlp.BackwardWithInputGrad(g);
    mlp.InputGradient(g, 90, 4);
    mlp.Forward(x.leftCols(100));  // a smaller batch reuses the workspace
    mlp.Backward(g.leftCols(100));
    mlp.ForwardOne(x.col(0).data(), action);
    swish.Forward(xs);
    swish.Backward(gs);
    adam.Step(mlp.params(), mlp.grads());
    PolyakUpdate(target, mlp.params(), 0.95);
    AddGradient(target, mlp.grads());
  };
  work();  // warm-up: workspaces and packing buffers are sized here
  EXPECT_EQ(CountAllocations([&] {
              for (int i = 0; i < 3; ++i) work();
            }),
            0);
}

// On the oneDNN backend our side (primitive cache lookup, bf16 buffers, scratchpad, memory
// handles) allocates nothing in steady state; what remains is oneDNN's own execute path, which
// builds its argument map and context per call (a few small blocks). Measured and bounded per
// product, so a regression on our side (a per-call primitive or buffer) shows up as a jump.
TEST(AllocationTest, OneDnnBackendAllocatesOnlyInsideOneDnnInSteadyState) {
  if (!OneDnnAvailable()) GTEST_SKIP() << "this build has no oneDNN backend";
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    engine::Rng rng(7, "allocation_onednn");
    Mlp mlp({{96, 256, 256, 256, 4}, Activation::kRelu, Activation::kTanh},
            {GemmBackend::kOneDnn, precision});
    mlp.InitGlorotUniform(rng);
    const Eigen::MatrixXf x = Uniform(96, 256, rng), g = Uniform(4, 256, rng);
    auto work = [&] {
      mlp.Forward(x);
      mlp.ZeroGradients();
      mlp.BackwardWithInputGrad(g);
    };
    work();
    const long per_pass = CountAllocations(work);
    // 4 forward + 4 ∂W + 4 ∂X products per pass.
    const long products = 12;
    std::printf("oneDNN %s: %ld allocations per MLP pass (%ld products)\n",
                PrecisionName(precision), per_pass, products);
    // oneDNN 2.6.3: 7 per execute (its std::unordered_map of arguments and execution context).
    EXPECT_LE(per_pass, 8 * products) << PrecisionName(precision);
    EXPECT_EQ(CountAllocations(work), per_pass);  // steady: the same count every pass
  }
}

TEST(AllocationTest, EnsembleStepsAndPredictionsAllocateNothingInSteadyState) {
  engine::Rng rng(3, "allocation_ensemble");
  models::GaussianEnsembleConfig config;
  config.members = 3;
  config.hidden_units = {64, 64};
  config.weight_decay = {1e-4, 1e-4, 1e-4};
  models::GaussianEnsemble ensemble(config, 6, 2, rng);
  models::TransitionSet data{Uniform(6, 300, rng), Uniform(2, 300, rng), Uniform(6, 300, rng)};
  ensemble.FitInputScaler(data.state, data.action);
  std::vector<int> members(300);
  for (int j = 0; j < 300; ++j) members[j] = j % 3;
  Eigen::MatrixXf next(6, 300), mean(6, 300), logvar(6, 300);
  engine::Rng noise(4, "allocation_noise");
  auto work = [&] {
    ensemble.TrainStep(1, data.state.leftCols(64), data.action.leftCols(64),
                       data.next_state.leftCols(64));
    ensemble.PredictNextState(members, data.state, data.action, models::PredictMode::kSample,
                              &noise, next);
    ensemble.PredictDelta(2, data.state, data.action, mean, logvar);
    ensemble.HoldoutMse(0, data);
  };
  work();
  EXPECT_EQ(CountAllocations([&] {
              for (int i = 0; i < 3; ++i) work();
            }),
            0);
}

TEST(AllocationTest, DdpgUpdateActAndNormalizersAllocateNothingInSteadyState) {
  using learners::Ddpg;
  using learners::DdpgDims;
  engine::Rng rng(5, "allocation_ddpg");
  const learners::DdpgDims dims{64, 8, 24, 4};
  learners::Ddpg ddpg(learners::DdpgConfig{}, dims, rng);
  replay::TransitionColumns batch;
  batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, 256);
  batch.o = Uniform(64, 256, rng);
  batch.o2 = Uniform(64, 256, rng);
  batch.g = Uniform(24, 256, rng);
  batch.descriptor.setZero();
  batch.u = Uniform(4, 256, rng);
  batch.r.setConstant(-1.0f);
  float action[4];
  auto work = [&] {
    ddpg.UpdateNormalizers(batch.o.leftCols(20), batch.g.leftCols(20));
    ddpg.Update(batch, 2);
    ddpg.UpdateTargets();
    ddpg.Act(batch.o.col(3).data(), batch.descriptor.col(3).data(), batch.g.col(3).data(), action);
  };
  work();
  EXPECT_EQ(CountAllocations([&] {
              for (int i = 0; i < 2; ++i) work();
            }),
            0);
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
