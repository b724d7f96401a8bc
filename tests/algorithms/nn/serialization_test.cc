// Save/Load of every nn component and of the DDPG learner through HDF5 groups: bit-exact round
// trips, checked both on the stored state and by continuing training after the load.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include "algorithms/learners/ddpg.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/nn/normalizer.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/check.h"
#include "engine/core/rng.h"
#include "engine/results/hdf5_util.h"
#include "tests/algorithms/temp_h5_file.h"

namespace im3hrl::algorithms::nn {
namespace {

namespace h5 = engine::h5;

template <typename V>
bool SameBits(const V& a, const V& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(typename V::Scalar) * a.size()) == 0;
}

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

TEST(SerializationTest, MlpAndAdamRoundTripBitForBitAndTrainingContinuesIdentically) {
  engine::Rng rng(1, "serialization_mlp");
  const MlpConfig shape{{7, 16, 3}, Activation::kSwish, Activation::kTanh};
  Mlp mlp(shape);
  mlp.InitGlorotUniform(rng);
  Adam adam(mlp.num_params(), AdamConfig{3e-3});
  const Eigen::MatrixXf x = Uniform(7, 20, rng), c = Uniform(3, 20, rng);
  auto step = [&](Mlp& net, Adam& opt) {
    net.Forward(x);
    net.ZeroGradients();
    net.Backward(c);
    opt.Step(net.params(), net.grads());
  };
  for (int i = 0; i < 3; ++i) step(mlp, adam);

  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "mlp").get(), mlp);
  SaveTo(h5::CreateGroup(file.get(), "adam").get(), adam);
  file.Reopen();
  Mlp loaded(shape);  // zero parameters until Load
  Adam loaded_adam(loaded.num_params(), AdamConfig{});
  LoadFrom(h5::OpenGroup(file.get(), "mlp").get(), loaded);
  LoadFrom(h5::OpenGroup(file.get(), "adam").get(), loaded_adam);
  EXPECT_TRUE(SameBits(mlp.params(), loaded.params()));
  EXPECT_TRUE(SameBits(adam.m(), loaded_adam.m()));
  EXPECT_TRUE(SameBits(adam.v(), loaded_adam.v()));
  EXPECT_EQ(loaded_adam.steps(), 3);
  EXPECT_EQ(loaded_adam.config().learning_rate, 3e-3);
  for (int i = 0; i < 3; ++i) {
    step(mlp, adam);
    step(loaded, loaded_adam);
  }
  EXPECT_TRUE(SameBits(mlp.params(), loaded.params()));

  Mlp other({{7, 17, 3}, Activation::kSwish, Activation::kTanh});
  EXPECT_THROW(LoadFrom(h5::OpenGroup(file.get(), "mlp").get(), other), engine::InputError);
}

TEST(SerializationTest, NormalizerRoundTripsIncludingPendingStatistics) {
  engine::Rng rng(2, "serialization_norm");
  RunningNormalizer norm(4, NormalizerConfig{0.02, 3.0});
  norm.Update(Uniform(4, 50, rng));
  norm.RecomputeStats();
  norm.Update(Uniform(4, 10, rng));  // pending, not yet folded in
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "norm").get(), norm);
  file.Reopen();
  RunningNormalizer loaded(4, NormalizerConfig{});
  LoadFrom(h5::OpenGroup(file.get(), "norm").get(), loaded);
  EXPECT_TRUE(SameBits(norm.mean(), loaded.mean()));
  EXPECT_TRUE(SameBits(norm.stddev(), loaded.stddev()));
  EXPECT_EQ(loaded.pending_count(), 10.0);
  norm.RecomputeStats();
  loaded.RecomputeStats();
  EXPECT_TRUE(SameBits(norm.sum(), loaded.sum()));
  EXPECT_TRUE(SameBits(norm.stddev(), loaded.stddev()));
  EXPECT_EQ(norm.count(), loaded.count());
}

TEST(SerializationTest, EnsembleRoundTripsAndTrainsOnIdentically) {
  engine::Rng rng(3, "serialization_ensemble");
  models::GaussianEnsembleConfig config;
  config.members = 2;
  config.hidden_units = {8, 8};
  models::TransitionSet data{Uniform(3, 64, rng), Uniform(2, 64, rng), Uniform(3, 64, rng)};
  models::GaussianEnsemble ensemble(config, 3, 2, rng);
  ensemble.Train(data, models::EnsembleTrainOptions{1, 16, 0}, rng);
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "model").get(), ensemble);
  file.Reopen();
  engine::Rng other_init(99, "other");
  models::GaussianEnsemble loaded(config, 3, 2, other_init);
  LoadFrom(h5::OpenGroup(file.get(), "model").get(), loaded);
  for (int m = 0; m < 2; ++m)
    EXPECT_TRUE(SameBits(ensemble.member(m).params(), loaded.member(m).params()));
  EXPECT_TRUE(SameBits(ensemble.bounds(), loaded.bounds()));
  EXPECT_TRUE(SameBits(ensemble.input_std(), loaded.input_std()));
  for (models::GaussianEnsemble* e : {&ensemble, &loaded}) {
    e->TrainStep(1, data.state.leftCols(16), data.action.leftCols(16),
                 data.next_state.leftCols(16));
  }
  EXPECT_TRUE(SameBits(ensemble.member(1).params(), loaded.member(1).params()));
  EXPECT_TRUE(SameBits(ensemble.bounds(), loaded.bounds()));
}

TEST(SerializationTest, DdpgRoundTripsAndUpdatesOnIdentically) {
  using learners::Ddpg;
  using learners::DdpgConfig;
  using learners::DdpgDims;
  const learners::DdpgDims dims{5, 2, 3, 2};
  learners::DdpgConfig config;
  config.hidden_layers = 2;
  config.hidden_units = 32;
  engine::Rng rng(4, "serialization_ddpg");
  learners::Ddpg ddpg(config, dims, rng);
  replay::TransitionColumns batch;
  batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, 32);
  batch.o = Uniform(5, 32, rng);
  batch.o2 = Uniform(5, 32, rng);
  batch.g = Uniform(3, 32, rng);
  batch.descriptor.setZero();
  batch.u = Uniform(2, 32, rng);
  batch.r.setConstant(-1.0f);
  ddpg.UpdateNormalizers(batch.o, batch.g);
  ddpg.Update(batch, 2);
  ddpg.UpdateTargets();
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "ddpg").get(), ddpg);
  file.Reopen();
  engine::Rng other_init(5, "other");
  learners::Ddpg loaded(config, dims, other_init);
  LoadFrom(h5::OpenGroup(file.get(), "ddpg").get(), loaded);
  for (learners::Ddpg* d : {&ddpg, &loaded}) {
    d->Update(batch, 2);
    d->UpdateTargets();
  }
  EXPECT_TRUE(SameBits(ddpg.actor().params(), loaded.actor().params()));
  EXPECT_TRUE(SameBits(ddpg.critic().params(), loaded.critic().params()));
  EXPECT_TRUE(SameBits(ddpg.target_actor().params(), loaded.target_actor().params()));
  EXPECT_TRUE(SameBits(ddpg.target_critic().params(), loaded.target_critic().params()));
  EXPECT_TRUE(SameBits(ddpg.obs_normalizer().stddev(), loaded.obs_normalizer().stddev()));
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
