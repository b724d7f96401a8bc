// sim/arm/internal/small_linalg.h — internal: dense Cholesky on small fixed-size arrays (no
// allocation).
#pragma once

#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::sim::arm::internal {

// In place: the lower triangle of the symmetric positive definite m becomes L (m = L Lᵀ).
template <int n>
void Cholesky(double (&m)[n][n]) {
  for (int j = 0; j < n; ++j) {
    double d = m[j][j];
    for (int k = 0; k < j; ++k) d -= m[j][k] * m[j][k];
    IM3HRL_DEMAND(d > 0, "matrix not positive definite at row " << j << " (" << d << ")");
    m[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double s = m[i][j];
      for (int k = 0; k < j; ++k) s -= m[i][k] * m[j][k];
      m[i][j] = s / m[j][j];
    }
  }
}

// x := L⁻¹ x.
template <int n>
void ForwardSubstitute(const double (&l)[n][n], double (&x)[n]) {
  for (int i = 0; i < n; ++i) {
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * x[k];
    x[i] = s / l[i][i];
  }
}

// x := (L Lᵀ)⁻¹ x.
template <int n>
void CholeskySolve(const double (&l)[n][n], double (&x)[n]) {
  ForwardSubstitute(l, x);
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * x[k];
    x[i] = s / l[i][i];
  }
}

}  // namespace im3hrl::sim::arm::internal
