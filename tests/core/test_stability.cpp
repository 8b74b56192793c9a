#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "grindforce/core/stability.hpp"

namespace grindforce {
namespace {

LoopPlant ideal_loop(double ke) {
  LoopPlant m;
  m.stiffness = ke;
  return m;
}

// CIC on an ideal loop: the poles are the roots of the characteristic polynomial derived by hand,
//   z^2 + (ts^2 (k_e + k)/m + ts b/m - 2) z + (1 - ts b/m) = 0,
// from dx(k) = dx(k-1) + ts v(k), v(k) = v(k-1) + ts a(k), a(k) = -((k_e + k) dx(k-1) + b v(k-1))/m,
// plus the robot's one-sample copy x(k) = dx(k-1), a pole at 0
TEST(Stability, CicPolesAreTheRootsOfItsCharacteristicPolynomial) {
  for (const double ke : {300.0, 2000.0, 20000.0}) {
    for (const double b : {5.0, 50.0}) {
      const double m = 1.0, k = 50.0, ts = 0.001;
      const StabilityVerdict v = analyze_stability(ImpedanceParams::cic(m, b, k), ideal_loop(ke));
      ASSERT_EQ(v.states, 3);
      const double c1 = ts * ts * (ke + k) / m + ts * b / m - 2.0, c0 = 1.0 - ts * b / m;
      const std::complex<double> disc = std::sqrt(std::complex<double>(c1 * c1 - 4.0 * c0));
      std::vector<std::complex<double>> expected{(-c1 + disc) / 2.0, (-c1 - disc) / 2.0, 0.0};
      for (const auto& root : expected) {
        double nearest = 1e300;
        for (int i = 0; i < v.states; ++i) nearest = std::min(nearest, std::abs(v.poles[i] - root));
        EXPECT_LT(nearest, 1e-9) << "k_e=" << ke << " b=" << b << " root=" << root;
      }
      EXPECT_NEAR(v.spectral_radius, std::max(std::abs(expected[0]), std::abs(expected[1])), 1e-12);
      EXPECT_TRUE(v.stable);
    }
  }
}

// AVIC on an ideal loop: the largest stable sigma is ts*b/m, whatever k_e
TEST(Stability, AvicLargestStableSigmaIsTsBOverM) {
  for (const double m : {0.5, 1.0, 3.0}) {
    for (const double b : {5.0, 8.0, 50.0}) {
      for (const double ke : {300.0, 2000.0, 20000.0}) {
        const double bound = 0.001 * b / m;
        const auto sigma = largest_stable_sigma(ImpedanceParams::avic(m, b, 0.0, std::min(0.9, 5.0 * bound)),
                                                ideal_loop(ke));
        ASSERT_TRUE(sigma.has_value());
        EXPECT_NEAR(*sigma, bound, 1e-3 * bound) << "m=" << m << " b=" << b << " k_e=" << ke;
      }
    }
  }
}

// the stiffness margin the spec names: the paper's Section 6.1 DPAVIC set
TEST(Stability, Section61DpavicIsStableAt2000AndUnstableAt20000) {
  const ImpedanceParams p = ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01);
  const StabilityVerdict soft = analyze_stability(p, ideal_loop(2000.0));
  const StabilityVerdict stiff = analyze_stability(p, ideal_loop(20000.0));
  EXPECT_TRUE(soft.stable);
  EXPECT_LT(soft.spectral_radius, 1.0);
  EXPECT_FALSE(stiff.stable);
  EXPECT_GT(stiff.spectral_radius, 1.0);
  // and the margin found on [100, 1e6] contains 2000 but ends below 20000
  const auto margin = stiffness_margin(p, ideal_loop(2000.0), 100.0, 1e6);
  ASSERT_TRUE(margin.has_value());
  EXPECT_LE(margin->lo, 2000.0);
  EXPECT_GT(margin->hi, 2000.0);
  EXPECT_LT(margin->hi, 20000.0);
  // the boundary is a boundary: stable just inside, unstable just outside
  EXPECT_TRUE(analyze_stability(p, ideal_loop(margin->hi * (1 - 1e-4))).stable);
  EXPECT_FALSE(analyze_stability(p, ideal_loop(margin->hi * (1 + 1e-4))).stable);
}

// states that feed nothing are not part of the loop: AVIC has no integral, DPAVIC with ki = kd = 0
// is AVIC scaled
TEST(Stability, NonFeedingStatesAreDropped) {
  EXPECT_EQ(analyze_stability(ImpedanceParams::avic(1, 8, 0, 0.003), ideal_loop(2000)).states, 5);
  ImpedanceParams d = ImpedanceParams::dpavic(1, 8, 0, 0.003, 1.0, 0.0, 0.0, 100, 0.01);
  const StabilityVerdict dv = analyze_stability(d, ideal_loop(2000));
  const StabilityVerdict av = analyze_stability(ImpedanceParams::avic(1, 8, 0, 0.003), ideal_loop(2000));
  EXPECT_EQ(dv.states, av.states);
  EXPECT_NEAR(dv.spectral_radius, av.spectral_radius, 1e-12);
  d.ki = 0.001;
  d.kd = 0.1;
  EXPECT_EQ(analyze_stability(d, ideal_loop(2000)).states, 7);
}

// the robot's lag and delays add states and cost stability
TEST(Stability, LagAndDelaysShrinkTheMargin) {
  const ImpedanceParams p = ImpedanceParams::cic(1, 10, 0);
  LoopPlant m = ideal_loop(2000.0);
  const double ideal = analyze_stability(p, m).spectral_radius;
  m.robot_second_order = true;
  m.robot_natural_frequency_hz = 25.0;
  m.robot_damping_ratio = 0.9;
  m.robot_delay_samples = 2;
  m.sensor_cutoff_hz = 100.0;
  m.sensor_delay_samples = 1;
  m.damping = 5.0;
  const StabilityVerdict lagged = analyze_stability(p, m);
  EXPECT_EQ(lagged.states, 2 + 2 + 1 + 1 + 2 + 1);
  EXPECT_GT(lagged.spectral_radius, ideal);
  EXPECT_FALSE(lagged.stable);
  m.stiffness = 300.0;
  EXPECT_TRUE(analyze_stability(p, m).stable);
}

// the dominant pole's equivalent damping and frequency: CIC on an ideal loop is nearly the
// continuous m s^2 + b s + k_e
TEST(Stability, DominantPoleMatchesTheContinuousSecondOrder) {
  const StabilityVerdict v = analyze_stability(ImpedanceParams::cic(1.0, 20.0, 0.0), ideal_loop(2000.0));
  const double wn = std::sqrt(2000.0), zeta = 20.0 / (2.0 * wn);
  EXPECT_NEAR(v.dominant_frequency_hz, wn / (2.0 * M_PI), 0.02 * wn / (2.0 * M_PI));
  EXPECT_NEAR(v.dominant_damping_ratio, zeta, 0.03);
  EXPECT_NEAR(v.least_damping_ratio, zeta, 0.03);
  EXPECT_NEAR(v.least_damped_frequency_hz, v.dominant_frequency_hz, 1e-9);
  // a real dominant pole has damping ratio 1
  const StabilityVerdict slow = analyze_stability(ImpedanceParams::cic(1.0, 500.0, 0.0), ideal_loop(2000.0));
  EXPECT_EQ(slow.dominant_pole.imag(), 0.0);
  EXPECT_NEAR(slow.dominant_damping_ratio, 1.0, 1e-12);
  EXPECT_NEAR(v.slowest_time_constant_s, 1.0 / (zeta * wn), 0.05 / (zeta * wn));
}

// a negative real pole rings at half the sample rate: it counts as the least-damped oscillation
TEST(Stability, NegativeRealPoleIsAnOscillation) {
  const StabilityVerdict v = analyze_stability(ImpedanceParams::cic(1.0, 1990.0, 50.0), ideal_loop(20.0));
  ASSERT_TRUE(v.stable);
  ASSERT_TRUE(std::isfinite(v.least_damping_ratio));
  EXPECT_LT(v.least_damping_ratio, 0.01);
  EXPECT_NEAR(v.least_damped_frequency_hz, 500.0, 5.0);
}

// the paper's Routh approximation: it recovers AVIC's sigma < ts b/m, and knows nothing of delay
TEST(Stability, PaperRouthApproximation) {
  const double bound = 0.001 * 8.0 / 1.0;
  EXPECT_TRUE(paper_routh_verdict(ImpedanceParams::avic(1, 8, 0, 0.99 * bound), 2000).stable);
  EXPECT_FALSE(paper_routh_verdict(ImpedanceParams::avic(1, 8, 0, 1.01 * bound), 2000).stable);
  const RouthVerdict r = paper_routh_verdict(ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01), 2000);
  EXPECT_EQ(r.degree, 4);
  EXPECT_DOUBLE_EQ(r.coefficients[0], 0.001);
  EXPECT_DOUBLE_EQ(r.coefficients[4], 0.003 * 0.001 * 2000);
  EXPECT_TRUE(paper_routh_verdict(ImpedanceParams::cic(1, 10, 0), 1e7).stable);
}

// the verdict allocates nothing and is bounded in size
TEST(Stability, TooLargeALoopIsReportedNotRun) {
  LoopPlant m = ideal_loop(2000.0);
  m.robot_delay_samples = 20;
  m.sensor_delay_samples = 20;
  EXPECT_THROW(m.validate(), std::invalid_argument);
  EXPECT_TRUE(std::isnan(
      analyze_stability(ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01), m).spectral_radius));
}

}  // namespace
}  // namespace grindforce
