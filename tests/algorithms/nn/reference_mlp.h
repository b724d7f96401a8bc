// tests/algorithms/nn/reference_mlp.h — an independent double-precision MLP for gradient checks.
// It reads the float parameters of an nn::Mlp (same flat layout, documented in mlp.h), evaluates
// in double with exact activations (std::tanh, 1/(1+exp(−z))), and gives central finite
// differences, so the float analytic gradients are checked against a reference that shares no
// code with them.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "algorithms/nn/mlp.h"

namespace im3hrl::algorithms::nn::testing {

inline double ActivateDouble(Activation activation, double z) {
  switch (activation) {
    case Activation::kLinear:
      return z;
    case Activation::kRelu:
      return z > 0 ? z : 0;
    case Activation::kTanh:
      return std::tanh(z);
    case Activation::kSwish:
      return z / (1.0 + std::exp(-z));
  }
  return z;
}

// Forward of `config` with flat parameters `params` on input (in × batch).
inline Eigen::MatrixXd ReferenceForward(const MlpConfig& config, const Eigen::VectorXd& params,
                                        const Eigen::MatrixXd& input) {
  Eigen::MatrixXd a = input;
  Eigen::Index offset = 0;
  const size_t layers = config.widths.size() - 1;
  for (size_t l = 0; l < layers; ++l) {
    const int in = config.widths[l];
    const int out = config.widths[l + 1];
    Eigen::Map<const Eigen::MatrixXd> w(params.data() + offset, out, in);
    offset += Eigen::Index{out} * in;
    Eigen::Map<const Eigen::VectorXd> b(params.data() + offset, out);
    offset += out;
    Eigen::MatrixXd z = w * a;
    z.colwise() += b;
    const Activation f = l + 1 == layers ? config.output : config.hidden;
    a = z.unaryExpr([f](double v) { return ActivateDouble(f, v); });
  }
  return a;
}

// Central differences of a scalar function of x: (f(x + h e_i) − f(x − h e_i)) / 2h.
inline Eigen::VectorXd FiniteDifferences(const std::function<double(const Eigen::VectorXd&)>& f,
                                         Eigen::VectorXd x, double h = 1e-6) {
  Eigen::VectorXd grad(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double plus = f(x);
    x[i] = keep - h;
    const double minus = f(x);
    x[i] = keep;
    grad[i] = (plus - minus) / (2 * h);
  }
  return grad;
}

// max_i |a_i − b_i| / max(1, |b_i|): float gradients against a double reference.
inline double MaxScaledError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(1.0, std::abs(b[i])));
  }
  return worst;
}

}  // namespace im3hrl::algorithms::nn::testing
