#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <numbers>

#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {
namespace {

struct RunResult {
  Scenario scenario;
  Trace trace;
};

RunResult run(const std::string& scenario, const std::string& controller, const std::vector<Override>& sets = {}) {
  RunResult r{load_scenario(scenario, sets), {}};
  const ControllerSpec* c = r.scenario.find_controller(controller);
  EXPECT_NE(c, nullptr) << controller;
  Simulation sim(r.scenario, *c);
  sim.run(r.trace);
  return r;
}

// mean of f_contact - f_d over the last `seconds` of the run
double tail_mean_error(const RunResult& r, double seconds) {
  const std::size_t n = r.trace.size();
  const auto from = n - static_cast<std::size_t>(seconds / r.scenario.sample_time);
  double sum = 0.0;
  for (std::size_t k = from; k < n; ++k) sum += r.trace.f_contact[k] - r.trace.f_desired[k];
  return sum / static_cast<double>(n - from);
}

constexpr const char* kSpringScenario = R"(
duration: 10.0
sample_time: 0.001
force: {desired: 5.0}
plant:
  robot: {model: ideal}
  environment: {stiffness: 2000.0}
sensor: {model: ideal}
controllers:
  cic: {m: 1.0, b: 50.0, k: 50.0}
)";

// CIC on a spring, ideal robot and sensor, no gap: the loop is the linear difference equation
//   s(k) = A s(k-1) + B f_d,  s = (dx, dx'),  f_e(k) = k_e dx(k-1),
// solved here in closed form, s(k) = s* + A^(k+1) (s(-1) - s*) with s(-1) = 0, by Sylvester's formula
// A^n = (l1^n (A - l2 I) - l2^n (A - l1 I)) / (l1 - l2) over A's eigenvalues l1, l2.
TEST(Simulation, CicOnASpringMatchesTheClosedFormSolution) {
  const Scenario s = parse_scenario(kSpringScenario, "spring");
  Trace trace;
  Simulation(s, s.controllers.front()).run(trace);

  const double m = 1.0, b = 50.0, k = 50.0, ke = 2000.0, ts = 0.001, fd = 5.0;
  using C = std::complex<double>;
  // A from ddx = (fd - (k + ke) dx - b dx')/m, dx' += ts ddx, dx += ts dx'
  const double a11 = 1.0 - ts * ts * (k + ke) / m, a12 = ts * (1.0 - ts * b / m);
  const double a21 = -ts * (k + ke) / m, a22 = 1.0 - ts * b / m;
  const C tr = a11 + a22, det = a11 * a22 - a12 * a21;
  const C disc = std::sqrt(tr * tr - 4.0 * det);
  const C l1 = (tr + disc) / 2.0, l2 = (tr - disc) / 2.0;
  const double dx_star = fd / (k + ke);
  double worst = 0.0;
  for (std::size_t i = 1; i < trace.size(); ++i) {
    // f_e(i) = ke * dx(i-1) = ke * [dx* + (A^i (-s*))_0]
    const double n = static_cast<double>(i);
    const C p1 = std::pow(l1, n), p2 = std::pow(l2, n);
    const C first = (p1 * (a11 - l2) - p2 * (a11 - l1)) / (l1 - l2);  // (A^n)_00
    const double f_exact = ke * (dx_star - first.real() * dx_star);
    worst = std::max(worst, std::abs(trace.f_contact[i] - f_exact));
  }
  EXPECT_EQ(trace.f_contact[0], 0.0);
  EXPECT_LT(worst, 1e-9);
  // and it ends at the stiffness-divided steady state k_e/(k + k_e) * f_d
  EXPECT_NEAR(trace.f_contact.back(), fd * ke / (k + ke), 1e-6);
}

// the adaptive laws remove the steady error on the flat and on the slope
TEST(Simulation, AdaptiveLawsReachZeroSteadyErrorOnFlatAndSlope) {
  for (const char* scenario : {"paper-6.1-flat", "paper-6.2-slope"}) {
    for (const char* controller : {"avic", "dpavic"}) {
      // with the scenario's noisy sensor, the mean error is zero to within the noise
      const RunResult noisy = run(scenario, controller);
      EXPECT_LT(std::abs(tail_mean_error(noisy, 3.0)), 0.005) << scenario << " " << controller;
      EXPECT_EQ(noisy.trace.faults, 0u);
      // with an ideal sensor, zero to within 2e-3 N: on the slope DPAVIC's last 1.0 mN decays with
      // the adaptation's slow mode (a time constant of about 400 s, `grindforce stability`)
      const RunResult ideal = run(scenario, controller, {{"sensor.model", "ideal"}});
      EXPECT_LT(std::abs(tail_mean_error(ideal, 3.0)), 2e-3) << scenario << " " << controller;
    }
  }
}

// CIC (k = 0) keeps the error b * v of a receding surface: on the slope f_e - f_d = -b v tan(angle)
TEST(Simulation, CicKeepsASteadyErrorOnTheSlope) {
  const RunResult r = run("paper-6.2-slope", "cic", {{"sensor.model", "ideal"}});
  const double b = r.scenario.find_controller("cic")->params.b;
  const auto& surf = r.scenario.plant.environment.surface;
  const double expected = -b * surf.feed_speed * std::tan(surf.angle_deg * std::numbers::pi / 180.0);
  EXPECT_LT(expected, -0.03);
  EXPECT_NEAR(tail_mean_error(r, 3.0), expected, 0.02 * std::abs(expected));
  // while on the flat it has none
  const RunResult flat = run("paper-6.1-flat", "cic", {{"sensor.model", "ideal"}});
  EXPECT_LT(std::abs(tail_mean_error(flat, 3.0)), 1e-3);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// the same scenario and seed give the same trace, bit for bit; another seed another noise
TEST(Simulation, RunsAreBitIdenticalForASeed) {
  const RunResult a = run("paper-6.3-curvature", "dpavic");
  const RunResult b = run("paper-6.3-curvature", "dpavic");
  for (auto column : {&Trace::t, &Trace::f_reference, &Trace::f_measured, &Trace::f_contact, &Trace::x_command,
                      &Trace::dx, &Trace::gamma})
    EXPECT_TRUE(same_bits(a.trace.*column, b.trace.*column));
  // rerunning the same Simulation object into the same trace repeats it too
  Simulation sim(a.scenario, *a.scenario.find_controller("dpavic"));
  Trace again = a.trace;
  sim.run(again);
  EXPECT_TRUE(same_bits(again.f_measured, a.trace.f_measured));
  const RunResult other = run("paper-6.3-curvature", "dpavic", {{"seed", "64"}});
  EXPECT_FALSE(same_bits(other.trace.f_measured, a.trace.f_measured));
}

// the sample order of the spec: row k holds f_e(k) from x(k) = x_c(k-1) with an ideal robot
// a simulation given another controller runs as a new one with that controller: every column bit
// for bit, on the 1-D plant (with sensor noise and the weight identified) and on the pad
TEST(Simulation, AnotherControllerOnTheSamePlantRunsAsANewSimulation) {
  for (const char* name : {"paper-6.2-slope", "pad-6.1-flat"}) {
    const Scenario s = load_scenario(name);
    const ControllerSpec& first = s.controllers.front();
    const ControllerSpec& last = s.controllers.back();
    ASSERT_NE(first.name, last.name) << name;
    Trace fresh, reused;
    Simulation(s, last).run(fresh);
    Simulation sim(s, first);
    sim.run(reused);
    sim.set_controller(last);
    sim.run(reused);
    EXPECT_TRUE(reused.f_contact == fresh.f_contact) << name;
    EXPECT_TRUE(reused.f_measured == fresh.f_measured) << name;
    EXPECT_TRUE(reused.dx == fresh.dx && reused.gamma == fresh.gamma && reused.delta_b == fresh.delta_b) << name;
    EXPECT_EQ(reused.faults, fresh.faults) << name;
  }
}

// a refused controller leaves the one in use
TEST(Simulation, ARefusedControllerLeavesTheOneInUse) {
  const Scenario s = load_scenario("paper-6.1-flat");
  Simulation sim(s, s.controllers.back());
  Trace before, after;
  sim.run(before);
  ControllerSpec bad = s.controllers.back();
  bad.params.m = -1.0;
  EXPECT_THROW(sim.set_controller(bad), std::invalid_argument);
  sim.run(after);
  EXPECT_TRUE(after.f_contact == before.f_contact);
}

TEST(Simulation, TraceRowsFollowTheSpecsSampleOrder) {
  const Scenario s = parse_scenario(kSpringScenario, "spring");
  Trace trace;
  Simulation(s, s.controllers.front()).run(trace);
  for (std::size_t k = 1; k < 100; ++k) {
    EXPECT_DOUBLE_EQ(trace.f_contact[k], 2000.0 * std::max(0.0, trace.x_command[k - 1]));
    EXPECT_EQ(trace.x_command[k], trace.x_reference[k] + trace.dx[k]);
    EXPECT_EQ(trace.t[k], static_cast<double>(k) * 0.001);
  }
}

// an initial gap: no force until the tool has crossed it
TEST(Simulation, ToolApproachesThroughTheGap) {
  const RunResult r = run("paper-6.1-flat", "dpavic", {{"sensor.model", "ideal"}});
  EXPECT_EQ(r.trace.f_contact[0], 0.0);
  EXPECT_EQ(r.trace.x_reference[0], -0.002371);
  std::size_t first_contact = 0;
  while (r.trace.f_contact[first_contact] == 0.0) ++first_contact;
  EXPECT_GT(first_contact, 10u);
  EXPECT_GT(r.trace.x_command[first_contact], -0.002371);
}

// the paper's ordering in overshoot holds for DPAVIC against CIC on every built-in comparison
TEST(Simulation, DpavicOvershootsLessThanCicAndStaysInTheBand) {
  for (const char* scenario : {"paper-5-curved", "paper-6.1-flat", "paper-6.2-slope", "paper-6.3-curvature"}) {
    const RunResult cic = run(scenario, "cic");
    const RunResult dpavic = run(scenario, "dpavic");
    const auto mc = evaluate(cic.scenario, cic.trace).front();
    const auto md = evaluate(dpavic.scenario, dpavic.trace).front();
    EXPECT_LT(md.overshoot_pct, mc.overshoot_pct) << scenario;
    EXPECT_TRUE(md.settled) << scenario;
    EXPECT_LT(md.max_abs_error, 0.2) << scenario;
  }
}

// on the stiffness-disturbance plant the overshoot is the contact's, the peak before the disturbance
// starts at 3 s, and the disturbance's own peak is the one after it (both by hand from the trace)
TEST(Simulation, TheStiffnessDisturbanceIsMeasuredApartFromTheContact) {
  const RunResult r = run("paper-5-stiffness", "dpavic");
  const StepMetrics m = evaluate(r.scenario, r.trace).front();
  ASSERT_EQ(m.disturbance_start, 3.0);
  double before = 0.0, after = 0.0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    double& peak = r.trace.t[k] < 3.0 ? before : after;
    peak = std::max(peak, r.trace.f_contact[k]);
  }
  const double fd = r.scenario.force.desired;
  EXPECT_EQ(m.peak, before);
  EXPECT_DOUBLE_EQ(m.overshoot_pct, 100.0 * (before - fd) / fd);
  EXPECT_DOUBLE_EQ(m.disturbance_peak_pct, 100.0 * (after - fd) / fd);
  // here the disturbance drives the force higher than the contact did
  EXPECT_GT(m.disturbance_peak_pct, m.overshoot_pct);
  // and the errors after settling still cover it
  EXPECT_GE(m.max_abs_error, after - fd);
}

// the arm's samples live in whole huge pages: a block of 2 MiB or more is aligned to 2 MiB (so the
// kernel can back it with huge pages) and keeps its contents through growth; a smaller block is an
// ordinary one, and both are given back (a leak checker would see otherwise)
TEST(TraceMemory, ArmSamplesAreInWholeHugePages) {
  Trace tr;
  tr.arm.resize(10001);
  ASSERT_GE(tr.arm.size() * sizeof(ArmSample), kHugePageBytes);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(tr.arm.data()) % kHugePageBytes, 0U);
  for (std::size_t k = 0; k < tr.arm.size(); ++k) tr.arm[k].q[0] = static_cast<double>(k);
  EXPECT_EQ(tr.arm[5000].tool[3], 0.0) << "a new sample is zero";
  tr.arm.resize(30000);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(tr.arm.data()) % kHugePageBytes, 0U);
  EXPECT_EQ(tr.arm[10000].q[0], 10000.0);
  EXPECT_EQ(tr.arm[29999].q[0], 0.0);
  const Trace copy = tr;
  EXPECT_EQ(copy.arm[1234].q[0], 1234.0);
  HugePageAllocator<double> small;
  double* p = small.allocate(10);
  p[9] = 1.0;
  small.deallocate(p, 10);
  EXPECT_THROW((void)small.allocate(std::numeric_limits<std::size_t>::max() / 4), std::bad_array_new_length);
}

// size_trace gives a trace the sizes Simulation::prepare gives it (the columns, the arm's samples on
// the arm, none elsewhere), so that prepare then changes nothing: the same buffers
TEST(TraceMemory, SizeTraceIsWhatPrepareGives) {
  for (const char* name : {"paper-6.1-flat", "pad-6.1-flat", "panda-6.1-flat"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(name, {{"duration", "0.5"}, {"metrics.steady_after", "0.25"}});
    Trace sized;
    sized.arm.resize(3);
    size_trace(s, sized);
    EXPECT_EQ(sized.size(), s.samples());
    EXPECT_EQ(sized.gamma.size(), s.samples());
    EXPECT_EQ(sized.arm.size(), plant_traits(s.plant.model).arm ? s.samples() : 0U);
    if (std::string(name) == "panda-6.1-flat" && !panda_available()) continue;
    Simulation sim(s, s.controllers.back());
    const double* column = sized.f_contact.data();
    const ArmSample* arm = sized.arm.data();
    sim.prepare(sized);
    EXPECT_EQ(sized.f_contact.data(), column);
    EXPECT_EQ(sized.arm.data(), arm);
    Trace prepared;
    sim.prepare(prepared);
    EXPECT_EQ(prepared.size(), sized.size());
    EXPECT_EQ(prepared.arm.size(), sized.arm.size());
  }
}

}  // namespace
}  // namespace grindforce::sim
