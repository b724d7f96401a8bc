#include "algorithms/nn/mlp.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/core/check.h"

namespace im3hrl::algorithms::nn {

Mlp::Mlp(MlpConfig config, GemmConfig gemm) : config_(std::move(config)), gemm_(gemm) {
  const std::vector<int>& widths = config_.widths;
  IM3HRL_DEMAND(widths.size() >= 2, "an MLP needs input and output widths, got " << widths.size());
  Eigen::Index offset = 0;
  for (size_t l = 0; l + 1 < widths.size(); ++l) {
    IM3HRL_DEMAND(widths[l] >= 1 && widths[l + 1] >= 1, "MLP widths must be positive");
    Layer layer;
    layer.in = widths[l];
    layer.out = widths[l + 1];
    layer.w_offset = offset;
    offset += Eigen::Index{layer.out} * layer.in;
    layer.b_offset = offset;
    offset += layer.out;
    layers_.push_back(layer);
  }
  max_width_ = *std::max_element(widths.begin(), widths.end());
  params_ = Eigen::VectorXf::Zero(offset);
  grads_ = Eigen::VectorXf::Zero(offset);
  act_.resize(widths.size());
  sig_.resize(layers_.size());
  ReserveOne(one_);
}

void Mlp::InitGlorotUniform(engine::Rng& rng) {
  for (int l = 0; l < num_layers(); ++l) {
    const double limit = std::sqrt(6.0 / (layers_[l].in + layers_[l].out));
    MatrixMap w = weight(l);
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      w.data()[i] = static_cast<float>(rng.Uniform(-limit, limit));
    }
    bias(l).setZero();
  }
}

void Mlp::InitTruncatedNormal(engine::Rng& rng) {
  for (int l = 0; l < num_layers(); ++l) {
    const double stddev = 1.0 / (2.0 * std::sqrt(static_cast<double>(layers_[l].in)));
    MatrixMap w = weight(l);
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      double x = rng.Normal();
      while (std::abs(x) > 2.0) x = rng.Normal();
      w.data()[i] = static_cast<float>(stddev * x);
    }
    bias(l).setZero();
  }
}

MatrixMap Mlp::weight(int l) {
  return MatrixMap(params_.data() + layers_[l].w_offset, layers_[l].out, layers_[l].in);
}
ConstMatrixMap Mlp::weight(int l) const {
  return ConstMatrixMap(params_.data() + layers_[l].w_offset, layers_[l].out, layers_[l].in);
}
VectorMap Mlp::bias(int l) {
  return VectorMap(params_.data() + layers_[l].b_offset, layers_[l].out);
}
ConstVectorMap Mlp::bias(int l) const {
  return ConstVectorMap(params_.data() + layers_[l].b_offset, layers_[l].out);
}
MatrixMap Mlp::weight_grad(int l) {
  return MatrixMap(grads_.data() + layers_[l].w_offset, layers_[l].out, layers_[l].in);
}
VectorMap Mlp::bias_grad(int l) {
  return VectorMap(grads_.data() + layers_[l].b_offset, layers_[l].out);
}

Activation Mlp::activation(int l) const {
  return l + 1 == num_layers() ? config_.output : config_.hidden;
}

MatrixMap Mlp::Act(int index) {
  return MatrixMap(act_[index].data(), config_.widths[index], batch_);
}

MatrixMap Mlp::Sig(int l) {
  if (activation(l) != Activation::kSwish) return MatrixMap(nullptr, 0, 0);
  return MatrixMap(sig_[l].data(), layers_[l].out, batch_);
}

ConstMatrixMap Mlp::output() const {
  return ConstMatrixMap(act_.back().data(), output_dim(), batch_);
}

void Mlp::Reserve(int batch) {
  if (batch <= capacity_) return;
  capacity_ = batch;
  for (size_t i = 0; i < act_.size(); ++i) act_[i].resize(Eigen::Index{config_.widths[i]} * batch);
  for (int l = 0; l < num_layers(); ++l) {
    if (activation(l) == Activation::kSwish) sig_[l].resize(Eigen::Index{layers_[l].out} * batch);
  }
  back_a_.resize(Eigen::Index{max_width_} * batch);
  back_b_.resize(Eigen::Index{max_width_} * batch);
  input_grad_.resize(Eigen::Index{input_dim()} * batch);
  for (const Layer& layer : layers_) {  // forward, ∂W and ∂X products of this batch size
    gemm_.Reserve(layer.out, batch, layer.in);
    gemm_.Reserve(layer.out, layer.in, batch);
    gemm_.Reserve(layer.in, batch, layer.out);
  }
}

void Mlp::FreezeWeights() {
  IM3HRL_DEMAND(!weights_frozen_, "FreezeWeights on frozen weights");
  for (int l = 0; l < num_layers(); ++l) gemm_.FreezeOperand(weight(l));
  weights_frozen_ = true;
}

void Mlp::ThawWeights() {
  if (!weights_frozen_) return;
  weights_frozen_ = false;
  gemm_.ThawOperands();
}

ConstMatrixMap Mlp::Forward(const ConstMatrixRef& input) {
  IM3HRL_DEMAND(input.rows() == input_dim() && input.cols() >= 1,
                "MLP input is " << input.rows() << "x" << input.cols() << ", expected "
                                << input_dim() << " rows");
  Reserve(static_cast<int>(input.cols()));
  batch_ = static_cast<int>(input.cols());
  Act(0) = input;
  for (int l = 0; l < num_layers(); ++l) {
    MatrixMap z = Act(l + 1);
    z.colwise() = bias(l);  // the GEMM accumulates onto the bias: no separate bias pass
    gemm_.AddProduct(weight(l), Op::kNone, Act(l), Op::kNone, z);
    ApplyActivation(activation(l), z, Sig(l));
  }
  return output();
}

void Mlp::BackwardImpl(const ConstMatrixRef& grad_output, bool param_grads, int input_begin,
                       int input_count) {
  IM3HRL_DEMAND(batch_ >= 1, "Backward before Forward");
  IM3HRL_DEMAND(!weights_frozen_, "Backward through frozen weights");
  IM3HRL_DEMAND(grad_output.rows() == output_dim() && grad_output.cols() == batch_,
                "output gradient is " << grad_output.rows() << "x" << grad_output.cols()
                                      << ", expected " << output_dim() << "x" << batch_);
  IM3HRL_DEMAND(input_begin >= 0 && input_count >= 0 && input_begin + input_count <= input_dim(),
                "input gradient rows [" << input_begin << ", " << input_begin + input_count
                                        << ") outside the input");
  const int last = num_layers() - 1;
  float* current = back_a_.data();
  float* other = back_b_.data();
  {
    MatrixMap delta(current, layers_[last].out, batch_);
    ApplyDerivative(activation(last), grad_output, Act(last + 1), Sig(last), delta,
                    param_grads ? bias_grad(last).data() : nullptr);
  }
  for (int l = last; l >= 0; --l) {
    const MatrixMap delta(current, layers_[l].out, batch_);
    if (param_grads) gemm_.AddProduct(delta, Op::kNone, Act(l), Op::kTranspose, weight_grad(l));
    if (l > 0) {
      MatrixMap g(other, layers_[l].in, batch_);
      g.setZero();
      gemm_.AddProduct(weight(l), Op::kTranspose, delta, Op::kNone, g);
      ApplyDerivative(activation(l - 1), g, Act(l), Sig(l - 1), g,
                      param_grads ? bias_grad(l - 1).data() : nullptr);
      std::swap(current, other);
    } else if (input_count > 0) {
      MatrixMap g(input_grad_.data(), input_count, batch_);
      g.setZero();
      gemm_.AddProduct(weight(0).middleCols(input_begin, input_count), Op::kTranspose, delta,
                       Op::kNone, g);
    }
  }
}

void Mlp::Backward(const ConstMatrixRef& grad_output) { BackwardImpl(grad_output, true, 0, 0); }

ConstMatrixMap Mlp::BackwardWithInputGrad(const ConstMatrixRef& grad_output) {
  BackwardImpl(grad_output, true, 0, input_dim());
  return ConstMatrixMap(input_grad_.data(), input_dim(), batch_);
}

ConstMatrixMap Mlp::InputGradient(const ConstMatrixRef& grad_output, int begin, int count) {
  BackwardImpl(grad_output, false, begin, count);
  return ConstMatrixMap(input_grad_.data(), count, batch_);
}

void Mlp::ReserveOne(OneBuffers& buffers) const {
  for (Eigen::VectorXf* v : {&buffers.a, &buffers.b, &buffers.sig}) {
    if (v->size() < max_width_) v->resize(max_width_);
  }
}

void Mlp::ForwardOne(const float* input, float* output, OneBuffers& buffers) const {
  ReserveOne(buffers);
  const float* source = input;
  for (int l = 0; l < num_layers(); ++l) {
    float* target = (l % 2 == 0) ? buffers.a.data() : buffers.b.data();
    VectorMap y(target, layers_[l].out);
    y = bias(l);
    y.noalias() += weight(l) * ConstVectorMap(source, layers_[l].in);
    MatrixMap sig(activation(l) == Activation::kSwish ? buffers.sig.data() : nullptr,
                  activation(l) == Activation::kSwish ? layers_[l].out : 0,
                  activation(l) == Activation::kSwish ? 1 : 0);
    ApplyActivation(activation(l), MatrixMap(target, layers_[l].out, 1), sig);
    source = target;
  }
  std::copy(source, source + output_dim(), output);
}

void Mlp::Archive(engine::StateArchive& a) {
  const std::string different = "saved MLP at " + a.path() + " has a different architecture";
  a.Expect("widths", config_.widths, different);
  a.Expect("hidden_activation", ActivationName(config_.hidden), different);
  a.Expect("output_activation", ActivationName(config_.output), different);
  a.Array("params", params_);
}

}  // namespace im3hrl::algorithms::nn
