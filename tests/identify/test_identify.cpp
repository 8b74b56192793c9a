// The cell identification: the fit recovers the simulator's own 1-D plant exactly from
// noiseless data and within its intervals from noisy data, the intervals cover the truth in a
// seeded Monte-Carlo check, what the data cannot identify is refused, the experiment keeps its
// limits, and the identified cell loads as a scenario and simulates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "grindforce/identify/cell_output.hpp"
#include "grindforce/identify/cell_plant.hpp"
#include "grindforce/identify/experiment.hpp"
#include "grindforce/identify/fit.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/simulation.hpp"

namespace {

using namespace grindforce;
using identify::ExperimentParams;
using identify::IdentifiedCell;

// a plant of the family: position loop, contact, sensor, the tool's mass beyond the sensor and the
// loop's velocity feed-forward
struct Plant {
  double fn, zeta;
  int command_delay;
  double ke, ce, gap, fc;
  int sensor_delay;
  double tool_mass;
  double beta;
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
                                               set("plant.tool_mass", p.tool_mass),
                                               set("plant.robot.velocity_feedforward", p.beta),
                                               set("sensor.noise_std", noise),
                                               {"sensor.bits", std::to_string(bits)},
                                               {"seed", std::to_string(seed)}});
}

// the plants the tests use: the paper's 6.1 cell, two corners of the family, and an arm's cell as
// its 1-D twin (a slow joint-space loop with velocity feed-forward carrying a 0.87 kg tool beyond the
// sensor)
const std::vector<Plant> kPlants{
    {196.46, 0.524, 1, 298.15, 3.454, 0.002371, 90.2, 1, 0.0, 0.0},
    {30.0, 1.0, 3, 3000.0, 0.0, 0.0005, 300.0, 0, 0.0, 0.0},
    {250.0, 0.4, 0, 150.0, 30.0, 0.010, 30.0, 3, 0.0, 0.0},
    {9.76, 0.63, 0, 285.0, 4.45, 0.00189, 18.9, 1, 0.871, 0.225},
};

// identifies a plant from the default experiment; with a tool mass, as `identify CONFIG` runs it: x0
// held after the free-space PRBS for the settle time, for the tool's ringing to end, and the approach
// ramped to its speed over 0.1 s, for its start not to push the sensor past the contact threshold
IdentifiedCell identify_plant(const Plant& p, double noise, int bits, std::uint64_t seed = 1) {
  const sim::Scenario s = scenario_of(p, noise, bits, seed);
  ExperimentParams params;
  if (p.tool_mass > 0.0) params.free_settle_time = params.settle_time, params.approach_ramp_time = 0.1;
  const auto data = identify::simulate_experiment(s, params);
  return identify::fit_cell(data);
}

// a value as cell.yaml writes it (10 significant digits)
std::string fmt_value(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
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
    EXPECT_NEAR(c.tool_mass.value, p.tool_mass, 1e-6 * std::max(1.0, p.tool_mass));
    EXPECT_NEAR(c.velocity_feedforward.value, p.beta, 1e-6);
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
    EXPECT_TRUE(c.tool_mass.covers(p.tool_mass)) << c.tool_mass.value;
    EXPECT_TRUE(c.velocity_feedforward.covers(p.beta)) << c.velocity_feedforward.value;
    if (p.beta == 0.0) {
      EXPECT_EQ(identify::cell_plant(c).robot.velocity_feedforward, 0.0) << c.velocity_feedforward.value;
    }
    // the twin carries a tool mass only where the data tells one from none
    if (p.tool_mass == 0.0) {
      EXPECT_EQ(identify::cell_plant(c).tool_mass, 0.0) << c.tool_mass.lo << " .. " << c.tool_mass.hi;
    } else {
      EXPECT_LT(relative(identify::cell_plant(c).tool_mass, p.tool_mass), 0.05) << c.tool_mass.value;
    }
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
  int fn = 0, zeta = 0, beta = 0, ke = 0, ce = 0, gap = 0, fc = 0, sigma = 0, bias = 0, mass = 0, delays = 0;
  for (int seed = 1; seed <= runs; ++seed) {
    const IdentifiedCell c = identify_plant(p, 0.03, 16, static_cast<std::uint64_t>(seed));
    fn += c.natural_frequency_hz.covers(p.fn);
    zeta += c.damping_ratio.covers(p.zeta);
    beta += c.velocity_feedforward.covers(p.beta);
    ke += c.contact_stiffness.covers(p.ke);
    ce += c.contact_damping.covers(p.ce);
    gap += c.gap.covers(p.gap);
    fc += c.sensor_cutoff_hz.covers(p.fc);
    sigma += c.noise_std.covers(0.03);
    bias += c.bias.covers(0.0);
    mass += c.tool_mass.covers(0.0);
    delays += c.command_delay.value == p.command_delay && c.sensor_delay.value == p.sensor_delay;
  }
  std::printf(
      "coverage of %d: fn %d, zeta %d, beta %d, k_e %d, c_e %d, gap %d, f_s %d, sigma %d, bias %d, m_t %d; delays "
      "exact %d\n",
      runs, fn, zeta, beta, ke, ce, gap, fc, sigma, bias, mass, delays);
  // at least 90 of 100 for a 95 % interval
  const int need = (9 * runs) / 10;
  EXPECT_GE(fn, need);
  EXPECT_GE(zeta, need);
  EXPECT_GE(beta, need);
  EXPECT_GE(ke, need);
  EXPECT_GE(ce, need);
  EXPECT_GE(gap, need);
  EXPECT_GE(fc, need);
  EXPECT_GE(sigma, need);
  EXPECT_GE(bias, need);
  EXPECT_GE(mass, need);
  EXPECT_EQ(delays, runs);
}

TEST(Fit, RefusesDataNeverInContact) {
  // the surface 50 mm away, beyond the 25 mm of travel: the experiment ends without contact
  Plant p = kPlants[0];
  p.gap = 0.05;
  identify::ExperimentOutcome outcome{};
  const auto data = identify::simulate_experiment(scenario_of(p, 0.03, 16), ExperimentParams{}, 120.0, &outcome);
  EXPECT_EQ(outcome, identify::ExperimentOutcome::no_contact);
  try {
    identify::fit_cell(data);
    FAIL() << "fitted data that never touched the surface";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("never in contact"), std::string::npos) << e.what();
  }
}

// a contact that pushes less the faster the tool presses (before the model had the tool's mass, the
// Panda's gave c_e = -236 N*s/m and a gap of -58 mm, a cell tune could only refuse): refused, naming c_e
TEST(Fit, RefusesNegativeContactDamping) {
  const Plant p = kPlants[1];  // 3000 N/m, no damping, 300 Hz sensor without delay
  auto data = identify::simulate_experiment(scenario_of(p, 0.0, 0), ExperimentParams{});
  // the measured force rebuilt as the model's, with c_e = -5 N*s/m: spring and damper, then the filter
  const double ts = data.sample_time;
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * p.fc * ts);
  const double surface = data.x_measured.front() + p.gap;
  for (std::size_t k = 1; k < data.size(); ++k) {
    const double depth = data.x_measured[k] - surface;
    const double f = depth > 0.0 ? p.ke * depth - 5.0 * (data.x_measured[k] - data.x_measured[k - 1]) / ts : 0.0;
    data.f_measured[k] = data.f_measured[k - 1] + alpha * (f - data.f_measured[k - 1]);
  }
  try {
    const IdentifiedCell cell = identify::fit_cell(data);
    FAIL() << "fitted a contact with negative damping: c_e " << cell.contact_damping.value << " .. "
           << cell.contact_damping.hi << ", k_e " << cell.contact_stiffness.value;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no physical contact (c_e = -"), std::string::npos) << e.what();
  }
}

TEST(Fit, RefusesNoExcitationInFreeSpace) {
  // a free-space "PRBS" of 1 um: below the 10 um the position loop needs
  ExperimentParams params;
  params.amplitude = 1e-6;
  const auto data = identify::simulate_experiment(scenario_of(kPlants[0], 0.03, 16), params);
  try {
    identify::fit_cell(data);
    FAIL() << "fitted a position loop that was never excited";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no excitation in free space"), std::string::npos) << e.what();
  }
}

TEST(Fit, RefusesTooFewSamples) {
  auto data = identify::simulate_experiment(scenario_of(kPlants[0], 0.03, 16), ExperimentParams{});
  for (auto* column : {&data.t, &data.x_command, &data.x_measured, &data.f_measured}) column->resize(150);
  data.phase.resize(150);
  try {
    identify::fit_cell(data);
    FAIL() << "fitted 150 samples";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("too few samples: 150"), std::string::npos) << e.what();
  }
}

TEST(Experiment, KeepsItsTravelAndForceLimits) {
  // the softest contact of the family at the largest gap: the press must stay within the travel
  const Plant& p = kPlants[2];
  const ExperimentParams params;
  identify::ExperimentOutcome outcome{};
  const auto d = identify::simulate_experiment(scenario_of(p, 0.03, 16), params, 120.0, &outcome);
  EXPECT_EQ(outcome, identify::ExperimentOutcome::completed);
  const double x0 = d.x_command.front();
  double force = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    EXPECT_LE(std::abs(d.x_command[k] - x0), params.travel_limit + 1e-12) << k;
    force = std::max(force, d.f_measured[k]);
    // free space moves away from the part only
    if (d.phase[k] == identify::Phase::free) {
      EXPECT_LE(d.x_command[k], x0 + 1e-15) << k;
    }
  }
  EXPECT_LT(force, params.force_limit);
  EXPECT_EQ(d.phase.back(), identify::Phase::retract);
  EXPECT_EQ(d.x_command.back(), x0);
}

TEST(Experiment, ForceAboveItsLimitRetracts) {
  // a limit just above the press force on the stiffest contact: the PRBS in contact trips it
  ExperimentParams params;
  params.contact_force = 1.0;
  params.force_limit = 1.05;
  identify::ExperimentOutcome outcome{};
  const auto d = identify::simulate_experiment(scenario_of(kPlants[1], 0.03, 16), params, 120.0, &outcome);
  EXPECT_EQ(outcome, identify::ExperimentOutcome::force_limit);
  EXPECT_EQ(d.phase.back(), identify::Phase::retract);
  EXPECT_EQ(d.x_command.back(), d.x_command.front());
}

TEST(Experiment, StepAllocatesNothingAndNeverThrows) {
  // step() is noexcept and the experiment holds no container: its size is fixed
  static_assert(noexcept(std::declval<identify::IdentificationExperiment&>().step(0.0)));
  identify::IdentificationExperiment e = identify::identification_experiment(ExperimentParams{}, 0.001, -0.002);
  EXPECT_EQ(e.step(0.0).x_command, -0.002);
  EXPECT_EQ(e.outcome(), identify::ExperimentOutcome::running);
}

TEST(Cell, YamlLoadsWithLoadScenarioAndSimulates) {
  const IdentifiedCell c = identify_plant(kPlants[0], 0.03, 16, 3);
  const auto path = std::filesystem::temp_directory_path() / "grindforce-test-identify-cell.yaml";
  std::ofstream(path) << identify::cell_yaml(c, "my-cell");
  const sim::Scenario s = sim::load_scenario(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(s.name, "my-cell");
  EXPECT_DOUBLE_EQ(s.plant.environment.stiffness, std::stod(fmt_value(c.contact_stiffness.value)));
  EXPECT_EQ(s.plant.robot.delay_samples, c.command_delay.value);
  ASSERT_TRUE(s.identified.has_value());
  EXPECT_LE(s.identified->stiffness_lo, s.plant.environment.stiffness);
  EXPECT_GE(s.identified->stiffness_hi, s.plant.environment.stiffness);
  ASSERT_NE(s.find_controller("dpavic"), nullptr);
  // the paper's DPAVIC set runs on the twin and presses 5 N
  sim::Simulation simulation(s, *s.find_controller("dpavic"));
  sim::Trace trace;
  simulation.run(trace);
  EXPECT_NEAR(trace.f_contact.back(), 5.0, 0.5);
}

TEST(Cell, RefusesAnIdentifiedSectionThatIsNotAnInterval) {
  const IdentifiedCell c = identify_plant(kPlants[0], 0.03, 16, 3);
  std::string yaml = identify::cell_yaml(c, "bad");
  const auto k = yaml.find("  stiffness: [");
  yaml.replace(k, yaml.find('\n', k) - k, "  stiffness: [500, 100]");
  try {
    sim::parse_scenario(yaml, "bad.yaml");
    FAIL() << "took a reversed stiffness interval";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("identified.stiffness"), std::string::npos) << e.what();
  }
}

TEST(Trace, ReadsItsOwnCsvBackWithThePhases) {
  const auto data = identify::simulate_experiment(scenario_of(kPlants[0], 0.03, 16), ExperimentParams{});
  const auto back = identify::parse_identification_trace(identify::identification_csv(data), "t.csv");
  ASSERT_EQ(back.size(), data.size());
  EXPECT_TRUE(back.phases_labelled);
  EXPECT_EQ(back.phase, data.phase);
  EXPECT_EQ(back.f_measured, data.f_measured);
  EXPECT_NEAR(back.sample_time, 0.001, 1e-12);
}

TEST(Trace, UnlabelledPhasesFoundFromTheData) {
  auto data = identify::simulate_experiment(scenario_of(kPlants[0], 0.03, 16), ExperimentParams{});
  const auto truth = data.phase;
  identify::label_phases(data);
  // rest while nothing moves, then contact where the force stands above the rest level
  EXPECT_EQ(data.phase.front(), identify::Phase::rest);
  std::size_t agree = 0, in_contact = 0;
  for (std::size_t k = 0; k < data.size(); ++k)
    if (truth[k] == identify::Phase::contact) ++in_contact, agree += data.phase[k] == identify::Phase::contact;
  EXPECT_GT(agree, in_contact * 9 / 10);
  // and the fit on found phases gives the same cell within its intervals
  const IdentifiedCell c = identify::fit_cell(data);
  EXPECT_TRUE(c.contact_stiffness.covers(kPlants[0].ke)) << c.contact_stiffness.value;
  EXPECT_EQ(c.command_delay.value, kPlants[0].command_delay);
}

// a stiff contact behind a slow loop with a 65 Hz sensor: its filtered, 16-bit reading repeats by
// chance in about a fifth of the cycles, which a runtime's trace with every robot report fresh must
// keep; leaving them out as held readings (they fall where the force changes little) put the cutoff
// 27 % high on loopback
TEST(Trace, ChanceRepeatsOfAQuantisedReadingDoNotBiasTheCutoff) {
  const Plant p{59.99, 0.583, 2, 1086.0, 1.0, 0.00253, 65.47, 0, 0.0, 0.0};
  const auto data = identify::simulate_experiment(scenario_of(p, 0.03, 16, 3), ExperimentParams{});
  // the runtime's trace: every cycle on time, every robot report fresh
  std::string csv = "t,x_command,x_measured,f_measured,period_ns,latency_ns,phase\n";
  std::size_t repeats = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    char line[256];
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,1000000,999000,%s\n", data.t[k], data.x_command[k],
                  data.x_measured[k], data.f_measured[k], std::string(identify::phase_name(data.phase[k])).c_str());
    csv += line;
    repeats += k > 0 && data.f_measured[k] == data.f_measured[k - 1];
  }
  ASSERT_GT(repeats, data.size() / 10);
  const auto trace = identify::parse_identification_trace(csv, "trace.csv");
  EXPECT_EQ(std::count(trace.f_fresh.begin(), trace.f_fresh.end(), 0), 0);
  const IdentifiedCell c = identify::fit_cell(trace);
  EXPECT_TRUE(c.sensor_cutoff_hz.covers(p.fc)) << c.sensor_cutoff_hz.value;
  EXPECT_LT(relative(c.sensor_cutoff_hz.value, p.fc), 0.05) << c.sensor_cutoff_hz.value;
  EXPECT_TRUE(c.contact_damping.covers(p.ce)) << c.contact_damping.value;
  // a repeat in a cycle without a robot report is a held reading, left out
  const std::string stale =
      "t,x_command,x_measured,f_measured,latency_ns\n0,0,0,1,-1\n0.001,0,0,1,999000\n"
      "0.002,0,0,1,-1\n0.003,0,0,2,-1\n";
  EXPECT_EQ(identify::parse_identification_trace(stale, "s.csv").f_fresh, (std::vector<char>{1, 1, 0, 1}));
}

// the hardware on its own clock: at a stale cycle (no robot report) it missed that cycle's command
// and stepped the previous one again; the rows whose delay line holds that command are not the
// model's, though their own positions are fresh. Before they were left out a 60 Hz, zeta 0.58 loop
// behind 2 samples came out at 63.7 Hz, zeta 0.655 on loopback
TEST(Fit, StaleReportsInTheCommandDelayLineAreLeftOut) {
  const Plant p{59.99, 0.583, 2, 1086.0, 1.0, 0.00253, 65.47, 0, 0.0, 0.0};
  const sim::Scenario s = scenario_of(p, 0.0, 0);
  auto data = identify::simulate_experiment(s, ExperimentParams{});
  // the commands the hardware stepped: at the first 8 steps of the free-space PRBS, the previous one
  std::vector<double> stepped = data.x_command;
  std::vector<char> fresh(data.size(), 1);
  int missed = 0;
  for (std::size_t k = 1; k < data.size() && missed < 8; ++k)
    if (data.phase[k] == identify::Phase::free && data.x_command[k] != data.x_command[k - 1]) {
      stepped[k] = data.x_command[k - 1];
      fresh[k] = 0;
      ++missed;
    }
  ASSERT_EQ(missed, 8);
  // the positions the robot reported (the last one again where it did not), the rest as simulated
  sim::PositionLoop robot;
  robot.configure(s.plant.robot, data.sample_time);
  robot.reset(data.x_measured[0]);
  double x = data.x_measured[0], worst = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double reported = fresh[k] ? x : data.x_measured[k - 1];
    if (data.phase[k] != identify::Phase::free && data.phase[k] != identify::Phase::rest)
      worst = std::max(worst, std::abs(x - data.x_measured[k]));
    data.x_measured[k] = reported;
    x = robot.step(stepped[k]);
  }
  ASSERT_LT(worst, 1e-12);
  data.x_fresh = fresh;
  const IdentifiedCell c = identify::fit_cell(data);
  EXPECT_LT(relative(c.natural_frequency_hz.value, p.fn), 1e-6) << c.natural_frequency_hz.value;
  EXPECT_LT(relative(c.damping_ratio.value, p.zeta), 1e-6) << c.damping_ratio.value;
  EXPECT_EQ(c.command_delay.value, p.command_delay);
}

// the clocks' phase on loopback: for stretches of cycles the robot's report took a cycle longer
// (latency 2 ms for the usual 1 ms) and carried the hardware's previous step, position and force;
// each position is moved back to its own sample. Taken for the cycles they came in (the reports of 1 ms, the
// fewer, left out as off the median), half the reports of one run put a 60 Hz loop behind 2 samples
// at 68.6 Hz with no delay
TEST(Trace, ReportsThatTookACycleLongerAreMovedToTheirSample) {
  const Plant p{59.99, 0.583, 2, 1086.0, 1.0, 0.00253, 65.47, 0, 0.0, 0.0};
  const auto data = identify::simulate_experiment(scenario_of(p, 0.0, 0), ExperimentParams{});
  std::string csv = "t,x_command,x_measured,f_measured,period_ns,latency_ns,phase\n";
  for (std::size_t k = 0; k < data.size(); ++k) {
    // in six cycles of ten the report brings the previous sample (the sixth sample is never reported)
    const bool late = k % 10 >= 1 && k % 10 <= 6;
    const std::size_t from = late ? k - 1 : k;
    char line[256];
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,1000000,%s,%s\n", data.t[k], data.x_command[k],
                  data.x_measured[from], data.f_measured[from], late ? "1999000" : "999000",
                  std::string(identify::phase_name(data.phase[k])).c_str());
    csv += line;
  }
  const auto trace = identify::parse_identification_trace(csv, "trace.csv");
  ASSERT_EQ(trace.size(), data.size());
  // the late reports in their own samples, the sample never reported and the forces around them left out
  EXPECT_EQ(trace.x_measured[2012], data.x_measured[2012]);
  EXPECT_EQ(trace.x_fresh[2012], 1);
  EXPECT_EQ(trace.f_fresh[2012], 0);
  EXPECT_EQ(trace.x_fresh[2016], 0);
  const IdentifiedCell c = identify::fit_cell(trace);
  EXPECT_LT(relative(c.natural_frequency_hz.value, p.fn), 1e-6) << c.natural_frequency_hz.value;
  EXPECT_LT(relative(c.damping_ratio.value, p.zeta), 1e-6) << c.damping_ratio.value;
  EXPECT_EQ(c.command_delay.value, p.command_delay);
  EXPECT_LT(relative(c.contact_stiffness.value, p.ke), 1e-6) << c.contact_stiffness.value;
  EXPECT_LT(relative(c.sensor_cutoff_hz.value, p.fc), 1e-6) << c.sensor_cutoff_hz.value;
  EXPECT_EQ(c.sensor_delay.value, p.sensor_delay);
}

}  // namespace
