// The exact verdict against the simulation: over random parameter sets, a loop judged stable
// settles in a 20 s run and one judged unstable does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "grindforce/core/physical_ranges.hpp"

#include "grindforce/core/random.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "support/property.hpp"

namespace grindforce::sim {
namespace {

constexpr const char* kBase = R"(
duration: 20.0
sample_time: 0.001
force: {desired: 5.0}
plant:
  robot: {model: ideal}
  environment: {stiffness: 2000.0}
sensor: {model: ideal}
controllers:
  cic: {m: 1.0, b: 10.0}
)";

// a uniform draw in [lo, hi), and a log-uniform one
double uniform(RandomEngine& rng, double lo, double hi) { return lo + (hi - lo) * uniform_open01(rng); }
double log_uniform(RandomEngine& rng, double lo, double hi) { return lo * std::pow(hi / lo, uniform_open01(rng)); }

// a random law, plant and sensor; the sensor has no noise or quantisation, so the run is the loop
Scenario random_scenario(RandomEngine& rng) {
  Scenario s = parse_scenario(kBase, "random");
  ImpedanceParams& p = s.controllers.front().params;
  const double law = uniform_open01(rng);
  p.law = law < 0.3 ? ImpedanceLaw::cic : (law < 0.6 ? ImpedanceLaw::avic : ImpedanceLaw::dpavic);
  p.m = log_uniform(rng, 0.3, 3.0);
  p.b = log_uniform(rng, 2.0, 80.0);
  p.k = uniform_open01(rng) < 0.5 ? 0.0 : uniform(rng, 0.0, 100.0);
  p.sigma = log_uniform(rng, 1e-4, 0.05);
  p.kp = uniform(rng, 0.1, 1.0);
  p.kd = uniform_open01(rng) < 0.3 ? 0.0 : uniform(rng, 0.0, 0.3);
  p.ki = uniform_open01(rng) < 0.3 ? 0.0 : log_uniform(rng, 1e-3, 0.5);
  p.use_ntd = p.law == ImpedanceLaw::dpavic;
  p.r = 100.0;
  p.h = 0.01;
  s.plant.environment.stiffness = log_uniform(rng, 100.0, 30000.0);
  s.plant.environment.damping = uniform_open01(rng) < 0.5 ? 0.0 : uniform(rng, 0.0, 10.0);
  if (uniform_open01(rng) < 0.5) {
    s.plant.robot.model = PositionLoopKind::second_order;
    s.plant.robot.natural_frequency_hz = uniform(rng, 15.0, 80.0);
    s.plant.robot.damping_ratio = uniform(rng, 0.5, 1.0);
  }
  s.plant.robot.delay_samples = static_cast<int>(uniform(rng, 0.0, 3.0));
  if (uniform_open01(rng) < 0.5) {
    s.sensor.model = SensorModelKind::realistic;
    s.sensor.bits = 0;
    s.sensor.cutoff_hz = uniform_open01(rng) < 0.5 ? 0.0 : uniform(rng, 30.0, 300.0);
    s.sensor.delay_samples = static_cast<int>(uniform(rng, 0.0, 3.0));
  }
  s.validate();
  return s;
}

// settled: finite, no faults, and the contact force varies by less than 1e-3 N over the last 2 s
bool settles(const Scenario& s) {
  Trace trace;
  Simulation(s, s.controllers.front()).run(trace);
  if (trace.faults > 0) return false;
  const std::size_t n = trace.size(), from = n - 2000;
  const auto [lo, hi] = std::minmax_element(trace.f_contact.begin() + static_cast<long>(from), trace.f_contact.end());
  return std::isfinite(*lo) && std::isfinite(*hi) && *hi - *lo < 1e-3 && *lo > 0.0;
}

// the verdict against 20 s runs of 200 random sets that are not within 1e-3 of the unit circle;
// with `transition`, each starts in free space behind a gap, its adaptation gated until contact
// and, for half of them, a guarded approach: the verdict is the law's in contact; with
// `tool_mass`, a tool of 0.01..3 kg beyond the sensor, whose inertia the sensor reads too; with
// `feedforward`, a second-order loop whose velocity feed-forward beta is 0..1.5
void expect_agreement(std::uint64_t seed, bool transition, bool tool_mass = false, bool feedforward = false) {
  RandomEngine rng(seed);
  int compared = 0, stable = 0, unstable = 0, skipped = 0;
  const int sets = grindforce::test::property_cases(200);
  for (int i = 0; i < 2 * sets && compared < sets; ++i) {
    Scenario s = random_scenario(rng);
    if (transition) {
      ImpedanceParams& q = s.controllers.front().params;
      q.adapt_from_contact = true;
      q.contact_threshold = uniform(rng, 0.02, 0.2);
      q.approach_speed = uniform_open01(rng) < 0.5 ? 0.0 : uniform(rng, 0.002, 0.02);
      s.plant.gap = uniform(rng, 0.0, 0.003);
    }
    if (tool_mass) s.plant.tool_mass = log_uniform(rng, 0.01, 3.0);
    if (feedforward) {
      s.plant.robot.model = PositionLoopKind::second_order;
      s.plant.robot.natural_frequency_hz = uniform(rng, 8.0, 80.0);
      s.plant.robot.damping_ratio = uniform(rng, 0.4, 1.0);
      s.plant.robot.velocity_feedforward = uniform(rng, 0.0, 1.5);
    }
    ImpedanceParams p = s.controllers.front().params;
    const StabilityVerdict v = analyze_stability(p, loop_plant(s));
    // within 1e-3 of the unit circle a 20 s run cannot tell
    if (std::abs(v.spectral_radius - 1.0) < 1e-3) {
      ++skipped;
      continue;
    }
    ++compared;
    (v.stable ? stable : unstable) += 1;
    EXPECT_EQ(settles(s), v.stable) << "set " << i << ": law " << to_string(p.law) << " m=" << p.m << " b=" << p.b
                                    << " k=" << p.k << " sigma=" << p.sigma << " kp=" << p.kp << " kd=" << p.kd
                                    << " ki=" << p.ki << " k_e=" << s.plant.environment.stiffness
                                    << " m_t=" << s.plant.tool_mass << " beta=" << s.plant.robot.velocity_feedforward
                                    << " rho=" << v.spectral_radius;
  }
  EXPECT_EQ(compared, sets);
  // both verdicts are well represented
  EXPECT_GT(stable, sets / 5);
  EXPECT_GT(unstable, sets / 5);
  std::printf("compared %d sets (%d stable, %d unstable), skipped %d near the unit circle\n", compared, stable, unstable,
              skipped);
}

TEST(StabilityAgreement, VerdictMatchesTheSimulationOnRandomSets) { expect_agreement(4242, false); }

// a tool's mass beyond the sensor (an arm's tool): its inertia is in the loop the verdict judges
TEST(StabilityAgreement, VerdictMatchesTheSimulationWithAToolMass) { expect_agreement(9191, false, true); }

// a loop with velocity feed-forward (an arm's joint PD on the error), with and without a tool mass
TEST(StabilityAgreement, VerdictMatchesTheSimulationWithVelocityFeedForward) {
  expect_agreement(5151, false, false, true);
  expect_agreement(5152, true, true, true);
}

// the contact transition: the verdict covers the law after the gate (and the guarded approach)
TEST(StabilityAgreement, VerdictMatchesTheGatedLawOnRandomSets) { expect_agreement(777, true); }

// every built-in scenario's controllers are stable on their own plant
TEST(StabilityAgreement, BuiltinScenariosAreStable) {
  for (const auto& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    for (const auto& c : s.controllers) EXPECT_FALSE(stability_refusal(s, c).has_value()) << name << " " << c.name;
  }
  // and a stiffer workpiece makes the 6.1 DPAVIC set refused, naming the nearest stable change
  const Scenario stiff = load_scenario("paper-6.1-flat", {{"plant.environment.stiffness", "6000"}});
  const auto refusal = stability_refusal(stiff, *stiff.find_controller("dpavic"));
  ASSERT_TRUE(refusal.has_value());
  EXPECT_NE(refusal->find("spectral radius"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("smallest stable b"), std::string::npos) << *refusal;
}

// the refusal also checks the stiffness a disturbance reaches, says when a loop is too large to
// check, and leaves the literal-lambda form (which the linearisation at rest cannot judge) alone
TEST(StabilityAgreement, RefusalCoversDisturbanceSizeAndForm) {
  const Scenario calm = load_scenario("paper-5-stiffness");
  EXPECT_FALSE(stability_refusal(calm, *calm.find_controller("dpavic")).has_value());
  const Scenario jump = load_scenario("paper-5-stiffness", {{"plant.environment.disturbance.kind", "step"},
                                                            {"plant.environment.disturbance.delta", "20000"}});
  const auto refusal = stability_refusal(jump, *jump.find_controller("dpavic"));
  ASSERT_TRUE(refusal.has_value());
  EXPECT_NE(refusal->find("22000"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("disturbance"), std::string::npos) << *refusal;
  const Scenario late = load_scenario("paper-6.1-flat", {{"plant.robot.delay_samples", "40"}});
  const auto unchecked = stability_refusal(late, *late.find_controller("cic"));
  ASSERT_TRUE(unchecked.has_value());
  EXPECT_NE(unchecked->find("cannot be checked"), std::string::npos) << *unchecked;
  const Scenario literal = load_scenario("paper-6.1-flat", {{"plant.environment.stiffness", "20000"},
                                                            {"controllers.dpavic.adaptation", "literal_lambda"}});
  EXPECT_FALSE(stability_refusal(literal, *literal.find_controller("dpavic")).has_value());
  const auto report = stability_report(literal, *literal.find_controller("dpavic"), 10.0, 1e5);
  EXPECT_NE(stability_json(literal, {report}).find("\"exact\": false"), std::string::npos);
}

// the verdict at the ends of every physical range (physical_ranges.hpp) agrees with a run

// the base of the range cases: CIC and DPAVIC behind a second-order robot and a filtering sensor
constexpr const char* kRangeBase = R"(
duration: 20.0
sample_time: 0.001
force: {desired: 5.0}
plant:
  robot: {model: second_order, natural_frequency_hz: 50.0, damping_ratio: 0.9}
  environment: {stiffness: 300.0, damping: 5.0}
sensor: {model: realistic, bits: 0, cutoff_hz: 100.0}
controllers:
  cic: {m: 1.0, b: 10.0}
  dpavic: {m: 1.0, b: 5.0, sigma: 0.003, kp: 0.4, kd: 0.1, ki: 0.001, r: 100.0, h: 0.01}
)";

// a run decays when its force error over the last quarter is under half that of the second, or
// already negligible; one that faults, leaves the finite numbers, keeps ringing or ends with an error
// as large as the desired force (out of contact: a runaway whose middle went far past it) does not
bool decays(const Scenario& s, const ControllerSpec& c) {
  Trace trace;
  Simulation(s, c).run(trace);
  if (trace.faults > 0) return false;
  const std::size_t n = trace.size();
  const auto worst = [&](std::size_t from, std::size_t to) {
    double e = 0.0;
    for (std::size_t k = from; k < to; ++k) e = std::max(e, std::abs(trace.f_contact[k] - trace.f_desired[k]));
    return e;
  };
  const double mid = worst(n / 4, n / 2), last = worst(3 * n / 4, n);
  return std::isfinite(mid) && std::isfinite(last) && (last < 1e-6 || last < 0.5 * mid) &&
         last < std::abs(trace.f_desired.back());
}

TEST(StabilityAgreement, VerdictMatchesTheSimulationAtTheEndsOfEveryRange) {
  namespace r = grindforce::ranges;
  struct End {
    std::string key;
    double value;
  };
  const auto ends = [](const std::string& key, r::Range range) {
    return std::vector<End>{{key, range.lo}, {key, range.hi}};
  };
  std::vector<End> cases;
  for (const auto& list :
       {ends("plant.environment.stiffness", r::kStiffness), ends("plant.environment.damping", r::kContactDamping),
        ends("plant.robot.natural_frequency_hz", r::kFrequency), ends("plant.robot.damping_ratio", r::kDampingRatio),
        std::vector<End>{{"sensor.cutoff_hz", r::kFrequency.lo}, {"sensor.cutoff_hz", 499.0}},
        ends("controllers.NAME.m", r::kMass), ends("controllers.NAME.b", r::kDamping),
        ends("controllers.NAME.k", r::kTargetStiffness), ends("controllers.NAME.kd", r::kGain),
        std::vector<End>{{"controllers.NAME.kp", 1e-6}, {"controllers.NAME.kp", r::kGain.hi}},
        ends("controllers.NAME.ki", r::kGain), std::vector<End>{{"plant.tool_mass", 0.05}, {"plant.tool_mass", 100.0}},
        std::vector<End>{{"plant.robot.velocity_feedforward", 1.0}, {"plant.robot.velocity_feedforward", 10.0}}})
    cases.insert(cases.end(), list.begin(), list.end());
  int compared = 0, stable = 0, marginal = 0;
  for (const std::string law : {"cic", "dpavic"}) {
    for (const auto& e : cases) {
      std::string key = e.key;
      if (const auto at = key.find("NAME"); at != std::string::npos) key.replace(at, 4, law);
      // the PID gains are DPAVIC's alone
      if (law == "cic" && (key.ends_with(".kp") || key.ends_with(".kd") || key.ends_with(".ki"))) continue;
      std::ostringstream text;
      text.precision(17);
      text << e.value;
      const std::string value = text.str();
      const Scenario s = parse_scenario(kRangeBase, "ranges", {{key, value}});
      const ControllerSpec& c = *s.find_controller(law);
      ImpedanceParams p = c.params;
      const StabilityVerdict v = analyze_stability(p, loop_plant(s));
      ASSERT_TRUE(std::isfinite(v.spectral_radius)) << key << "=" << value;
      // within 1e-3 of the unit circle a 20 s run cannot tell
      if (std::abs(v.spectral_radius - 1.0) < 1e-3) {
        ++marginal;
        continue;
      }
      ++compared;
      stable += v.stable ? 1 : 0;
      EXPECT_EQ(decays(s, c), v.stable) << law << " " << key << "=" << value << ": rho=" << v.spectral_radius;
    }
  }
  std::printf("compared %d range ends (%d stable), %d within 1e-3 of the unit circle\n", compared, stable, marginal);
  EXPECT_GT(compared, 20);
  EXPECT_GT(stable, 5);
  EXPECT_GT(compared - stable, 5);
}

}  // namespace
}  // namespace grindforce::sim
