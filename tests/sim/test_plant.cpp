#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/plant.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/sensor_chain.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "grindforce/sim/thin_wall.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "grindforce/tune/tuner.hpp"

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

// with the velocity feed-forward, x'' = wn^2 (u - x) + 2 zeta wn (beta u' - x'): the step response
// plus 2 zeta wn beta times the impulse response (the held command's step is an impulse of u'); and
// beta = 0 is the lag bit for bit
TEST(PositionLoop, VelocityFeedForwardMatchesTheContinuousStepResponse) {
  const double fn = 10.0, zeta = 0.63, beta = 0.225;
  PositionLoop robot, plain, zero;
  PositionLoopParams p{PositionLoopKind::second_order, fn, zeta, 0};
  plain.configure(p, kTs);
  zero.configure(p, kTs);
  p.velocity_feedforward = beta;
  robot.configure(p, kTs);
  for (PositionLoop* r : {&robot, &plain, &zero}) r->reset(0.0);
  const double wn = 2.0 * std::numbers::pi * fn, wd = wn * std::sqrt(1.0 - zeta * zeta);
  double largest = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double x = robot.step(1.0), x_plain = plain.step(1.0);
    const double t = (k + 1) * kTs;
    const double step = 1.0 - std::exp(-zeta * wn * t) *
                                  (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
    const double impulse = std::exp(-zeta * wn * t) * std::sin(wd * t) / wd;
    ASSERT_NEAR(x, step + 2.0 * zeta * wn * beta * impulse, 1e-12) << "k=" << k;
    largest = std::max(largest, std::abs(x - x_plain));
  }
  EXPECT_GT(largest, 0.05);
  // no feed-forward: the lag's own numbers, every sample
  p.velocity_feedforward = 0.0;
  zero.configure(p, kTs);
  plain.reset(0.3);
  zero.reset(0.3);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(zero.step(k % 7 < 3 ? 1.0 : -0.5), plain.step(k % 7 < 3 ? 1.0 : -0.5));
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

// ---- the plant table, the tool-pad plant, and every consumer running the row it names ----

// one controller of `scenario` run offline
Trace run_offline(const Scenario& scenario, const std::string& controller) {
  Simulation simulation(scenario, *scenario.find_controller(controller));
  Trace trace;
  simulation.run(trace);
  return trace;
}

// the largest |a - b| over two equally long columns
double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

// every row names its own kind, in enumerator order, under a unique name the reader accepts
TEST(PlantTable, EveryRowIsItsOwnKindAndNameReadsBack) {
  for (std::size_t i = 0; i < kPlants.size(); ++i) {
    const PlantTraits& t = kPlants[i];
    EXPECT_EQ(static_cast<std::size_t>(t.kind), i) << t.name;
    EXPECT_EQ(&plant_traits(t.kind), &t) << t.name;
    EXPECT_EQ(plant_from_name(t.name), t.kind) << t.name;
    EXPECT_NE(t.make, nullptr) << t.name;
  }
  EXPECT_EQ(plant_from_name("pad"), PlantKind::pad);
  EXPECT_FALSE(plant_from_name("2d").has_value());
  // the reader names every row in its refusal
  try {
    load_scenario("paper-6.1-flat", {{"plant.model", "2d"}});
    FAIL() << "plant.model: 2d was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'2d' is not one of 1d | panda | pad"), std::string::npos) << e.what();
  }
}

// the tool's mass beyond the sensor: the sensor reads m_t times the position's backward second
// difference on top of the contact force, which it leaves alone; no term on a plant without one
TEST(OneDPlant, ToolMassAddsItsInertiaToTheSensorOnly) {
  const double mass = 0.87;
  const auto run = [](const std::string& tool_mass) {
    const Scenario s = load_scenario("paper-6.1-flat",
                                     {{"plant.gap", "0.001"}, {"plant.tool_mass", tool_mass}, {"sensor.model", "ideal"}});
    std::unique_ptr<Plant> plant = plant_traits(s.plant.model).make(s);
    PlantReading reading;
    plant->reset(reading);
    // a step of 0.5 mm and back in free space, then 0.8 mm into the surface (1 mm away)
    std::vector<double> x{reading.x_measured}, sensed{reading.f_sensed}, contact{reading.f_contact};
    PlantCommand command;
    for (int k = 0; k < 600; ++k) {
      command.x_command = (k < 200 ? 0.0005 : (k < 400 ? 0.0 : 0.0018)) - 0.001;
      sensed.push_back(plant->step(command, reading));
      x.push_back(reading.x_measured);
      contact.push_back(reading.f_contact);
    }
    return std::tuple{x, sensed, contact};
  };
  const auto [x, sensed, contact] = run(std::to_string(mass));
  const auto [x0, sensed0, contact0] = run("0");
  EXPECT_EQ(x, x0);
  EXPECT_EQ(contact, contact0);
  EXPECT_EQ(sensed0, contact0);
  double largest = 0.0;
  for (std::size_t k = 2; k < x.size(); ++k) {
    const double accel = (x[k] - 2.0 * x[k - 1] + x[k - 2]) / (kTs * kTs);
    EXPECT_NEAR(sensed[k], contact[k] + mass * accel, 1e-9 * (1.0 + std::abs(mass * accel))) << k;
    largest = std::max(largest, std::abs(mass * accel));
  }
  EXPECT_GT(largest, 0.1);
  // and a plant with a tool of its own refuses the term, naming it
  try {
    load_scenario("pad-6.1-flat", {{"plant.tool_mass", "0.5"}});
    FAIL() << "plant.tool_mass was accepted on the pad plant";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.tool_mass = 0.5"), std::string::npos) << e.what();
  }
  try {
    load_scenario("paper-6.1-flat", {{"plant.tool_mass", "101"}});
    FAIL() << "a tool of 101 kg was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.tool_mass = 101 is out of range"), std::string::npos) << e.what();
  }
}

// the pad's parameters are refused by name, value and range; the thin wall is refused on the pad plant
TEST(PadPlant, RefusesParametersOutOfRangeAndTheThinWall) {
  const auto refusal = [](const std::vector<Override>& sets) {
    try {
      const Scenario s = load_scenario("pad-6.1-flat", sets);
      Simulation simulation(s, s.controllers.front());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal({{"plant.pad.stiffness", "0"}}).find("plant.pad.stiffness"), std::string::npos);
  EXPECT_NE(refusal({{"plant.pad.mass", "20"}}).find("plant.pad.mass"), std::string::npos);
  EXPECT_NE(refusal({{"plant.pad.damping", "-1"}}).find("plant.pad.damping"), std::string::npos);
  EXPECT_NE(refusal({{"plant.pad.substeps", "0"}}).find("plant.pad.substeps"), std::string::npos);
  const std::string wall = refusal({{"plant.environment.thin_wall.enabled", "true"}});
  EXPECT_NE(wall.find("plant.environment.thin_wall.enabled: true is not available with plant.model: pad"),
            std::string::npos)
      << wall;
}

// a held command settles on the series stiffness k_pad k_e / (k_pad + k_e), and the sensor (in the
// pad) reads the force on the workpiece then
TEST(PadPlant, HeldCommandSettlesOnTheSeriesStiffness) {
  const double k_pad = 2000.0, k_e = 8000.0, x_hold = 0.004;
  const Scenario s = load_scenario("pad-6.1-flat", {{"plant.gap", "0"},
                                                    {"plant.robot.model", "ideal"},
                                                    {"plant.robot.delay_samples", "0"},
                                                    {"plant.pad.stiffness", std::to_string(k_pad)},
                                                    {"plant.environment.stiffness", std::to_string(k_e)},
                                                    {"sensor.model", "ideal"}});
  SensedPlant hardware(s, false);
  PlantCommand command;
  command.x_command = x_hold;
  for (int k = 0; k < 3000; ++k) hardware.step(command);
  const double series = k_pad * k_e / (k_pad + k_e);  // 1600 N/m
  std::printf("pad %g N/m on %g N/m held at %g m: f_contact %.9f N, the pad %.9f N, series law %.9f N\n", k_pad, k_e,
              x_hold, hardware.reading().f_contact, hardware.f_read(), series * x_hold);
  EXPECT_NEAR(hardware.reading().f_contact, series * x_hold, 1e-9);
  EXPECT_NEAR(hardware.f_read(), hardware.reading().f_contact, 1e-9);
  // not the workpiece alone (the 1-D plant's k_e x), nor the pad alone
  EXPECT_GT(std::abs(hardware.reading().f_contact - k_e * x_hold), 10.0);
}

// with a pad far stiffer than the workpiece the plant is the 1-D plant: on paper-6.1-flat without
// the contact's damper every controller's contact force within 1e-3 N (0.02 % of the 5 N) of the
// 1-D trace and its measured force within one ADC step (400 N / 2^16), sample for sample. (With a
// damper the two differ at first touch by design: the 1-D plant's damper sees the backward
// difference of the clipped penetration, the pad's face its own velocity.)
TEST(PadPlant, StiffPadGivesTheOneDimensionalTrace) {
  const Scenario one_d = load_scenario("paper-6.1-flat", {{"plant.environment.damping", "0"}});
  const Scenario pad = load_scenario("paper-6.1-flat", {{"plant.environment.damping", "0"},
                                                        {"plant.model", "pad"},
                                                        {"plant.pad.stiffness", "1e9"},
                                                        {"plant.pad.damping", "0"},
                                                        {"plant.pad.mass", "1e-6"}});
  const double adc_step = 2.0 * one_d.sensor.range / 65536.0;
  for (const ControllerSpec& c : one_d.controllers) {
    const Trace a = run_offline(one_d, c.name), b = run_offline(pad, c.name);
    const double contact = largest_difference(a.f_contact, b.f_contact);
    const double measured = largest_difference(a.f_measured, b.f_measured);
    std::printf("%s: pad of 1e9 N/m against the 1-D plant: |f_contact| within %.3g N, |f_measured| within %.3g N\n",
                c.name.c_str(), contact, measured);
    EXPECT_LT(contact, 1e-3) << c.name;
    EXPECT_LE(measured, adc_step * (1.0 + 1e-9)) << c.name;
    EXPECT_GT(contact, 0.0) << c.name << ": the pad plant ran as the 1-D plant";
  }
}

// pad-6.1-flat really runs the pad: it differs from the same file read as the 1-D plant (the plate
// alone, 1e5 N/m), and its overshoots come within 0.2 points of paper-6.1-flat's, whose contact is
// the series
TEST(PadPlant, SimulateAndCompareRunThePadNotTheOneDimensionalPlant) {
  const Scenario pad = load_scenario("pad-6.1-flat");
  ASSERT_EQ(pad.plant.model, PlantKind::pad);
  const Scenario plate = load_scenario("pad-6.1-flat", {{"plant.model", "1d"}});
  const Trace on_pad = run_offline(pad, "dpavic");
  const Trace on_plate = run_offline(plate, "dpavic");
  EXPECT_GT(largest_difference(on_pad.x_command, on_plate.x_command), 1e-3);
  const Scenario paper_scenario = load_scenario("paper-6.1-flat");
  for (const ControllerSpec& c : pad.controllers) {
    const double ours = evaluate(pad, run_offline(pad, c.name)).front().overshoot_pct;
    const double theirs = evaluate(paper_scenario, run_offline(paper_scenario, c.name)).front().overshoot_pct;
    EXPECT_NEAR(ours, theirs, 0.2) << c.name;
    EXPECT_NE(ours, theirs) << c.name;
  }
  // compare's runs are the same runs
  const auto rows = compare_scenario(pad);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows.back().controller, "dpavic");
  EXPECT_EQ(rows.back().metrics.overshoot_pct, evaluate(pad, on_pad).front().overshoot_pct);
  EXPECT_NE(rows.back().metrics.overshoot_pct, evaluate(plate, on_plate).front().overshoot_pct);
}

// stability on the pad plant analyses the loop at the series stiffness and the first-order series
// damping, not at the plate's stiffness
TEST(PadPlant, StabilityAnalysesTheSeriesContact) {
  const Scenario pad = load_scenario("pad-6.1-flat");
  const LoopPlant loop = loop_plant(pad);
  const double kp = pad.plant.pad.stiffness, ke = pad.plant.environment.stiffness;
  EXPECT_NEAR(loop.stiffness, kp * ke / (kp + ke), 1e-9);
  EXPECT_NEAR(loop.stiffness, 298.15, 0.01);
  EXPECT_LT(loop.damping, pad.plant.pad.damping);
  EXPECT_GT(loop.damping, 0.99 * pad.plant.pad.damping);
  // the verdicts are paper-6.1-flat's contact's
  const Scenario paper = load_scenario("paper-6.1-flat");
  for (const ControllerSpec& c : pad.controllers) {
    const StabilityReport r = stability_report(pad, c, 10.0, 1e6);
    EXPECT_TRUE(r.verdict.stable) << c.name;
    EXPECT_NEAR(r.verdict.spectral_radius,
                stability_report(paper, *paper.find_controller(c.name), 10.0, 1e6).verdict.spectral_radius, 1e-4)
        << c.name;
    EXPECT_FALSE(stability_refusal(pad, c).has_value()) << c.name;
  }
}

// tune on the pad plant: its robust plants vary the position loop's delay, and the start's nominal
// outcome is the pad plant's run, not the plate's
TEST(PadPlant, TuneRunsThePadPlant) {
  const Scenario pad = load_scenario("pad-6.1-flat", {{"duration", "2.0"}, {"metrics.steady_after", "1.0"}});
  tune::TuneOptions options;
  options.controller = "dpavic";
  options.evaluations = 10;
  options.jobs = 1;
  const tune::TuneResult result = tune::tune(pad, options);
  bool delays_vary = false;
  for (const auto& p : result.plants) delays_vary = delays_vary || p.delay != pad.plant.robot.delay_samples;
  EXPECT_TRUE(delays_vary);
  ASSERT_FALSE(result.candidates.front().outcomes.empty());
  const double start = result.candidates.front().outcomes.front().overshoot_pct;
  EXPECT_EQ(start, evaluate(pad, run_offline(pad, "dpavic")).front().overshoot_pct);
  const Scenario plate = load_scenario("pad-6.1-flat",
                                       {{"duration", "2.0"}, {"metrics.steady_after", "1.0"}, {"plant.model", "1d"}});
  EXPECT_NE(start, evaluate(plate, run_offline(plate, "dpavic")).front().overshoot_pct);
}

// the sim-server's plant, fed the offline run's commands, streams the offline run's readings sample
// for sample (the wrench's z is -f_measured, uncorrected without the weight) and reports its
// contact: for every 1-D and pad built-in and one arm scenario, bit for bit
TEST(SimServerPlant, StreamsTheOfflineTraceOfEveryPlant) {
  std::size_t checked = 0;
  for (const std::string& name : builtin_scenario_names()) {
    std::vector<Override> sets;
    const bool arm = plant_traits(load_scenario(name).plant.model).arm;
    if (arm && name != "panda-6.1-flat") continue;
    if (arm) sets = {{"duration", "1.0"}, {"metrics.steady_after", "0.5"}};
    // with the weight simulated the offline trace holds the corrected force: read it uncorrected
    if (load_scenario(name).sensor.gravity.enabled) sets.push_back({"sensor.gravity.compensation", "none"});
    const Scenario s = load_scenario(name, sets);
    const Trace trace = run_offline(s, s.controllers.back().name);
    simserver::SimPlant plant(s);
    runtime::PlantSample sample;
    runtime::PlantCommand command;
    plant.initial(sample);
    double worst = 0.0;
    for (std::size_t k = 0; k < trace.size(); ++k) {
      worst = std::max(
          {worst, std::abs(-sample.wrench[2] - trace.f_measured[k]), std::abs(sample.f_contact - trace.f_contact[k])});
      command.x_command = trace.x_command[k];
      plant.step(command, sample);
    }
    EXPECT_EQ(worst, 0.0) << name;
    ++checked;
  }
  EXPECT_EQ(checked, builtin_scenario_names().size() - 6);  // every arm scenario but one
}

// the sim-server serves the pad plant (its reading is the pad's force, not the plate's), refuses a
// calibration on it by its name, and has no pose for it
TEST(SimServerPlant, ServesThePadPlantAndRefusesWhatItHasNot) {
  const Scenario pad = load_scenario("pad-6.1-flat", {{"plant.gap", "0"}, {"sensor.model", "ideal"}});
  const Scenario plate = load_scenario("pad-6.1-flat",
                                       {{"plant.gap", "0"}, {"sensor.model", "ideal"}, {"plant.model", "1d"}});
  simserver::SimPlant on_pad(pad), on_plate(plate);
  runtime::PlantCommand command;
  command.x_command = 0.01;
  runtime::PlantSample a, b;
  for (int k = 0; k < 2000; ++k) on_pad.step(command, a), on_plate.step(command, b);
  EXPECT_NEAR(-a.wrench[2], 0.01 * 299.04 * 1e5 / (299.04 + 1e5), 1e-3);
  EXPECT_NEAR(-b.wrench[2], 0.01 * 1e5, 1e-3);
  try {
    simserver::SimPlant calibrated(pad, "/tmp/never-written.yaml");
    FAIL() << "a calibration on the pad plant was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sim_server.calibration_out: the tool-pad plant has no arm to calibrate on"),
              std::string::npos)
        << e.what();
  }
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  EXPECT_FALSE(make_plant(pad)->command_pose(0.0, 0.0, p, q));
}

}  // namespace
}  // namespace grindforce::sim
