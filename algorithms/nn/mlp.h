// algorithms/nn/mlp.h — a float32 multilayer perceptron with manual backward pass.
// Layout: a batch is a (features × batch) column-major matrix, one sample per column. All
// parameters live in one flat vector, layer by layer: W0 (out0 × in0, column-major), b0, W1, b1,
// …; gradients use the same layout, so optimisers, Polyak averaging, gradient sums and
// serialisation work on flat vectors. weight(l)/bias(l) are views into that vector.
// Forward keeps the activations of its batch for Backward; Backward accumulates (+=) parameter
// gradients until ZeroGradients. Workspaces grow to the largest batch seen, so steady-state calls
// allocate nothing. ForwardOne is a separate single-sample path (acting) with its own buffers; its
// bits may differ from a batch Forward of the same sample (GEMV vs GEMM summation order).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "algorithms/nn/activation.h"
#include "algorithms/nn/gemm.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::nn {

struct MlpConfig {
  std::vector<int> widths;  // {input, hidden..., output}: at least two entries, all ≥ 1
  Activation hidden = Activation::kRelu;
  Activation output = Activation::kLinear;
};

using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

class Mlp {
 public:
  Mlp() = default;
  // All parameters zero. `gemm`: the batch products' backend and precision (ForwardOne is always
  // fp32 on Eigen: one sample gains nothing from matrix units).
  explicit Mlp(MlpConfig config, GemmConfig gemm = {});

  // Weights uniform in ±sqrt(6 / (fan_in + fan_out)) (Glorot/Xavier, as the reference), biases
  // zero. Draws layer by layer, each W in storage (column-major) order.
  void InitGlorotUniform(engine::Rng& rng);
  // Weights N(0, (1/(2·sqrt(fan_in)))²) truncated at 2σ by redrawing (PETS/TF), biases zero.
  void InitTruncatedNormal(engine::Rng& rng);

  const MlpConfig& config() const { return config_; }
  const GemmConfig& gemm_config() const { return gemm_.config(); }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  int input_dim() const { return config_.widths.front(); }
  int output_dim() const { return config_.widths.back(); }
  Eigen::Index num_params() const { return params_.size(); }

  Eigen::VectorXf& params() { return params_; }
  const Eigen::VectorXf& params() const { return params_; }
  Eigen::VectorXf& grads() { return grads_; }
  const Eigen::VectorXf& grads() const { return grads_; }
  void ZeroGradients() { grads_.setZero(); }

  // Views into params()/grads(): weight (fan_out × fan_in), bias (fan_out).
  MatrixMap weight(int layer);
  ConstMatrixMap weight(int layer) const;
  VectorMap bias(int layer);
  ConstVectorMap bias(int layer) const;
  MatrixMap weight_grad(int layer);
  VectorMap bias_grad(int layer);
  Eigen::Index weight_offset(int layer) const { return layers_[layer].w_offset; }
  Eigen::Index bias_offset(int layer) const { return layers_[layer].b_offset; }

  // input (input_dim × batch) → output (output_dim × batch), valid until the next Forward. The
  // input is copied, so the caller may reuse its buffer before Backward.
  ConstMatrixMap Forward(const ConstMatrixRef& input);
  ConstMatrixMap output() const;
  int batch() const { return batch_; }

  // grad_output = ∂loss/∂output of the last Forward (output_dim × batch). Adds ∂loss/∂params.
  void Backward(const ConstMatrixRef& grad_output);
  // Same, and returns ∂loss/∂input (input_dim × batch), valid until the next backward call.
  ConstMatrixMap BackwardWithInputGrad(const ConstMatrixRef& grad_output);
  // Only ∂loss/∂input rows [begin, begin + count), parameter gradients untouched: the DDPG actor
  // step needs ∂Q/∂action through the critic, not the critic's own gradients.
  ConstMatrixMap InputGradient(const ConstMatrixRef& grad_output, int begin, int count);

  // Grows the batch workspaces to `batch` columns now (they otherwise grow on demand), so that a
  // caller whose batch sizes vary can reach its steady state, where nothing is allocated.
  void Reserve(int batch);

  // Until ThawWeights, batch Forward passes reuse one preparation of the weights (Eigen's packed
  // panels, or their bf16 rounding on onednn bf16; GemmWorkspace::FreezeOperand): for a network
  // that only runs forward for a while, as the actor and the model members during FGRS rollouts.
  // Same bits as without. Backward while frozen is refused; ThawWeights throws
  // std::logic_error if the weights changed meanwhile.
  void FreezeWeights();
  void ThawWeights();
  bool weights_frozen() const { return weights_frozen_; }

  // One sample: input_dim floats → output_dim floats. Does not disturb the batch state.
  void ForwardOne(const float* input, float* output) { ForwardOne(input, output, one_); }
  // ForwardOne's buffers. With a set of its own per thread, several threads may act at once on
  // one network (the const overload below); ReserveOne sizes a set (else the first call does).
  struct OneBuffers {
    Eigen::VectorXf a, b, sig;
  };
  void ReserveOne(OneBuffers& buffers) const;
  void ForwardOne(const float* input, float* output, OneBuffers& buffers) const;

  // The widths and activations (loading requires the same architecture: engine::InputError
  // otherwise) and the parameters, bit-exact.
  void Archive(engine::StateArchive& a);

 private:
  struct Layer {
    int in = 0;
    int out = 0;
    Eigen::Index w_offset = 0;
    Eigen::Index b_offset = 0;
  };
  Activation activation(int layer) const;
  void BackwardImpl(const ConstMatrixRef& grad_output, bool param_grads, int input_begin,
                    int input_count);
  MatrixMap Act(int index);  // act_[index] for the current batch (index 0 = input)
  MatrixMap Sig(int layer);  // sigmoid(z) of a swish layer for the current batch

  MlpConfig config_;
  std::vector<Layer> layers_;
  Eigen::VectorXf params_;
  Eigen::VectorXf grads_;
  bool weights_frozen_ = false;

  // Workspace (not part of the model's state; never serialised).
  int capacity_ = 0;
  int batch_ = 0;
  int max_width_ = 0;
  std::vector<Eigen::VectorXf> act_;  // act_[0] input copy, act_[l + 1] output of layer l
  std::vector<Eigen::VectorXf> sig_;  // per layer: sigmoid(z) if the layer is swish
  Eigen::VectorXf back_a_;            // ping-pong buffers for the backward pass
  Eigen::VectorXf back_b_;
  Eigen::VectorXf input_grad_;
  OneBuffers one_;  // ForwardOne's own buffers
  GemmWorkspace gemm_;
};

}  // namespace im3hrl::algorithms::nn
