// grindforce tune: a known optimum, robust feasibility, determinism across jobs, the budget, the
// override file it writes, and what it refuses (a repeated parameter, a result with no feasible set).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "grindforce/core/stability.hpp"
#include "grindforce/sim/override_file.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "grindforce/tune/tune_output.hpp"
#include "grindforce/tune/tuner.hpp"

namespace {

using grindforce::sim::parse_scenario;
using grindforce::tune::TuneOptions;
using grindforce::tune::TuneResult;

// CIC on an ideal robot, an ideal sensor and a pure spring, in contact from the start: the force
// follows a second-order step response with wn = sqrt(k_e/m) and zeta = b / (2 sqrt(m k_e)), whose
// integral squared error 25 (1 + 4 zeta^2) / (4 zeta wn) is least at zeta = 1/2, b = sqrt(m k_e)
constexpr const char* kSpring = R"(
name: spring
duration: 20.0
sample_time: 0.001
seed: 1
force:
  desired: 5.0
plant:
  gap: 0.0
  robot:
    model: ideal
  environment:
    stiffness: 4.0
    damping: 0.0
    surface:
      profile: flat
      feed_speed: 0.0
sensor:
  model: ideal
metrics:
  band: 0.2
  steady_after: 15.0
controllers:
  cic:
    m: 1.0
    b: 10.0
    k: 0.0
)";

TuneOptions ise_only_on_b() {
  TuneOptions o;
  o.controller = "cic";
  o.parameters = {"b"};
  o.weights = {.overshoot = 0.0, .band = 0.0, .settling = 0.0, .rms = 0.0, .ise = 1.0};
  o.stiffness_lo_factor = 1.0;
  o.stiffness_hi_factor = 1.0;
  o.delay_lo = 0;
  o.delay_hi = 0;
  o.evaluations = 200;
  o.jobs = 2;
  return o;
}

TEST(Tuner, FindsTheIseOptimalDampingOfASpringWithinOnePercent) {
  const auto scenario = parse_scenario(kSpring, "spring");
  const TuneResult r = grindforce::tune::tune(scenario, ise_only_on_b());
  ASSERT_TRUE(r.tuned().feasible) << r.tuned().rejection;
  const double expected = std::sqrt(1.0 * 4.0);  // sqrt(m k_e) [N*s/m]
  EXPECT_NEAR(r.tuned().values.at(0), expected, 0.01 * expected);
  // the start (b = 10, zeta = 2.5) costs more than the optimum
  EXPECT_GT(r.start().cost, r.tuned().cost);
}

TEST(Tuner, EveryFeasibleCandidatePassesTheVerdictAtTheRangesEnds) {
  const auto scenario = grindforce::sim::load_scenario("paper-6.1-flat");
  TuneOptions o;
  o.controller = "dpavic";
  o.evaluations = 400;
  o.jobs = 2;
  const TuneResult r = grindforce::tune::tune(scenario, o);
  // checked again here, independently of the tuner's grid
  grindforce::LoopPlant loop = grindforce::sim::loop_plant(scenario);
  const double k = scenario.plant.environment.stiffness;
  int feasible = 0;
  for (const auto& c : r.candidates) {
    if (!c.feasible) continue;
    ++feasible;
    auto p = grindforce::tune::apply(scenario.find_controller("dpavic")->params, r.space, c.values);
    p.ts = scenario.sample_time;
    for (const double kk : {k / 3.0, k * 3.0}) {
      for (const int d : {0, 2}) {
        loop.stiffness = kk;
        loop.robot_delay_samples = d;
        EXPECT_LE(grindforce::analyze_stability(p, loop).spectral_radius, 1.0 - o.stability_margin)
            << "candidate " << c.index << " at k_e " << kk << " N/m, delay " << d;
      }
    }
  }
  EXPECT_GT(feasible, 10);
  // and the tuned set beats the scenario's own on its worst plant
  EXPECT_TRUE(r.tuned().feasible);
  EXPECT_LT(r.tuned().cost, r.start().cost);
}

TEST(Tuner, TheSameSeedGivesTheSameResultWithOneAndTwoJobs) {
  const auto scenario = grindforce::sim::load_scenario("paper-6.2-slope");
  TuneOptions o;
  o.controller = "avic";
  o.evaluations = 120;
  o.seed = 7;
  o.jobs = 1;
  const TuneResult one = grindforce::tune::tune(scenario, o);
  o.jobs = 2;
  const TuneResult two = grindforce::tune::tune(scenario, o);
  ASSERT_EQ(one.candidates.size(), two.candidates.size());
  for (std::size_t i = 0; i < one.candidates.size(); ++i) {
    EXPECT_EQ(one.candidates[i].values, two.candidates[i].values) << "candidate " << i;
    EXPECT_EQ(one.candidates[i].cost, two.candidates[i].cost) << "candidate " << i;
  }
  EXPECT_EQ(one.best, two.best);
  EXPECT_EQ(grindforce::tune::tune_csv(one), grindforce::tune::tune_csv(two));
  // another seed searches elsewhere
  o.seed = 8;
  const TuneResult other = grindforce::tune::tune(scenario, o);
  EXPECT_NE(other.candidates.at(1).values, one.candidates.at(1).values);
}

TEST(Tuner, ABudgetOfOneSecondStopsWithTheBestSoFar) {
  const auto scenario = grindforce::sim::load_scenario("paper-6.1-flat");
  TuneOptions o;
  o.controller = "dpavic";
  o.evaluations = 10'000'000;
  o.budget_s = 1.0;
  o.jobs = 2;
  const TuneResult r = grindforce::tune::tune(scenario, o);
  EXPECT_TRUE(r.stopped_by_budget);
  EXPECT_GE(r.elapsed_s, 1.0);
  EXPECT_LT(r.elapsed_s, 30.0);  // it stopped (not a speed test: a loaded machine may take longer)
  EXPECT_LT(r.candidates.size(), 10'000'000U);
  // the best so far is the least cost of what was evaluated
  for (const auto& c : r.candidates) EXPECT_GE(c.cost, r.tuned().cost);
}

TEST(Tuner, TunedYamlIsAnOverrideFileTheScenarioReaderAccepts) {
  const auto scenario = parse_scenario(kSpring, "spring");
  TuneOptions o = ise_only_on_b();
  o.evaluations = 40;
  const TuneResult r = grindforce::tune::tune(scenario, o);
  const auto overrides = grindforce::sim::parse_override_file(grindforce::tune::tuned_yaml(scenario, r), "tuned.yaml");
  ASSERT_EQ(overrides.size(), 1U);
  EXPECT_EQ(overrides[0].key, "controllers.cic.b");
  const auto tuned = parse_scenario(kSpring, "spring", overrides);
  EXPECT_EQ(tuned.find_controller("cic")->params.b, r.tuned().values.at(0));  // full precision
}

TEST(Tuner, RefusesBadOptionsNamingThem) {
  const auto scenario = parse_scenario(kSpring, "spring");
  TuneOptions o = ise_only_on_b();
  o.parameters = {"q"};
  EXPECT_THROW(
      {
        try {
          grindforce::tune::tune(scenario, o);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("'q' is not a tunable parameter"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  o = ise_only_on_b();
  o.stiffness_hi_factor = 0.5;
  EXPECT_THROW(grindforce::tune::tune(scenario, o), std::invalid_argument);
  o = ise_only_on_b();
  o.weights = {.overshoot = 0.0, .band = 0.0, .settling = 0.0, .rms = 0.0, .ise = 0.0};
  EXPECT_THROW(grindforce::tune::tune(scenario, o), std::invalid_argument);
  o = ise_only_on_b();
  o.controller = "dpavic";
  EXPECT_THROW(grindforce::tune::tune(scenario, o), std::invalid_argument);
}

TEST(OverrideFile, ReadsNestedAndDottedKeysAndRefusesDuplicates) {
  const auto o = grindforce::sim::parse_override_file("controllers:\n  cic: {b: 7}\nseed: 3\n", "f.yaml");
  ASSERT_EQ(o.size(), 2U);
  EXPECT_EQ(o[0].key, "controllers.cic.b");
  EXPECT_EQ(o[0].value, "7");
  EXPECT_EQ(o[1].key, "seed");
  EXPECT_THROW(grindforce::sim::parse_override_file("seed: 3\nseed: 4\n", "f.yaml"), std::invalid_argument);
  EXPECT_THROW(grindforce::sim::parse_override_file("- 1\n- 2\n", "f.yaml"), std::invalid_argument);
}

// a parameter named twice is refused, naming it: its tuned.yaml would give the key twice
TEST(Tuner, RefusesARepeatedParameter) {
  const auto scenario = parse_scenario(kSpring, "spring");
  TuneOptions o = ise_only_on_b();
  o.parameters = {"b", "m", "b"};
  try {
    grindforce::tune::tune(scenario, o);
    ADD_FAILURE() << "a repeated parameter was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parameters: 'b' is given twice (entries 1 and 3)"), std::string::npos)
        << e.what();
  }
}

// no feasible candidate (a margin of 0.5: every mode decaying within two samples, which no damping
// of this spring gives): the result says so, and tuned_yaml refuses to write a set, naming the
// best candidate's verdict, rather than pass off another candidate as the scenario's parameters
TEST(Tuner, NoFeasibleSetGivesNoTunedYaml) {
  const auto scenario = parse_scenario(kSpring, "spring");
  TuneOptions o = ise_only_on_b();
  o.stability_margin = 0.5;
  o.evaluations = 20;
  const TuneResult r = grindforce::tune::tune(scenario, o);
  for (const auto& c : r.candidates) EXPECT_FALSE(c.feasible) << c.index;
  ASSERT_FALSE(r.tuned().feasible);
  try {
    static_cast<void>(grindforce::tune::tuned_yaml(scenario, r));
    ADD_FAILURE() << "tuned_yaml wrote an infeasible set";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no feasible set"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spectral radius"), std::string::npos) << e.what();
  }
  // the search log still has every candidate, none marked feasible
  const std::string csv = grindforce::tune::tune_csv(r);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), r.candidates.size() + 1);
}

}  // namespace
