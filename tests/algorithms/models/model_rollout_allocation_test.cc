// Steady-state allocation test of ModelRollout (its own binary: allocation_counter.h replaces
// malloc). After one call at the largest n, rollouts of that size or smaller — sampled, with the
// disagreement stop, clipping and uniform goal steps, through the real ensemble and an Mlp
// policy — allocate nothing.
#include <gtest/gtest.h>

#include <vector>

#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/models/model_rollout.h"
#include "algorithms/nn/mlp.h"
#include "engine/core/rng.h"
#include "tests/algorithms/allocation_counter.h"

namespace im3hrl::algorithms::models {
namespace {

using allocation_counter::CountAllocations;

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

class MlpPolicy : public RolloutPolicy {
 public:
  MlpPolicy(int state_dim, int action_dim, engine::Rng& rng)
      : mlp_({{state_dim, 32, 32, action_dim}, nn::Activation::kRelu, nn::Activation::kTanh}) {
    mlp_.InitGlorotUniform(rng);
  }
  void Act(const std::vector<int>&, const nn::ConstMatrixRef& states,
           nn::MatrixRef actions) override {
    actions = mlp_.Forward(states);
  }

 private:
  nn::Mlp mlp_;
};

TEST(ModelRolloutAllocationTest, CounterSeesAllocations) {
  EXPECT_GT(CountAllocations([] { std::vector<int> v(10); }), 0);
}

TEST(ModelRolloutAllocationTest, RolloutsAllocateNothingInSteadyState) {
  engine::Rng rng(1, "rollout_allocation");
  GaussianEnsembleConfig config;
  config.members = 3;
  config.hidden_units = {64, 64};
  const int s = 6, a = 2, n = 600;  // n > 256: several ensemble chunks
  GaussianEnsemble ensemble(config, s, a, rng);
  ensemble.FitInputScaler(Uniform(s, 300, rng), Uniform(a, 300, rng));
  MlpPolicy policy(s, a, rng);
  const Eigen::MatrixXf start = Uniform(s, n, rng);
  std::vector<int> horizon(n), member(n), steps;
  for (int j = 0; j < n; ++j) {
    horizon[j] = static_cast<int>(rng.UniformInt(31));
    member[j] = static_cast<int>(rng.UniformInt(3));
  }
  RolloutOptions uniform;  // kSample
  uniform.goal_step = GoalStep::kUniform;
  uniform.clip_low = Eigen::VectorXf::Constant(s, -1.5f);
  uniform.clip_high = Eigen::VectorXf::Constant(s, 1.5f);
  RolloutOptions stop;  // kSample, kLast
  stop.disagreement_threshold = 0.02;
  RolloutOptions mean;
  mean.mode = PredictMode::kMean;
  const std::vector<int> small_horizon(horizon.begin(), horizon.begin() + 100);
  const std::vector<int> small_member(member.begin(), member.begin() + 100);
  Eigen::MatrixXf end(s, n);
  ModelRollout rollout(ensemble);
  engine::Rng noise(2, "rollout_allocation_noise");
  auto steady = [&] {
    rollout.Run(start, horizon, member, policy, uniform, &noise, end, &steps);
    rollout.Run(start, horizon, member, policy, mean, nullptr, end, &steps);
    rollout.Run(start.leftCols(100), small_horizon, small_member, policy, uniform, &noise,
                end.leftCols(100), &steps);
    rollout.Run(start, horizon, member, policy, stop, &noise, end, &steps);
  };
  steady();  // warm-up: workspaces of the engine, the ensemble and the policy are sized here
  int stopped = 0;
  for (int j = 0; j < n; ++j) stopped += steps[j] < horizon[j] ? 1 : 0;
  EXPECT_GT(stopped, n / 10);  // the disagreement stop is exercised
  EXPECT_EQ(CountAllocations([&] {
              for (int i = 0; i < 2; ++i) steady();
            }),
            0);
}

}  // namespace
}  // namespace im3hrl::algorithms::models
