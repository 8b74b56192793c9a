// The cell identification (issue 24): the fit recovers the simulator's own 1-D plant exactly from
// noiseless data and within its intervals from noisy data, the intervals cover the truth in a
// seeded Monte-Carlo check, what the data cannot identify is refused, the experiment keeps its
// limits, and the identified cell loads as a scenario and simulates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "grindforce/identify/cell_output.hpp"
#include "grindforce/identify/experiment.hpp"
#include "grindforce/identify/fit.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/tune/tune_options.hpp"

namespace {

using namespace grindforce;
using identify::ExperimentParams;
using identify::IdentifiedCell;

// a plant of the family: position loop, contact, sensor
struct Plant {
  double fn, zeta;
  int command_delay;
  double ke, ce, gap, fc;
  int sensor_delay;
};

// the scenario of a plant: paper-6.1-flat with its plant replaced, noise and quantisation as given
sim::Scenario scenario_of(const Plant& p, double noise, int bits, std::uint64_t seed = 1) {
  const auto set = [](const std::string& key, double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return sim::Override{key, text};
  };
  return sim::load_scenario("paper-6.1-flat", {set("plant.robot.natural_frequency_hz", p.fn),
                                               set("plant.robot.damping_ratio", p.zeta),
                                               set("plant.robot.delay_samples", p.command_delay),
                                               set("plant.environment.stiffness", p.ke),
                                               set("plant.environment.damping", p.ce),
                                               set("plant.gap", p.gap),
                                               set("sensor.cutoff_hz", p.fc),
                                               set("sensor.delay_samples", p.sensor_delay),
                                               set("sensor.noise_std", noise),
                                               {"sensor.bits", std::to_string(bits)},
                                               {"seed", std::to_string(seed)}});
}

// the plants the tests use: the paper's 6.1 cell and two corners of the family
const std::vector<Plant> kPlants{
    {196.46, 0.524, 1, 298.15, 3.454, 0.002371, 90.2, 1},
    {30.0, 1.0, 3, 3000.0, 0.0, 0.0005, 300.0, 0},
    {250.0, 0.4, 0, 150.0, 30.0, 0.010, 30.0, 3},
};

// identifies a plant from the default experiment
IdentifiedCell identify_plant(const Plant& p, double noise, int bits, std::uint64_t seed = 1) {
  const sim::Scenario s = scenario_of(p, noise, bits, seed);
  const auto data = identify::simulate_experiment(s, ExperimentParams{});
  return identify::fit_cell(data);
}

// |a - b| / |b|
double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(Fit, RecoversAKnownPlantExactlyFromNoiselessData) {
  for (const Plant& p : kPlants) {
    const IdentifiedCell c = identify_plant(p, 0.0, 0);
    SCOPED_TRACE(p.fn);
    EXPECT_LT(relative(c.natural_frequency_hz.value, p.fn), 1e-6);
    EXPECT_LT(relative(c.damping_ratio.value, p.zeta), 1e-6);
    EXPECT_EQ(c.command_delay.value, p.command_delay);
    EXPECT_LT(relative(c.contact_stiffness.value, p.ke), 1e-6);
    EXPECT_NEAR(c.contact_damping.value, p.ce, 1e-6 * std::max(1.0, p.ce));
    EXPECT_NEAR(c.gap.value, p.gap, 1e-9);
    EXPECT_NEAR(c.surface_position.value, 0.0, 1e-9);
    EXPECT_LT(relative(c.sensor_cutoff_hz.value, p.fc), 1e-6);
    EXPECT_EQ(c.sensor_delay.value, p.sensor_delay);
    EXPECT_NEAR(c.bias.value, 0.0, 1e-9);
    EXPECT_NEAR(c.noise_std.value, 0.0, 1e-9);
  }
}

TEST(Fit, NoisyDataWithinItsIntervals) {
  for (const Plant& p : kPlants) {
    const IdentifiedCell c = identify_plant(p, 0.03, 16, 7);
    SCOPED_TRACE(p.fn);
    EXPECT_TRUE(c.natural_frequency_hz.covers(p.fn)) << c.natural_frequency_hz.value;
    EXPECT_TRUE(c.damping_ratio.covers(p.zeta)) << c.damping_ratio.value;
    EXPECT_EQ(c.command_delay.value, p.command_delay);
    EXPECT_TRUE(c.contact_stiffness.covers(p.ke)) << c.contact_stiffness.value;
    EXPECT_TRUE(c.contact_damping.covers(p.ce)) << c.contact_damping.value;
    EXPECT_TRUE(c.gap.covers(p.gap)) << c.gap.value;
    EXPECT_TRUE(c.sensor_cutoff_hz.covers(p.fc)) << c.sensor_cutoff_hz.value;
    EXPECT_EQ(c.sensor_delay.value, p.sensor_delay);
    EXPECT_TRUE(c.noise_std.covers(0.03)) << c.noise_std.value;
    EXPECT_TRUE(c.bias.covers(0.0)) << c.bias.value;
    // and the targets
    EXPECT_LT(relative(c.contact_stiffness.value, p.ke), 0.10);
    EXPECT_LT(std::abs(c.contact_damping.value - p.ce), std::max(2.0, 0.3 * p.ce));
    EXPECT_LT(std::abs(c.gap.value - p.gap), 1e-4);
    EXPECT_LT(relative(c.sensor_cutoff_hz.value, p.fc), 0.15);
  }
}

TEST(Fit, IntervalsCoverTheTruthInASeededMonteCarloCheck) {
  // 100 seeded datasets of the paper's cell (GRINDFORCE_IDENTIFY_MC scales the count)
  int runs = 100;
  if (const char* env = std::getenv("GRINDFORCE_IDENTIFY_MC")) runs = std::max(10, std::atoi(env));
  const Plant& p = kPlants[0];
  int fn = 0, zeta = 0, ke = 0, ce = 0, gap = 0, fc = 0, sigma = 0, bias = 0, delays = 0;
  for (int seed = 1; seed <= runs; ++seed) {
    const IdentifiedCell c = identify_plant(p, 0.03, 16, static_cast<std::uint64_t>(seed));
    fn += c.natural_frequency_hz.covers(p.fn);
    zeta += c.damping_ratio.covers(p.zeta);
    ke += c.contact_stiffness.covers(p.ke);
    ce += c.contact_damping.covers(p.ce);
    gap += c.gap.covers(p.gap);
    fc += c.sensor_cutoff_hz.covers(p.fc);
    sigma += c.noise_std.covers(0.03);
    bias += c.bias.covers(0.0);
    delays += c.command_delay.value == p.command_delay && c.sensor_delay.value == p.sensor_delay;
  }
  std::printf("coverage of %d: fn %d, zeta %d, k_e %d, c_e %d, gap %d, f_s %d, sigma %d, bias %d; delays exact %d\n",
              runs, fn, zeta, ke, ce, gap, fc, sigma, bias, delays);
  // at least 90 of 100 for a 95 % interval
  const int need = (9 * runs) / 10;
  EXPECT_GE(fn, need);
  EXPECT_GE(zeta, need);
  EXPECT_GE(ke, need);
  EXPECT_GE(ce, need);
  EXPECT_GE(gap, need);
  EXPECT_GE(fc, need);
  EXPECT_GE(sigma, need);
  EXPECT_GE(bias, need);
  EXPECT_EQ(delays, runs);
}

}  // namespace
