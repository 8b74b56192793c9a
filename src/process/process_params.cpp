#include "grindforce/process/process_params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grindforce/core/validation.hpp"
#include "grindforce/io/key_reader.hpp"
#include "grindforce/process/removal.hpp"

namespace grindforce::process {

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
  // every value of the section, as the scenario's file or an override gave it, then nothing else
  io::KeyReader in(scenario.source == "built-in" ? scenario.name : scenario.source, *scenario.process,
                   {.document = "scenario"});
  for (const auto& f : kProcessParameters) {
    const std::string key = "process." + std::string(f.spec.key);
    // a number as given, its range checked below; an integer within the schema's range before it narrows
    if (f.real != nullptr) {
      out.*f.real = in.number(key, out.*f.real);
    } else {
      const auto lo = static_cast<long long>(f.spec.allowed.lo), hi = static_cast<long long>(f.spec.allowed.hi);
      out.*f.whole = static_cast<int>(in.integer(key, out.*f.whole, lo, hi, f.spec.unit));
    }
  }
  in.finish();
  // the contact patch is the disc's face unless given
  if (!in.has("process.contact_diameter")) out.contact_diameter = out.tool_diameter;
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
    throw std::invalid_argument(in.located(e.what()));
  }
  return out;
}

}  // namespace grindforce::process
