#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "grindforce/core/metrics.hpp"

namespace grindforce {
namespace {

// one second of a response built by hand at 1 kHz: force(t) [N] at t [s]
template <typename Force>
void sample_response(std::vector<double>& t, std::vector<double>& f, Force force) {
  for (int k = 0; k < 1000; ++k) {
    t.push_back(k * 0.001);
    f.push_back(force(t.back()));
  }
}

// a response built by hand: 0 until 0.1 s, a peak of 6 N, then 5.1 N from 0.5 s on
TEST(Metrics, OvershootSettlingAndSteadyErrorsOfAHandBuiltResponse) {
  std::vector<double> t, f;
  sample_response(t, f, [](double time) { return time < 0.1 ? 0.0 : (time < 0.3 ? 6.0 : (time < 0.5 ? 4.5 : 5.1)); });
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0);
  EXPECT_DOUBLE_EQ(m.peak, 6.0);
  EXPECT_NEAR(m.overshoot_pct, 20.0, 1e-12);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.settling_time, 0.5, 1e-12);
  EXPECT_NEAR(m.max_abs_error, 0.1, 1e-12);
  EXPECT_NEAR(m.rms_error, 0.1, 1e-12);
  EXPECT_NEAR(m.mean_error, 0.1, 1e-12);
  EXPECT_EQ(m.steady_samples, 500u);
}

// a disturbance inside the window ends the step's response: the overshoot is the contact's, the
// disturbance's peak is reported apart, and the steady errors still cover it
TEST(Metrics, ADisturbanceEndsTheStepResponseButNotTheSteadyWindow) {
  // contact peak 5.05 N at 0.1-0.2 s, 5 N, then the disturbance's 5.15 N from 0.6 s
  std::vector<double> t, f;
  sample_response(t, f, [](double time) { return time < 0.1 ? 4.0 : (time < 0.2 ? 5.05 : (time < 0.6 ? 5.0 : 5.15)); });
  const StepMetrics plain = measure_step(t, f, 0.0, 1.0, 0.0, 5.0);
  EXPECT_NEAR(plain.overshoot_pct, 3.0, 1e-9);
  EXPECT_TRUE(std::isnan(plain.disturbance_start));
  EXPECT_TRUE(std::isnan(plain.disturbance_peak_pct));
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0, {}, 0.5);
  EXPECT_EQ(m.disturbance_start, 0.5);
  EXPECT_DOUBLE_EQ(m.peak, 5.05);
  EXPECT_NEAR(m.overshoot_pct, 1.0, 1e-9);
  EXPECT_NEAR(m.disturbance_peak_pct, 3.0, 1e-9);
  // settling and the steady window are those of the whole window
  EXPECT_EQ(m.settling_time, plain.settling_time);
  EXPECT_EQ(m.steady_samples, plain.steady_samples);
  EXPECT_NEAR(m.max_abs_error, 0.15, 1e-9);
  // a disturbance at the step or past the window changes nothing
  for (const double outside : {0.0, 1.0, 2.0}) {
    const StepMetrics o = measure_step(t, f, 0.0, 1.0, 0.0, 5.0, {}, outside);
    EXPECT_EQ(o.overshoot_pct, plain.overshoot_pct) << outside;
    EXPECT_TRUE(std::isnan(o.disturbance_peak_pct)) << outside;
  }
}

// overshoot is relative to the step size from f_0, for steps up and down
TEST(Metrics, OvershootIsRelativeToTheStepFromTheInitialForce) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3};
  const std::vector<double> up{3.0, 5.4, 5.0, 5.0};
  EXPECT_NEAR(measure_step(t, up, 0.0, 1.0, 3.0, 5.0).overshoot_pct, 20.0, 1e-12);
  const std::vector<double> down{5.0, 2.4, 3.0, 3.0};
  EXPECT_NEAR(measure_step(t, down, 0.0, 1.0, 5.0, 3.0).overshoot_pct, 30.0, 1e-12);
  const std::vector<double> under{0.0, 4.0, 4.9, 4.95};
  EXPECT_EQ(measure_step(t, under, 0.0, 1.0, 0.0, 5.0).overshoot_pct, 0.0);
}

TEST(Metrics, NeverSettledUsesTheWholeWindowAndReportsNaN) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3};
  const std::vector<double> f{0.0, 4.0, 6.0, 4.0};
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0);
  EXPECT_FALSE(m.settled);
  EXPECT_TRUE(std::isnan(m.settling_time));
  EXPECT_EQ(m.steady_samples, 4u);
  EXPECT_DOUBLE_EQ(m.max_abs_error, 5.0);
}

TEST(Metrics, StatedSteadyWindowAndBand) {
  std::vector<double> t, f;
  for (int k = 0; k < 100; ++k) {
    t.push_back(k * 0.01);
    f.push_back(k < 50 ? 5.5 : 5.25);
  }
  MetricsOptions narrow;
  narrow.band = 0.2;
  EXPECT_FALSE(measure_step(t, f, 0.0, 1.0, 0.0, 5.0, narrow).settled);
  MetricsOptions wide;
  wide.band = 0.3;
  wide.steady_after = 0.5;
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0, wide);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.settling_time, 0.5, 1e-12);
  EXPECT_NEAR(m.max_abs_error, 0.25, 1e-12);
  EXPECT_EQ(m.steady_samples, 50u);
}

// a stated steady window past the step's window has no samples and no error figures
TEST(Metrics, SteadyWindowPastTheEndGivesNoFigures) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3};
  const std::vector<double> f{0.0, 6.0, 5.0, 5.0};
  MetricsOptions o;
  o.steady_after = 5.0;
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0, o);
  EXPECT_EQ(m.steady_samples, 0u);
  EXPECT_TRUE(std::isnan(m.max_abs_error));
  EXPECT_TRUE(std::isnan(m.rms_error));
  EXPECT_NEAR(m.overshoot_pct, 20.0, 1e-12);
}

// a non-finite sample is outside the band and poisons the error figures instead of vanishing
TEST(Metrics, NonFiniteSampleIsNeverInsideTheBand) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3};
  const std::vector<double> f{5.0, 5.0, std::nan(""), 5.0};
  const StepMetrics m = measure_step(t, f, 0.0, 1.0, 0.0, 5.0);
  EXPECT_NEAR(m.settling_time, 0.3, 1e-12);
  const std::vector<double> g{5.0, std::nan(""), 5.0, 5.1};
  MetricsOptions whole;
  whole.steady_after = 0.0;
  EXPECT_TRUE(std::isnan(measure_step(t, g, 0.0, 1.0, 0.0, 5.0, whole).max_abs_error));
}

TEST(Metrics, OptionsAreValidated) {
  MetricsOptions o;
  o.band = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.band = 0.2;
  o.steady_after = -1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace grindforce
