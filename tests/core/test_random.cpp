#include <gtest/gtest.h>

#include <cmath>

#include "grindforce/core/random.hpp"

namespace grindforce {
namespace {

// the engine's sequence is fixed by the standard: the 10000th output of a default mt19937_64
TEST(Random, EngineMatchesTheStandardsCheckValue) {
  RandomEngine rng;
  for (int i = 0; i < 9999; ++i) rng();
  EXPECT_EQ(rng(), 9981545732273789042ULL);
}

TEST(Random, UniformIsInsideTheOpenInterval) {
  RandomEngine rng(3);
  double lo = 1.0, hi = 0.0, sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = uniform_open01(rng);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / 100000.0, 0.5, 0.005);
}

TEST(Random, NormalHasTheRequestedMomentsAndRepeatsForASeed) {
  RandomEngine a(11), b(11);
  NormalDistribution na(2.0, 0.5), nb(2.0, 0.5);
  double sum = 0.0, sum_sq = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = na(a);
    ASSERT_EQ(x, nb(b));
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 2.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum_sq / n - mean * mean), 0.5, 0.01);
}

}  // namespace
}  // namespace grindforce
