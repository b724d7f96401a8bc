// algorithms/nn/adam.h — Adam on a flat parameter vector, Polyak averaging, gradient sums.
// Adam follows TF / baselines MpiAdam exactly ("epsilon hat" form):
//   t += 1;  lr_t = lr·sqrt(1 − β2ᵗ)/(1 − β1ᵗ)  (computed in double, used as float)
//   m = β1·m + (1 − β1)·g;  v = β2·v + (1 − β2)·g²;  θ −= lr_t·m / (sqrt(v) + ε)
// Defaults β1 0.9, β2 0.999, ε 1e-8. Adam is element-wise, so separate Adams stepped together
// equal one Adam over the concatenated vector.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::nn {

struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

class Adam {
 public:
  Adam() = default;
  Adam(Eigen::Index size, AdamConfig config);

  // One step on `params` with gradient `grads` (both of the size given at construction). With
  // `threads` > 1, slices of the vectors are stepped at once; they start at multiples of 16
  // floats (64 bytes), so every element takes the same (vector or scalar) path through Eigen as
  // on one thread and the bits do not change (the two paths do not round alike).
  void Step(Eigen::Ref<Eigen::VectorXf> params, const Eigen::Ref<const Eigen::VectorXf>& grads,
            int threads = 1);

  const AdamConfig& config() const { return config_; }
  void set_learning_rate(double learning_rate) { config_.learning_rate = learning_rate; }
  int64_t steps() const { return steps_; }
  const Eigen::VectorXf& m() const { return m_; }
  const Eigen::VectorXf& v() const { return v_; }

  // The moments, the step count and the hyperparameters (checkpoints; bit-exact).
  void Archive(engine::StateArchive& a);

 private:
  AdamConfig config_;
  int64_t steps_ = 0;
  Eigen::VectorXf m_;
  Eigen::VectorXf v_;
};

// target ← polyak·target + (1 − polyak)·source (reference: once per cycle, polyak 0.95).
void PolyakUpdate(Eigen::Ref<Eigen::VectorXf> target,
                  const Eigen::Ref<const Eigen::VectorXf>& source, double polyak);

// total += gradient: the fixed-order sum of per-worker gradients (reference MpiAdam with
// scale_grad_by_procs=False sums, it does not average). Call in worker order for fixed bits.
void AddGradient(Eigen::Ref<Eigen::VectorXf> total,
                 const Eigen::Ref<const Eigen::VectorXf>& gradient);

}  // namespace im3hrl::algorithms::nn
