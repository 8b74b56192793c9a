#include "grindforce/sim/ldlt_inverse.hpp"

#include <algorithm>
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

// rows k and t of X swapped
void swap_rows(Matrix6d& X, int k, int t) noexcept {
  for (int j = 0; j < kSize; ++j) std::swap(X(k, j), X(t, j));
}

}  // namespace

Matrix6d detail::ldlt_inverse_loops(const Eigen::LDLT<Matrix6d>& ldlt) noexcept {
  const Matrix6d& f = ldlt.matrixLDLT();  // L below the diagonal (its unit diagonal implied), D on it
  const auto& tr = ldlt.transpositionsP();
  // X = P I: the transpositions in order
  Matrix6d X = Matrix6d::Identity();
  for (int k = 0; k < kSize; ++k)
    if (tr.coeff(k) != k) swap_rows(X, k, tr.coeff(k));
  // X = L^-1 X, a panel at a time from the top: forward substitution inside the panel, then the
  // rows below take the panel's sum, accumulated from zero
  for (int k1 = 0; k1 < kSize; k1 += kPanel) {
    const int width = std::min(kSize - k1, kPanel);
    for (int i = k1; i < k1 + width; ++i)
      for (int j = 0; j < kSize; ++j) {
        const double b = X(i, j);
        for (int r = i + 1; r < k1 + width; ++r) X(r, j) -= b * f(r, i);
      }
    for (int r = k1 + width; r < kSize; ++r)
      for (int j = 0; j < kSize; ++j) {
        double acc = 0.0;
        for (int k = k1; k < k1 + width; ++k) acc = acc + f(r, k) * X(k, j);
        X(r, j) = acc * -1.0 + X(r, j);
      }
  }
  // X = D^-1 X, a row zeroed where its pivot is not a normal number's size
  for (int i = 0; i < kSize; ++i) {
    const double d = f(i, i);
    for (int j = 0; j < kSize; ++j) X(i, j) = std::abs(d) > std::numeric_limits<double>::min() ? X(i, j) / d : 0.0;
  }
  // X = L^-T X, a panel at a time from the bottom: each row's sum over the solved rows of its panel
  // from zero, then the rows above take the panel's sum
  for (int k1 = 0; k1 < kSize; k1 += kPanel) {
    const int width = std::min(kSize - k1, kPanel);
    const int top = kSize - k1 - width;  // the panel is rows [top, kSize - k1)
    for (int k = 0; k < width; ++k) {
      const int i = kSize - k1 - k - 1;
      for (int j = 0; j < kSize; ++j) {
        double b = 0.0;
        for (int c = i + 1; c < i + 1 + k; ++c) b += f(c, i) * X(c, j);
        X(i, j) = X(i, j) - b;
      }
    }
    for (int r = 0; r < top; ++r)
      for (int j = 0; j < kSize; ++j) {
        double acc = 0.0;
        for (int c = top; c < top + width; ++c) acc = acc + f(c, r) * X(c, j);
        X(r, j) = acc * -1.0 + X(r, j);
      }
  }
  // X = P^T X: the transpositions backwards
  for (int k = kSize - 1; k >= 0; --k)
    if (tr.coeff(k) != k) swap_rows(X, k, tr.coeff(k));
  return X;
}

#endif

}  // namespace grindforce::sim
