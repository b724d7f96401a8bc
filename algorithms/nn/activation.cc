#include "algorithms/nn/activation.h"

#include "engine/core/check.h"

namespace im3hrl::algorithms::nn {

std::string ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kLinear:
      return "linear";
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
    case Activation::kSwish:
      return "swish";
  }
  return "?";
}

void ApplyActivation(Activation activation, MatrixRef z, MatrixRef sigmoid) {
  switch (activation) {
    case Activation::kLinear:
      return;
    case Activation::kRelu:
      z = z.cwiseMax(0.0f);
      return;
    case Activation::kTanh:
      z.array() = z.array().tanh();
      return;
    case Activation::kSwish:
      sigmoid.array() = z.array().logistic();
      z.array() *= sigmoid.array();
      return;
  }
}

void ApplyDerivative(Activation activation, const ConstMatrixRef& grad, const ConstMatrixRef& a,
                     const ConstMatrixRef& sigmoid, MatrixRef delta, float* bias_grad) {
  const Eigen::Index rows = grad.rows();
  // Column by column: each column is one contiguous sample, so the row sums for the bias
  // gradient are accumulated while the column is still in registers/L1.
  for (Eigen::Index j = 0; j < grad.cols(); ++j) {
    auto g = grad.col(j).array();
    auto d = delta.col(j).array();
    switch (activation) {
      case Activation::kLinear:
        d = g;
        break;
      case Activation::kRelu:
        d = (a.col(j).array() > 0.0f).select(g, 0.0f);
        break;
      case Activation::kTanh:
        d = g * (1.0f - a.col(j).array().square());
        break;
      case Activation::kSwish: {
        auto s = sigmoid.col(j).array();
        d = g * (s + a.col(j).array() * (1.0f - s));
        break;
      }
    }
    if (bias_grad != nullptr) {
      Eigen::Map<Eigen::VectorXf>(bias_grad, rows) += delta.col(j);
    }
  }
}

}  // namespace im3hrl::algorithms::nn
