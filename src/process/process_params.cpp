#include "grindforce/process/process_params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grindforce/core/validation.hpp"
#include "grindforce/process/removal.hpp"

namespace grindforce::process {
namespace {

// a number field of the section and the member it sets
struct NumberField {
  const char* key;
  double ProcessParams::*field;
};
constexpr NumberField kNumbers[] = {
    {"tool_diameter", &ProcessParams::tool_diameter}, {"contact_diameter", &ProcessParams::contact_diameter},
    {"spindle_rpm", &ProcessParams::spindle_rpm},     {"preston_coefficient", &ProcessParams::preston_coefficient},
    {"step_over", &ProcessParams::step_over},         {"grid", &ProcessParams::grid},
    {"profile_step", &ProcessParams::profile_step},   {"cutoff", &ProcessParams::cutoff},
    {"form_cutoff", &ProcessParams::form_cutoff},
};

// an integer field, its member and its range
struct IntegerField {
  const char* key;
  int ProcessParams::*field;
  long long lo;
  long long hi;
};
constexpr IntegerField kIntegers[] = {{"grit", &ProcessParams::grit, 16, 5000},
                                      {"passes", &ProcessParams::passes, 1, 1000}};

[[noreturn]] void fail(const sim::SectionValue& v, const std::string& problem) {
  throw std::invalid_argument(v.where + ": " + problem);
}

double parse_number(const sim::SectionValue& v) {
  double out = 0.0;
  const char* end = v.value.data() + v.value.size();
  const auto [ptr, ec] = std::from_chars(v.value.data(), end, out);
  if (ec != std::errc() || ptr != end || v.value.empty()) fail(v, "expected a number, got '" + v.value + "'");
  return out;
}

long long parse_integer(const sim::SectionValue& v, long long lo, long long hi) {
  long long out = 0;
  const char* end = v.value.data() + v.value.size();
  const auto [ptr, ec] = std::from_chars(v.value.data(), end, out);
  if (ec != std::errc() || ptr != end || v.value.empty()) fail(v, "expected an integer, got '" + v.value + "'");
  if (out < lo || out > hi)
    fail(v, v.key + " = " + v.value + " is out of range: must satisfy " + std::to_string(lo) +
                " <= " + v.key.substr(v.key.rfind('.') + 1) + " <= " + std::to_string(hi));
  return out;
}

}  // namespace

double ProcessParams::contact_area() const noexcept { return std::numbers::pi * contact_radius() * contact_radius(); }

void ProcessParams::validate(std::string_view prefix) const {
  namespace v = grindforce::validation;
  const std::string p = std::string(prefix) + ".";
  // the two rules between fields, each with its reason
  if (contact_diameter > tool_diameter)
    throw std::invalid_argument(p + "contact_diameter = " + v::show(contact_diameter) +
                                " is out of range: the patch lies under the disc, so it must be <= tool_diameter = " +
                                v::show(tool_diameter) + " m");
  if (!(form_cutoff > cutoff))
    throw std::invalid_argument(
        p + "form_cutoff = " + v::show(form_cutoff) +
        " is out of range: the long-wave cut-off must be longer than cutoff = " + v::show(cutoff) + " m");
  // every field's range
  v::require_fields(prefix, *this, kProcessParameters);
  // the filter needs a few points per cut-off
  if (profile_step > cutoff / 4.0)
    throw std::invalid_argument(p + "profile_step = " + v::show(profile_step) +
                                " is out of range: must be <= cutoff / 4 = " + v::show(cutoff / 4.0) + " m");
}

double ProcessPlan::form_cutoff_limit(double profile_step) const noexcept {
  // evaluated > 2 floor(form_cutoff / step) holds for floor(form_cutoff / step) <= (evaluated - 1) / 2
  if (evaluated == 0) return 0.0;
  return static_cast<double>((evaluated - 1) / 2 + 1) * profile_step;
}

ProcessPlan process_plan(const ProcessParams& params, double feed_speed, double sample_time, std::size_t samples,
                         double steady_after) noexcept {
  // the stroke and the profile's points over it and the footprint beyond its ends, as
  // evaluate_process lays them out
  ProcessPlan plan;
  const double a = params.contact_radius();
  const double step = params.profile_step;
  plan.stroke_length = feed_speed * sample_time * static_cast<double>(samples);
  plan.profile_points = std::floor((plan.stroke_length + 2.0 * a) / step) + 1.0;
  const double steady = std::isfinite(steady_after) ? steady_after : 0.0;
  plan.eval_begin = std::max(0.0, feed_speed * steady) + a;
  plan.eval_end = plan.stroke_length - a;
  plan.cutoff_half = std::floor(params.cutoff / step);
  plan.form_half = std::floor(params.form_cutoff / step);
  plan.map_cells = removal_map_cells(params, plan.stroke_length);
  if (!(plan.profile_points >= 1.0 && plan.profile_points <= kMaxProfilePoints)) return plan;
  // the evaluated part: the points with eval_begin <= x <= eval_end, by the same comparisons
  const auto n = static_cast<std::size_t>(plan.profile_points);
  auto x = [&](std::size_t i) { return -a + static_cast<double>(i) * step; };
  auto guess = [&](double at) {
    const double i = std::floor((at + a) / step);
    return i <= 0.0 ? std::size_t{0} : std::min(n, static_cast<std::size_t>(i));
  };
  std::size_t lo = guess(plan.eval_begin);
  while (lo > 0 && x(lo - 1) >= plan.eval_begin) --lo;
  while (lo < n && x(lo) < plan.eval_begin) ++lo;
  std::size_t hi = std::max(lo, guess(plan.eval_end));
  while (hi > lo && x(hi - 1) > plan.eval_end) --hi;
  while (hi < n && x(hi) <= plan.eval_end) ++hi;
  plan.first = lo;
  plan.evaluated = hi - lo;
  // each mean line: a kernel of 2 h + 1 weights at every point h in from both ends
  const auto m = static_cast<double>(plan.evaluated);
  for (const double h : {plan.cutoff_half, plan.form_half})
    if (m > 2.0 * h) plan.filter_operations += (m - 2.0 * h) * (2.0 * h + 1.0);
  return plan;
}

void require_process_fits(const ProcessParams& params, const ProcessPlan& plan) {
  const std::string stroke = fmt::format("the stroke of {:g} m (plant.environment.surface.feed_speed x duration)",
                                         plan.stroke_length);
  // the removal map
  if (plan.map_cells > kMaxRemovalCells)
    throw std::invalid_argument(fmt::format(
        "process.grid = {:g} m gives a removal map of {:.0f} cells over {} and {} passes, more than {:.0f}: use a "
        "coarser grid",
        params.grid, plan.map_cells, stroke, params.passes, kMaxRemovalCells));
  // the centre-line profile
  if (!(plan.profile_points <= kMaxProfilePoints))
    throw std::invalid_argument(fmt::format(
        "process.profile_step = {:g} m gives a centre-line profile of {:.0f} points over {} and the footprint, "
        "more than {:.0f}: use profile_step >= {:.3g} m or a shorter run",
        params.profile_step, plan.profile_points, stroke, kMaxProfilePoints,
        (plan.stroke_length + params.contact_diameter) / (kMaxProfilePoints - 1.0)));
  // something to evaluate: the footprint must have passed between the steady start and the end
  if (plan.evaluated == 0)
    throw std::invalid_argument(fmt::format(
        "{} leaves no part of the centre line to evaluate: it is evaluated from x = {:g} m (the feed over "
        "metrics.steady_after, plus the patch radius) to x = {:g} m (the stroke less the patch radius); lengthen "
        "the run, start metrics.steady_after earlier or use a smaller process.contact_diameter",
        stroke, plan.eval_begin, plan.eval_end));
  // the form filter needs form_cutoff of the evaluated part at each end
  if (!(static_cast<double>(plan.evaluated) > 2.0 * plan.form_half))
    throw std::invalid_argument(fmt::format(
        "process.form_cutoff = {:g} m is too long for {}: the evaluated part of the centre line is {:g} m "
        "({} points from x = {:g} to {:g} m at process.profile_step = {:g} m), and the filter needs form_cutoff "
        "of it at each end, so form_cutoff must be < {:g} m",
        params.form_cutoff, stroke, plan.eval_end - plan.eval_begin, plan.evaluated, plan.eval_begin, plan.eval_end,
        params.profile_step, plan.form_cutoff_limit(params.profile_step)));
  // the filter's work
  if (plan.filter_operations > kMaxFilterOperations)
    throw std::invalid_argument(fmt::format(
        "process.form_cutoff = {:g} m at process.profile_step = {:g} m costs {:.3g} multiply-adds to filter {} "
        "points, more than {:.0e}: use a coarser profile_step or a shorter form_cutoff",
        params.form_cutoff, params.profile_step, plan.filter_operations, plan.evaluated, kMaxFilterOperations));
}

std::optional<ProcessParams> read_process_params(const sim::Scenario& scenario) {
  if (!scenario.process) return std::nullopt;
  ProcessParams out;
  // every value of the section, by its name below `process.`
  for (const sim::SectionValue& v : *scenario.process) {
    const std::string name = v.key.rfind("process.", 0) == 0 ? v.key.substr(8) : v.key;
    bool known = false;
    for (const auto& f : kNumbers)
      if (name == f.key) out.*f.field = parse_number(v), known = true;
    for (const auto& f : kIntegers)
      if (name == f.key) out.*f.field = static_cast<int>(parse_integer(v, f.lo, f.hi)), known = true;
    if (!known) {
      std::string names;
      for (const auto& f : kNumbers) names += std::string(names.empty() ? "" : ", ") + f.key;
      for (const auto& f : kIntegers) names += std::string(", ") + f.key;
      fail(v, "unknown key (process: has " + names + ")");
    }
  }
  // the contact patch is the disc's face unless given
  const bool patch_given = std::any_of(scenario.process->begin(), scenario.process->end(),
                                       [](const sim::SectionValue& v) { return v.key == "process.contact_diameter"; });
  if (!patch_given) out.contact_diameter = out.tool_diameter;
  // then every range, and a stroke to grind along
  try {
    out.validate();
    validation::require_greater("plant.environment.surface.feed_speed (the stroke of process:)",
                                scenario.plant.environment.surface.feed_speed, 0.0);
    // what the run's evaluation will hold and cost, before the run
    require_process_fits(out, process_plan(out, scenario.plant.environment.surface.feed_speed, scenario.sample_time,
                                           scenario.samples(), scenario.metrics.steady_after));
  } catch (const std::invalid_argument& e) {
    // named by where the first field it names came from (the file's line, an override file or --set)
    const std::string message = e.what();
    const std::string key = message.substr(0, message.find(' '));
    for (const sim::SectionValue& v : *scenario.process)
      if (v.key == key) throw std::invalid_argument(v.where + ": " + message);
    throw std::invalid_argument((scenario.source == "built-in" ? scenario.name : scenario.source) + ": " + message);
  }
  return out;
}

}  // namespace grindforce::process
