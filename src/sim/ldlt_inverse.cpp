#include "grindforce/sim/ldlt_inverse.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace grindforce::sim {

#if GRINDFORCE_LDLT_INVERSE_LOOPS

namespace {

constexpr int kSize = 6;
// the rows Eigen's triangular solver takes as one panel: its block-panel kernel's max(mr, nr)
using KernelTraits = Eigen::internal::gebp_traits<double, double>;
constexpr int kPanel = std::max<int>(KernelTraits::mr, KernelTraits::nr);
// X by rows, X[r][j]: the columns side by side, so each operation below runs on two columns at once
// (SSE2), each column's numbers the same as alone
using Row = std::array<double, kSize>;
using Rows = std::array<Row, kSize>;

}  // namespace

Matrix6d detail::ldlt_inverse_loops(const Eigen::LDLT<Matrix6d>& ldlt) noexcept {
  const Matrix6d& f = ldlt.matrixLDLT();  // L below the diagonal (its unit diagonal implied), D on it
  const auto& tr = ldlt.transpositionsP();
  // X = P I: the transpositions in order
  Rows X{};
  for (int k = 0; k < kSize; ++k) X[k][k] = 1.0;
  for (int k = 0; k < kSize; ++k)
    if (tr.coeff(k) != k) std::swap(X[k], X[tr.coeff(k)]);
  // X = L^-1 X, a panel at a time from the top: forward substitution inside the panel, then the
  // rows below take the panel's sum, accumulated from zero
  for (int k1 = 0; k1 < kSize; k1 += kPanel) {
    const int width = std::min(kSize - k1, kPanel);
    for (int i = k1; i < k1 + width; ++i)
      for (int r = i + 1; r < k1 + width; ++r) {
        const double l = f(r, i);
        for (int j = 0; j < kSize; ++j) X[r][j] -= X[i][j] * l;
      }
    for (int r = k1 + width; r < kSize; ++r) {
      Row acc{};
      for (int k = k1; k < k1 + width; ++k) {
        const double l = f(r, k);
        for (int j = 0; j < kSize; ++j) acc[j] = acc[j] + l * X[k][j];
      }
      for (int j = 0; j < kSize; ++j) X[r][j] = acc[j] * -1.0 + X[r][j];
    }
  }
  // X = D^-1 X, a row zeroed where its pivot is not a normal number's size
  for (int i = 0; i < kSize; ++i) {
    const double d = f(i, i);
    if (std::abs(d) > std::numeric_limits<double>::min())
      for (int j = 0; j < kSize; ++j) X[i][j] = X[i][j] / d;
    else
      X[i].fill(0.0);
  }
  // X = L^-T X, a panel at a time from the bottom: each row's sum over the solved rows of its panel
  // from zero, then the rows above take the panel's sum
  for (int k1 = 0; k1 < kSize; k1 += kPanel) {
    const int width = std::min(kSize - k1, kPanel);
    const int top = kSize - k1 - width;  // the panel is rows [top, kSize - k1)
    for (int k = 0; k < width; ++k) {
      const int i = kSize - k1 - k - 1;
      Row b{};
      for (int c = i + 1; c < i + 1 + k; ++c) {
        const double l = f(c, i);
        for (int j = 0; j < kSize; ++j) b[j] += l * X[c][j];
      }
      for (int j = 0; j < kSize; ++j) X[i][j] = X[i][j] - b[j];
    }
    for (int r = 0; r < top; ++r) {
      Row acc{};
      for (int c = top; c < top + width; ++c) {
        const double l = f(c, r);
        for (int j = 0; j < kSize; ++j) acc[j] = acc[j] + l * X[c][j];
      }
      for (int j = 0; j < kSize; ++j) X[r][j] = acc[j] * -1.0 + X[r][j];
    }
  }
  // X = P^T X: the transpositions backwards
  for (int k = kSize - 1; k >= 0; --k)
    if (tr.coeff(k) != k) std::swap(X[k], X[tr.coeff(k)]);
  // Eigen's column-major layout
  Matrix6d inverse;
  for (int r = 0; r < kSize; ++r)
    for (int j = 0; j < kSize; ++j) inverse(r, j) = X[r][j];
  return inverse;
}

#endif

}  // namespace grindforce::sim
