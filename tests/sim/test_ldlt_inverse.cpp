// the IK's 6x6 inverse from an LDLT factorisation: Eigen's own solve against the identity, bit for bit,
// on the damped Jacobian products the IK forms and on harder matrices (pivoting, a huge range, rank
// deficiency, a zero pivot, all zero, ties, entries that are not finite)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "grindforce/core/random.hpp"
#include "grindforce/sim/ldlt_inverse.hpp"

namespace grindforce::sim {
namespace {

// a uniform double in (lo, hi)
double uniform(RandomEngine& rng, double lo, double hi) { return lo + (hi - lo) * uniform_open01(rng); }

// whether ldlt_inverse gives exactly Eigen's doubles for `A`; the first differing entry otherwise
::testing::AssertionResult same_as_eigen(const Matrix6d& A) {
  const Eigen::LDLT<Matrix6d> ldlt(A);
  const Matrix6d eigen = ldlt.solve(Matrix6d::Identity());
  const Matrix6d ours = ldlt_inverse(ldlt);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (std::memcmp(&eigen(i, j), &ours(i, j), sizeof(double)) != 0)
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << "): Eigen " << eigen(i, j) << ", ours " << ours(i, j);
  return ::testing::AssertionSuccess();
}

// J J^T + lambda^2 I for Jacobian-sized entries (and some rows scaled by 1e-3 to 1e3), as the IK forms it
TEST(LdltInverse, IsEigensSolveOnTheIkMatrices) {
  RandomEngine rng(20261225);
  for (int n = 0; n < 50000; ++n) {
    Eigen::Matrix<double, 6, 7> J;
    for (int i = 0; i < 6; ++i) {
      const double scale = n % 4 == 0 ? std::pow(10.0, uniform(rng, -3.0, 3.0)) : 1.0;
      for (int j = 0; j < 7; ++j) J(i, j) = scale * uniform(rng, -1.0, 1.0);
    }
    const double lambda = n % 3 == 0 ? 0.0 : 0.02;
    const Matrix6d A = J * J.transpose() + lambda * lambda * Matrix6d::Identity();
    ASSERT_TRUE(same_as_eigen(A)) << "case " << n;
  }
}

// general symmetric matrices, indefinite ones included, whose pivoting takes every order
TEST(LdltInverse, IsEigensSolveOnSymmetricMatrices) {
  RandomEngine rng(7);
  for (int n = 0; n < 50000; ++n) {
    Matrix6d B;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) B(i, j) = uniform(rng, -1.0, 1.0);
    const Matrix6d A = n % 2 == 0 ? Matrix6d(B * B.transpose()) : Matrix6d(B + B.transpose());
    ASSERT_TRUE(same_as_eigen(A)) << "case " << n;
  }
}

// rank-deficient products (exact zero or denormal pivots on the way), a zero matrix and a diagonal
// one with a zero entry
TEST(LdltInverse, IsEigensSolveOnSingularMatrices) {
  RandomEngine rng(11);
  for (int n = 0; n < 20000; ++n) {
    const int rank = 1 + n % 5;
    Eigen::Matrix<double, 6, 5> J = Eigen::Matrix<double, 6, 5>::Zero();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < rank; ++j)
        J(i, j) = n % 7 == 0 ? std::round(4.0 * uniform(rng, -1.0, 1.0)) : uniform(rng, -1.0, 1.0);
    ASSERT_TRUE(same_as_eigen(J * J.transpose())) << "case " << n;
  }
  EXPECT_TRUE(same_as_eigen(Matrix6d::Zero()));
  Matrix6d D = Matrix6d::Identity();
  D(3, 3) = 0.0;
  D(1, 1) = 1e-310;
  EXPECT_TRUE(same_as_eigen(D));
}

// equal diagonal entries (the first is the pivot), and entries that are not numbers or infinite
TEST(LdltInverse, IsEigensSolveOnTiesAndNonFiniteEntries) {
  EXPECT_TRUE(same_as_eigen(Matrix6d::Identity()));
  EXPECT_TRUE(same_as_eigen(Matrix6d::Constant(2.0)));
  RandomEngine rng(3);
  for (int n = 0; n < 2000; ++n) {
    Matrix6d B;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) B(i, j) = std::round(2.0 * uniform(rng, -1.0, 1.0));
    Matrix6d A = B * B.transpose();
    if (n % 3 == 1) A(n % 6, (n / 6) % 6) = std::numeric_limits<double>::quiet_NaN();
    if (n % 3 == 2) A((n / 6) % 6, (n / 6) % 6) = n % 2 == 0 ? std::numeric_limits<double>::infinity() : -1e308;
    ASSERT_TRUE(same_as_eigen(A)) << "case " << n;
  }
}

}  // namespace
}  // namespace grindforce::sim
