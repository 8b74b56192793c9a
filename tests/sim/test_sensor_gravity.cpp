// The tool's weight and drift in the 1-D sensor as the pressing axis tilts, and what compensation
// does for the paper's Section 6.3 curvature.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::sim {
namespace {

// paper-6.3-curvature with the weight simulated and the given correction
Scenario curvature(const std::string& compensation) {
  return load_scenario("paper-6.3-curvature",
                       {{"sensor.gravity.enabled", "true"}, {"sensor.gravity.compensation", compensation}});
}

// the DPAVIC run's steady-state metrics of a scenario, on the true contact force
StepMetrics run_dpavic(const Scenario& s, Trace& trace) {
  Simulation simulation(s, *s.find_controller("dpavic"));
  simulation.run(trace);
  EXPECT_EQ(trace.faults, 0u);
  return evaluate(s, trace).front();
}

// absent, the section changes nothing: the same trace, bit for bit, as with it disabled
TEST(SensorGravity, AbsentOrDisabledChangesNothing) {
  const Scenario plain = load_scenario("paper-6.3-curvature");
  EXPECT_FALSE(plain.sensor.gravity.enabled);
  const Scenario off = load_scenario("paper-6.3-curvature",
                                     {{"sensor.gravity.enabled", "false"}, {"sensor.gravity.compensation", "none"}});
  Trace a, b;
  run_dpavic(plain, a);
  run_dpavic(off, b);
  EXPECT_EQ(a.f_measured, b.f_measured);
  EXPECT_EQ(a.f_contact, b.f_contact);
}

// the pressing axis follows the normal: 36.9 deg at the arc's start (asin(0.15/0.25)), 0 at its apex
TEST(SensorGravity, PressingAxisFollowsTheSurfaceNormal) {
  const Scenario s = curvature("identified");
  SensorGravity g;
  g.configure(s.sensor.gravity, s.plant.environment.surface);
  EXPECT_NEAR(std::abs(g.tilt(0.0)), std::asin(0.6), 1e-6);
  EXPECT_NEAR(g.tilt(5.0), 0.0, 1e-6);
  EXPECT_NEAR(g.tilt(10.0), -g.tilt(0.0), 1e-6);
  // the weight along the pressing axis: about G cos(tilt) plus the drift, reading negative
  const double expected = -(8.956 * std::cos(std::asin(0.6)));
  EXPECT_NEAR(g.disturbance(0.0), expected - 0.5209, 0.2);
  EXPECT_NEAR(g.disturbance(5.0), -8.956 - 0.5209, 0.01);
  // the calibration identified the tool, not the truth copied
  ASSERT_TRUE(g.calibration().has_value());
  EXPECT_NE(g.calibration()->params.weight, 8.956);
  EXPECT_NEAR(g.calibration()->params.weight, 8.956, 0.05);
}

// Section 6.3 with the weight: tared once at the start the error grows to G (1 - cos 37 deg) = 1.8 N
// at the apex; with identified compensation DPAVIC stays near its error without the weight
TEST(SensorGravity, CompensationRestoresTheCurvatureResult) {
  Trace trace;
  const StepMetrics without = run_dpavic(load_scenario("paper-6.3-curvature"), trace);
  const StepMetrics tare = run_dpavic(curvature("tare"), trace);
  const StepMetrics compensated = run_dpavic(curvature("identified"), trace);
  const StepMetrics raw = run_dpavic(curvature("none"), trace);
  std::printf(
      "paper-6.3-curvature dpavic max|error| / RMS: no weight %.3f / %.3f N, tared %.3f / %.3f N, "
      "compensated %.3f / %.3f N, raw %.3f / %.3f N\n",
      without.max_abs_error, without.rms_error, tare.max_abs_error, tare.rms_error, compensated.max_abs_error,
      compensated.rms_error, raw.max_abs_error, raw.rms_error);
  EXPECT_GT(tare.max_abs_error, 1.0);
  EXPECT_GT(raw.max_abs_error, 5.0);
  EXPECT_LT(compensated.max_abs_error, without.max_abs_error + 0.1);
  EXPECT_LT(compensated.rms_error, 0.1);
}

// a bad value in the section is refused with its key
TEST(SensorGravity, BadKeysAreRefused) {
  EXPECT_THROW(load_scenario("paper-6.3-curvature", {{"sensor.gravity.compensation", "magic"}}), std::invalid_argument);
  EXPECT_THROW(load_scenario("paper-6.3-curvature", {{"sensor.gravity.calibration_poses", "2"}}), std::invalid_argument);
  EXPECT_THROW(load_scenario("paper-6.3-curvature", {{"sensor.gravity.calibration_force_noise", "-1"}}),
               std::invalid_argument);
  EXPECT_THROW(load_scenario("paper-6.3-curvature", {{"sensor.gravity.weight", "1"}}), std::invalid_argument);
}

}  // namespace
}  // namespace grindforce::sim
