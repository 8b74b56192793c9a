#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/thin_wall.hpp"

namespace grindforce::sim {
namespace {

constexpr double kTs = 0.001;

// ideal robot: x(k+1) = x_c(k - N)
TEST(PositionLoop, IdealFollowsTheCommandAfterTheDelay) {
  PositionLoop robot;
  robot.configure(PositionLoopParams{PositionLoopKind::ideal, 30.0, 0.8, 3}, kTs);
  robot.reset(0.0);
  std::vector<double> x;
  for (int k = 0; k < 8; ++k) x.push_back(robot.step(k >= 2 ? 1.0 : 0.0));
  // the command changes at k = 2, so x(k+1) changes at k = 2 + 3
  EXPECT_EQ(x[4], 0.0);
  EXPECT_EQ(x[5], 1.0);
}

// second-order lag: at the samples, the exact continuous step response
TEST(PositionLoop, SecondOrderMatchesTheContinuousStepResponse) {
  const double fn = 20.0, zeta = 0.6;
  PositionLoop robot;
  robot.configure(PositionLoopParams{PositionLoopKind::second_order, fn, zeta, 0}, kTs);
  robot.reset(0.0);
  const double wn = 2.0 * std::numbers::pi * fn, wd = wn * std::sqrt(1.0 - zeta * zeta);
  for (int k = 0; k < 200; ++k) {
    const double x = robot.step(1.0);
    const double t = (k + 1) * kTs;
    const double exact = 1.0 - std::exp(-zeta * wn * t) *
                                   (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
    ASSERT_NEAR(x, exact, 1e-12) << "k=" << k;
  }
}

TEST(PositionLoop, ValidationNamesTheField) {
  PositionLoopParams p{PositionLoopKind::second_order, -1.0, 0.8, 0};
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.robot.natural_frequency_hz = -1"), std::string::npos) << e.what();
  }
  EXPECT_THROW((PositionLoopParams{PositionLoopKind::ideal, 30.0, 0.8, 65}.validate()), std::invalid_argument);
}

// unilateral spring-damper: nothing off the surface, never pulls
TEST(Environment, UnilateralSpringDamper) {
  EnvironmentParams p;
  p.stiffness = 2000.0;
  p.damping = 10.0;
  Environment env;
  env.configure(p, kTs);
  env.reset(-0.001);
  EXPECT_EQ(env.contact_force(-0.001, 0.0), 0.0);
  EXPECT_EQ(env.contact_force(0.0, 0.001), 0.0);
  // 1 mm in within one sample: spring 2 N and damping 10 * 1 m/s
  EXPECT_NEAR(env.contact_force(0.001, 0.002), 2.0 + 10.0, 1e-12);
  // holding still: the spring alone
  EXPECT_NEAR(env.contact_force(0.001, 0.003), 2.0, 1e-12);
  // retracting fast: the damper would pull, the contact does not
  EXPECT_EQ(env.contact_force(0.0001, 0.004), 0.0);
}

TEST(Environment, SurfaceProfilesAlongTheFeed) {
  SurfaceParams s;
  s.profile = SurfaceProfile::slope;
  s.angle_deg = 10.0;
  EXPECT_NEAR(s.position(0.3), 0.3 * std::tan(10.0 * std::numbers::pi / 180.0), 1e-15);
  s.profile = SurfaceProfile::arc;
  s.radius = 0.25;
  s.center = 0.15;
  s.convex = true;
  EXPECT_NEAR(s.position(0.0), 0.0, 1e-15);
  EXPECT_NEAR(s.position(0.15), -(0.25 - 0.2), 1e-15);  // the apex, 50 mm towards the tool
  EXPECT_NEAR(s.position(0.3), 0.0, 1e-15);
  s.profile = SurfaceProfile::sinusoid;
  s.amplitude = 0.005;
  s.wavelength = 0.2;
  EXPECT_NEAR(s.position(0.05), 0.005, 1e-15);
  s.profile = SurfaceProfile::flat;
  EXPECT_EQ(s.position(0.05), 0.0);
}

TEST(Environment, StiffnessDisturbanceStepAndSinusoid) {
  EnvironmentParams p;
  p.stiffness = 2000.0;
  p.disturbance = {DisturbanceKind::step, 1.0, 500.0, 0.0, 1.0};
  EXPECT_EQ(p.stiffness_at(0.5), 2000.0);
  EXPECT_EQ(p.stiffness_at(1.5), 2500.0);
  p.disturbance = {DisturbanceKind::sinusoid, 1.0, 0.0, 300.0, 2.0};
  EXPECT_NEAR(p.stiffness_at(1.125), 2300.0, 1e-9);
  p.disturbance.amplitude = 2500.0;  // would make the stiffness negative
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// the patch's weight: sharp in [start, start + length), smooth edges centred on both ends
TEST(Environment, PatchWeightSharpAndSmooth) {
  StiffnessPatch patch{true, 0.1, 0.05, 3000.0, 0.0};
  EXPECT_EQ(patch.weight(0.0999), 0.0);
  EXPECT_EQ(patch.weight(0.1), 1.0);
  EXPECT_EQ(patch.weight(0.1499), 1.0);
  EXPECT_EQ(patch.weight(0.1501), 0.0);
  patch.edge = 0.01;
  EXPECT_EQ(patch.weight(0.095), 0.0);
  EXPECT_NEAR(patch.weight(0.1), 0.5, 1e-12);
  EXPECT_EQ(patch.weight(0.105), 1.0);
  EXPECT_NEAR(patch.weight(0.15), 0.5, 1e-12);
  EXPECT_NEAR(patch.weight(0.155), 0.0, 1e-12);
  EnvironmentParams p;
  p.stiffness = 2000.0;
  p.patch = patch;
  EXPECT_NEAR(p.stiffness_at(0.0, 0.1), 2500.0, 1e-9);
  EXPECT_EQ(p.stiffness_at(0.0, 0.12), 3000.0);
  p.patch.edge = 0.06;  // wider than the patch
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// the first time the stiffness departs from k_e: a change over time at its start, a patch where the
// reference path reaches its first blend, the earlier of both; never for changes of nothing
TEST(Environment, DisturbanceOnsetOverTimeAndAtAPlace) {
  EnvironmentParams p;
  p.stiffness = 2000.0;
  p.surface.feed_speed = 0.03;
  EXPECT_EQ(p.disturbance_onset(), std::numeric_limits<double>::infinity());
  p.disturbance = {DisturbanceKind::sinusoid, 3.0, 0.0, 1000.0, 0.5};
  EXPECT_EQ(p.disturbance_onset(), 3.0);
  p.disturbance.amplitude = 0.0;
  EXPECT_EQ(p.disturbance_onset(), std::numeric_limits<double>::infinity());
  p.disturbance = {DisturbanceKind::step, 1.5, 500.0, 0.0, 1.0};
  EXPECT_EQ(p.disturbance_onset(), 1.5);
  // a patch whose blend begins 5 mm before its start, reached at 30 mm/s
  p.disturbance = {};
  p.patch = {true, 0.12, 0.06, 3000.0, 0.01};
  EXPECT_NEAR(p.disturbance_onset(), 0.115 / 0.03, 1e-12);
  // where the stiffness first differs, in the environment's own terms
  EXPECT_EQ(p.stiffness_at(0.0, 0.03 * (p.disturbance_onset() - 0.001)), 2000.0);
  EXPECT_GT(p.stiffness_at(0.0, 0.03 * (p.disturbance_onset() + 0.001)), 2000.0);
  p.disturbance = {DisturbanceKind::step, 2.0, 500.0, 0.0, 1.0};
  EXPECT_EQ(p.disturbance_onset(), 2.0);
  // a patch of the same stiffness, or one never reached, is none
  p.disturbance = {};
  p.patch.stiffness = 2000.0;
  EXPECT_EQ(p.disturbance_onset(), std::numeric_limits<double>::infinity());
  p.patch.stiffness = 3000.0;
  p.surface.feed_speed = 0.0;
  EXPECT_EQ(p.disturbance_onset(), std::numeric_limits<double>::infinity());
  // one under the start
  p.patch.start = 0.0;
  EXPECT_EQ(p.disturbance_onset(), 0.0);
}

// in the 1-D plant the path length is feed_speed * t: the force over the penetration changes at the
// sample where the tool reaches the patch's start, at two feed speeds
TEST(Environment, PatchIsMetAtItsPlaceAtAnyFeedSpeed) {
  for (const double feed : {0.03, 0.02}) {
    EnvironmentParams p;
    p.stiffness = 2000.0;
    p.surface.feed_speed = feed;
    p.patch = {true, 0.05, 0.02, 3000.0, 0.0};
    Environment env;
    env.configure(p, kTs);
    env.reset(0.0025);
    int first = -1;
    for (int k = 0; k < 5000 && first < 0; ++k)
      if (env.contact_force(0.0025, k * kTs) / 0.0025 > 2500.0) first = k;
    ASSERT_GE(first, 0);
    // the first sample at or past s = 0.05 m
    EXPECT_NEAR(feed * first * kTs, 0.05, feed * kTs) << feed;
  }
}

// the thin wall rings freely at its configured frequency (damped: f sqrt(1 - zeta^2)) when
// integrated at the arm's 0.5 ms physics step, where one Euler step per physics step is 4 % off
TEST(ThinWall, FreeResponseRingsAtTheConfiguredFrequency) {
  ThinWallParams params{true, 600.0, 300.0, 0.02};
  ThinWall wall;
  wall.configure(params);
  wall.reset(1e-3, 0.0);
  constexpr double dt = 0.0005;
  std::vector<double> crossings;
  double w_prev = wall.deflection();
  for (int k = 1; k <= 400; ++k) {
    EXPECT_EQ(wall.advance(300.0, 5.0, -1.0, 0.0, dt), 0.0);  // the tool far off the surface
    const double w = wall.deflection();
    // a downward zero crossing, interpolated between the steps
    if (w_prev > 0.0 && w <= 0.0) crossings.push_back((k - 1 + w_prev / (w_prev - w)) * dt);
    w_prev = w;
  }
  ASSERT_GE(crossings.size(), 50u);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double expected = 300.0 * std::sqrt(1.0 - 0.02 * 0.02);
  std::printf("thin wall: free response %.3f Hz, expected %.3f Hz\n", 1.0 / period, expected);
  EXPECT_NEAR(1.0 / period, expected, 0.005 * expected);
  // and it decays as its damping ratio says: amplitude ratio exp(-zeta omega t)
  EXPECT_LT(std::abs(wall.deflection()), 1e-3 * std::exp(-0.02 * 2.0 * std::numbers::pi * 300.0 * 0.15));
}

// pressed by the tool and left to settle, the wall deflects by F / k_w and the contact spring
// carries the rest of the penetration: F = k_e (p - w)
TEST(ThinWall, StaticDeflectionUnderAKnownForceIsForceOverStiffness) {
  ThinWall wall;
  wall.configure(ThinWallParams{true, 600.0, 300.0, 0.02});
  double f = 0.0;
  for (int k = 0; k < 2000; ++k) f = wall.advance(300.0, 5.0, 0.025, 0.0, 0.0005);
  EXPECT_NEAR(f, 5.0, 1e-6);  // 25 mm into 300 N/m in series with 600 N/m: 200 N/m
  EXPECT_NEAR(wall.deflection(), f / 600.0, 1e-9);
  EXPECT_NEAR(wall.contact_force(300.0, 5.0, 0.025, 0.0), 300.0 * (0.025 - wall.deflection()), 1e-9);
  // a disabled wall is rigid
  ThinWall rigid;
  rigid.configure(ThinWallParams{});
  EXPECT_EQ(rigid.advance(300.0, 5.0, 0.025, 0.0, 0.0005), 300.0 * 0.025);
  EXPECT_EQ(rigid.deflection(), 0.0);
}

// a bad wall names its field
TEST(ThinWall, ValidationNamesTheField) {
  ThinWallParams p{true, 600.0, 0.5, 0.02};
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.environment.thin_wall.frequency_hz = 0.5"), std::string::npos)
        << e.what();
  }
}

SensorParams realistic() {
  SensorParams p;
  p.model = SensorModelKind::realistic;
  return p;
}

TEST(ForceSensor, IdealPassesTheForceThrough) {
  ForceSensor s;
  s.configure(SensorParams{}, kTs);
  EXPECT_EQ(s.measure(3.14159), 3.14159);
}

// 16 bits over +-200 N: a step of 400/65536 N, saturating at the range
TEST(ForceSensor, QuantisesAndSaturatesLikeA16BitAdc) {
  ForceSensor s;
  s.configure(realistic(), kTs);
  s.reset(1);
  const double q = 400.0 / 65536.0;
  const double m = s.measure(5.0);
  EXPECT_NEAR(m, std::round(5.0 / q) * q, 1e-12);
  EXPECT_NEAR(std::remainder(m, q), 0.0, 1e-12);
  EXPECT_EQ(s.measure(1000.0), 200.0);
  EXPECT_EQ(s.measure(-1000.0), -200.0);
}

TEST(ForceSensor, BiasNoiseAndSeed) {
  SensorParams p = realistic();
  p.bits = 0;
  p.bias = 0.3;
  p.noise_std = 0.05;
  ForceSensor a, b;
  a.configure(p, kTs);
  b.configure(p, kTs);
  a.reset(42);
  b.reset(42);
  double sum = 0.0, sum_sq = 0.0;
  const int n = 50000;
  for (int k = 0; k < n; ++k) {
    const double x = a.measure(5.0);
    ASSERT_EQ(x, b.measure(5.0));
    sum += x;
    sum_sq += (x - 5.3) * (x - 5.3);
  }
  EXPECT_NEAR(sum / n, 5.3, 0.002);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.05, 0.002);
  b.reset(43);
  a.reset(42);
  EXPECT_NE(a.measure(5.0), b.measure(5.0));
}

TEST(ForceSensor, LowPassAndDelay) {
  SensorParams p = realistic();
  p.bits = 0;
  p.cutoff_hz = 50.0;
  p.delay_samples = 2;
  ForceSensor s;
  s.configure(p, kTs);
  s.reset(1);
  std::vector<double> m;
  for (int k = 0; k < 30; ++k) m.push_back(s.measure(1.0));
  // nothing for two samples, then 1 - exp(-2 pi fc ts (k - 1))
  EXPECT_EQ(m[0], 0.0);
  EXPECT_EQ(m[1], 0.0);
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * 50.0 * kTs);
  for (int k = 2; k < 30; ++k) EXPECT_NEAR(m[k], 1.0 - std::pow(1.0 - alpha, k - 1), 1e-12) << k;
  p.cutoff_hz = 600.0;  // above Nyquist at 1 kHz
  EXPECT_THROW(s.configure(p, kTs), std::invalid_argument);
}

}  // namespace
}  // namespace grindforce::sim
