// algorithms/nn/activation.h — element-wise activations and their derivatives.
// Forward works in place on a pre-activation block; for swish it also keeps sigmoid(z), which
// the derivative needs. Derivatives are expressed through the stored outputs (and sigmoid for
// swish), so Backward never recomputes a transcendental function:
//   relu'  = [a > 0]    tanh' = 1 − a²    swish' = s + a·(1 − s), s = sigmoid(z), a = z·s
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

namespace im3hrl::algorithms::nn {

enum class Activation { kLinear, kRelu, kTanh, kSwish };

// "linear", "relu", "tanh", "swish" (specs name them through Choice tables, e.g.
// models::kHiddenActivationNames).
std::string ActivationName(Activation activation);

using MatrixRef = Eigen::Ref<Eigen::MatrixXf>;
using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXf>;

// z := f(z). `sigmoid` (same shape) receives sigmoid(z) for kSwish and is untouched otherwise.
void ApplyActivation(Activation activation, MatrixRef z, MatrixRef sigmoid);

// delta := grad ⊙ f'(·), from the activation's output `a` (and `sigmoid` for kSwish). If
// `bias_grad` is non-null, the row sums of delta are added to it in the same pass (column order,
// so the sum is deterministic). `delta` may alias `grad`.
void ApplyDerivative(Activation activation, const ConstMatrixRef& grad, const ConstMatrixRef& a,
                     const ConstMatrixRef& sigmoid, MatrixRef delta, float* bias_grad);

}  // namespace im3hrl::algorithms::nn
