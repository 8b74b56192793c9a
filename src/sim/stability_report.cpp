#include "grindforce/sim/stability_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::sim {
namespace {

std::string json_optional(const std::optional<double>& v) { return v ? io::json_number(*v) : "null"; }

// the change to suggest for an unstable loop, as text
std::string nearest_change(const StabilityReport& r) {
  if (r.largest_stable_sigma) return fmt::format("the largest stable sigma is {:.6g}", *r.largest_stable_sigma);
  if (r.smallest_stable_damping) return fmt::format("the smallest stable b is {:.6g} N*s/m", *r.smallest_stable_damping);
  if (r.margin) return fmt::format("it is stable for k_e in [{:.6g}, {:.6g}] N/m", r.margin->lo, r.margin->hi);
  return "no stable sigma, b or stiffness was found nearby";
}

}  // namespace

LoopPlant loop_plant(const Scenario& s) { return loop_plant_at(s, s.plant.environment.stiffness); }

LoopPlant loop_plant_at(const Scenario& s, double stiffness) {
  LoopPlant m;
  m.stiffness = stiffness;
  m.damping = s.plant.environment.damping;
  m.robot_second_order = s.plant.robot.model == PositionLoopKind::second_order;
  m.robot_natural_frequency_hz = s.plant.robot.natural_frequency_hz;
  m.robot_damping_ratio = s.plant.robot.damping_ratio;
  m.robot_velocity_feedforward = s.plant.robot.velocity_feedforward;
  m.robot_delay_samples = s.plant.robot.delay_samples;
  const bool realistic = s.sensor.model == SensorModelKind::realistic;
  m.sensor_cutoff_hz = realistic ? s.sensor.cutoff_hz : 0.0;
  m.sensor_delay_samples = realistic ? s.sensor.delay_samples : 0;
  m.tool_mass = s.plant.tool_mass;
  // the plant's own reading of that loop (its row)
  if (const auto loop = plant_traits(s.plant.model).loop) loop(s.plant, m);
  return m;
}

StabilityReport stability_report(const Scenario& scenario, const ControllerSpec& controller, double lo, double hi) {
  const LoopPlant loop = loop_plant(scenario);
  loop.validate();
  ImpedanceParams p = controller.params;
  p.ts = scenario.sample_time;
  StabilityReport r;
  r.controller = controller.name;
  r.adaptation = controller.params.adaptation;
  r.stiffness = loop.stiffness;
  r.search_lo = lo;
  r.search_hi = hi;
  // the exact verdict, the paper's, and the stiffness over which it holds
  r.verdict = analyze_stability(p, loop);
  r.routh = paper_routh_verdict(p, loop.stiffness);
  r.margin = stiffness_margin(p, loop, lo, hi);
  // for an unstable loop, the nearest stable change
  if (!r.verdict.stable) {
    r.largest_stable_sigma = largest_stable_sigma(p, loop);
    if (!r.largest_stable_sigma) r.smallest_stable_damping = smallest_stable_damping(p, loop);
  }
  return r;
}

std::pair<double, double> stiffness_extremes(const Scenario& s) {
  const EnvironmentParams& env = s.plant.environment;
  const double k = env.stiffness;
  // the disturbance over time
  double lo = k, hi = k;
  if (env.disturbance.kind == DisturbanceKind::step)
    lo = std::min(k, k + env.disturbance.delta), hi = std::max(k, k + env.disturbance.delta);
  if (env.disturbance.kind == DisturbanceKind::sinusoid)
    lo = k - std::abs(env.disturbance.amplitude), hi = k + std::abs(env.disturbance.amplitude);
  // the patch shifts the whole range by its change
  if (env.patch.enabled) {
    const double change = env.patch.stiffness - k;
    lo = std::min(lo, lo + change), hi = std::max(hi, hi + change);
  }
  // a thin wall in series softens the contact the loop sees, statically to k k_w / (k + k_w)
  if (env.thin_wall.enabled) lo = lo * env.thin_wall.stiffness / (lo + env.thin_wall.stiffness);
  return {lo, hi};
}

std::optional<std::string> stability_refusal(const Scenario& scenario, const ControllerSpec& controller) {
  const LoopPlant loop = loop_plant(scenario);
  // a loop too large for the fixed-size analysis cannot be judged: say so rather than guess
  try {
    loop.validate();
  } catch (const std::invalid_argument& e) {
    return fmt::format(
        "{}: the stability of controller '{}' cannot be checked ({}). Use --allow-unstable to run it "
        "unchecked.",
        scenario.name, controller.name, e.what());
  }
  // the literal lambda form is nonlinear in Gamma: its linearisation at rest decides nothing
  if (controller.params.adaptation == DampingAdaptation::literal_lambda) return std::nullopt;
  ImpedanceParams p = controller.params;
  p.ts = scenario.sample_time;
  // the nominal stiffness, and the extremes a stiffness disturbance reaches
  const auto [k_min, k_max] = stiffness_extremes(scenario);
  for (const double k : {scenario.plant.environment.stiffness, k_min, k_max}) {
    if (analyze_stability(p, loop_plant_at(scenario, k)).stable) continue;
    Scenario at = scenario;
    at.plant.environment.stiffness = k;
    at.plant.environment.disturbance = StiffnessDisturbance{};
    const StabilityReport r = stability_report(at, controller, std::max(k / 100.0, ranges::kStiffness.lo),
                                               std::min(k * 100.0, ranges::kStiffness.hi));
    return fmt::format(
        "{}: controller '{}' is unstable on this plant (spectral radius {:.6f} >= 1 at k_e = {} N/m{}); "
        "{}. Use --allow-unstable to run it anyway.",
        scenario.name, controller.name, r.verdict.spectral_radius, k,
        k == scenario.plant.environment.stiffness ? "" : ", which the stiffness disturbance reaches", nearest_change(r));
  }
  return std::nullopt;
}

std::string stability_text(const Scenario& scenario, const std::vector<StabilityReport>& reports) {
  std::string out = fmt::format("{}: k_e = {} N/m, c_e = {} N*s/m, ts = {} s\n", scenario.name,
                                scenario.plant.environment.stiffness, scenario.plant.environment.damping,
                                scenario.sample_time);
  for (const auto& r : reports) {
    const StabilityVerdict& v = r.verdict;
    const bool literal = r.adaptation == DampingAdaptation::literal_lambda;
    out += fmt::format("\n  {}: {} ({}: spectral radius {:.6f}, {} states)\n", r.controller,
                       v.stable ? "STABLE" : "UNSTABLE",
                       literal ? "literal-lambda form, linearised at Gamma = 0 only: approximate" : "exact discrete test",
                       v.spectral_radius, v.states);
    out += fmt::format("    dominant pole: z = {:.6f}{:+.6f}i, {:.3f} Hz, damping ratio {:.3f}, ", v.dominant_pole.real(),
                       v.dominant_pole.imag(), v.dominant_frequency_hz, v.dominant_damping_ratio);
    out += std::isfinite(v.slowest_time_constant_s) ? fmt::format("time constant {:.4g} s\n", v.slowest_time_constant_s)
                                                    : std::string("does not decay\n");
    if (std::isfinite(v.least_damping_ratio))
      out += fmt::format("    least-damped oscillation: {:.3f} Hz, damping ratio {:.3f}\n", v.least_damped_frequency_hz,
                         v.least_damping_ratio);
    out += r.margin ? fmt::format("    stiffness margin: stable for k_e in [{:.6g}, {:.6g}] N/m (searched {:g}..{:g})\n",
                                  r.margin->lo, r.margin->hi, r.search_lo, r.search_hi)
                    : fmt::format("    stiffness margin: unstable for every k_e in {:g}..{:g} N/m\n", r.search_lo,
                                  r.search_hi);
    out += fmt::format("    paper's Routh approximation (ideal loop, no delay): {}\n",
                       r.routh.stable ? "stable" : "unstable");
    if (!v.stable) out += fmt::format("    nearest stable change: {}\n", nearest_change(r));
  }
  return out;
}

std::string stability_json(const Scenario& scenario, const std::vector<StabilityReport>& reports) {
  std::string out = "[";
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const StabilityReport& r = reports[i];
    const StabilityVerdict& v = r.verdict;
    const std::string margin = r.margin
                                   ? fmt::format("[{}, {}]", io::json_number(r.margin->lo), io::json_number(r.margin->hi))
                                   : "null";
    out += fmt::format(
        "{}\n  {{\"scenario\": {}, \"controller\": {}, \"stable\": {}, \"exact\": {}, \"spectral_radius\": {}, "
        "\"states\": {}, \"dominant_damping_ratio\": {}, \"dominant_frequency_hz\": {}, "
        "\"least_damping_ratio\": {}, \"least_damped_frequency_hz\": {}, "
        "\"slowest_time_constant_s\": {}, \"stiffness_N_per_m\": {}, \"stiffness_margin_N_per_m\": {}, "
        "\"routh_stable\": {}, \"largest_stable_sigma\": {}, \"smallest_stable_damping\": {}}}",
        i == 0 ? "" : ",", io::json_string(scenario.name), io::json_string(r.controller), v.stable ? "true" : "false",
        r.adaptation == DampingAdaptation::literal_lambda ? "false" : "true", io::json_number(v.spectral_radius),
        v.states, io::json_number(v.dominant_damping_ratio), io::json_number(v.dominant_frequency_hz),
        io::json_number(v.least_damping_ratio), io::json_number(v.least_damped_frequency_hz),
        io::json_number(v.slowest_time_constant_s), io::json_number(r.stiffness), margin,
        r.routh.stable ? "true" : "false", json_optional(r.largest_stable_sigma),
        json_optional(r.smallest_stable_damping));
  }
  return out + "\n]\n";
}

}  // namespace grindforce::sim
