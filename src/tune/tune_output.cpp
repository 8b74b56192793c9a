#include "grindforce/tune/tune_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace grindforce::tune {
namespace {

std::string settling_text(double t) { return std::isnan(t) ? std::string("never") : fmt::format("{:.3f} s", t); }

// one row of the figures table: a candidate's outcome on plant i
std::string outcome_row(const std::string& who, const std::string& plant, const Candidate& c, std::size_t i) {
  if (i >= c.outcomes.size()) return fmt::format("| {} | {} | {} | | | | |\n", who, plant, c.rejection);
  const PlantOutcome& o = c.outcomes[i];
  return fmt::format("| {} | {} | {:.2f} % | {} | {:.3f} N | {:.3f} N | {:.3f}{} |\n", who, plant, o.overshoot_pct,
                     settling_text(o.settling_time), o.max_error, o.rms_error, o.cost,
                     o.limits_exceeded ? " (limits exceeded)" : "");
}

}  // namespace

std::string tuned_yaml(const sim::Scenario& scenario, const TuneResult& result) {
  // a result only: an infeasible candidate is no parameter set to run
  const Candidate& best = result.tuned();
  if (!best.feasible)
    throw std::invalid_argument(fmt::format(
        "tuned_yaml: no feasible set among the {} candidates (the best was rejected: {}); there is nothing to write",
        result.candidates.size(), best.rejection));
  std::string out = fmt::format(
      "# grindforce tune {} --controller {}: {} candidates in {:.1f} s{}\n"
      "# cost {:.6g} (start {:.6g}); worst spectral radius over the ranges {:.6f}\n"
      "# read it with: grindforce simulate {} --controller {} --set-file tuned.yaml\n",
      scenario.name, result.controller, result.candidates.size(), result.elapsed_s,
      result.stopped_by_budget ? " (stopped by the budget)" : "", best.cost, result.start().cost, best.spectral_radius,
      scenario.source == "built-in" ? scenario.name : scenario.source, result.controller);
  for (std::size_t i = 0; i < result.space.size(); ++i)
    out += fmt::format("controllers.{}.{}: {}\n", result.controller, result.space[i].key,
                       fmt::format("{:.17g}", best.values[i]));
  return out;
}

std::string tune_csv(const TuneResult& result) {
  std::string out = "index,stage";
  for (const auto& d : result.space) out += "," + d.key;
  out += ",spectral_radius,feasible,cost,overshoot_pct,settling_s,max_error_N,rms_error_N,ise_N2s,best_cost\n";
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : result.candidates) {
    if (c.feasible) best = std::min(best, c.cost);
    out += fmt::format("{},{}", c.index, c.stage);
    for (const double v : c.values) out += fmt::format(",{:.17g}", v);
    out += fmt::format(",{:.17g},{},{:.17g}", c.spectral_radius, c.feasible ? 1 : 0, c.cost);
    if (const PlantOutcome* w = c.worst()) {
      out += fmt::format(",{:.17g},{},{:.17g},{:.17g},{:.17g}", w->overshoot_pct,
                         std::isnan(w->settling_time) ? std::string("nan") : fmt::format("{:.17g}", w->settling_time),
                         w->max_error, w->rms_error, w->ise);
    } else {
      out += ",,,,,";
    }
    out += std::isfinite(best) ? fmt::format(",{:.17g}\n", best) : std::string(",\n");
  }
  return out;
}

std::string tune_report_markdown(const sim::Scenario& scenario, const TuneOptions& options, const TuneResult& result) {
  const Candidate& start = result.start();
  const Candidate& best = result.tuned();
  std::string out = fmt::format("# Tuning {} on {}\n\n", result.controller, scenario.name);
  out += fmt::format("{} candidates in {:.1f} s on {} thread(s){}; seed {}.\n\n", result.candidates.size(),
                     result.elapsed_s, result.jobs, result.stopped_by_budget ? ", stopped by the time budget" : "",
                     options.seed);
  // the parameters
  out += "## Parameters\n\n| parameter | searched over | scenario's | tuned |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < result.space.size(); ++i)
    out += fmt::format("| {} | {:.4g} .. {:.4g} | {:.6g} | {:.6g} |\n", result.space[i].key, result.space[i].lo,
                       result.space[i].hi, start.values[i], best.values[i]);
  // the verdict
  out += fmt::format(
      "\n## Robust stability\n\nThe exact verdict at {} stiffnesses from {:.4g} to {:.4g} N/m and command delays {} to {}"
      " samples, with the margin: spectral radius <= {:.4f}.\n\n",
      result.verdict_stiffness.size(), result.verdict_stiffness.front(),
      result.verdict_stiffness[result.verdict_stiffness.size() - 2], result.verdict_delays.front(),
      result.verdict_delays.back(), 1.0 - options.stability_margin);
  out += fmt::format("- scenario's: worst radius {:.6f} ({})\n- tuned: worst radius {:.6f} ({})\n", start.spectral_radius,
                     start.rejection.empty() ? "passes" : start.rejection, best.spectral_radius,
                     best.rejection.empty() ? "passes" : best.rejection);
  // the figures on each plant
  const CostWeights& w = options.weights;
  out += fmt::format(
      "\n## On the nominal plant and at the ends of the ranges\n\nOn the true contact force; the overshoot is the "
      "contact's, before a stiffness disturbance starts, whose peak counts in the max error. Cost per plant = {} x "
      "overshoot [%] + {} x (max error / band)^2 + {} x settling [s] + {} x RMS / band + {} x ISE [N^2 s]; a "
      "candidate's cost is its worst plant's.\n\n",
      w.overshoot, w.band, w.settling, w.rms, w.ise);
  out += "| parameters | plant | overshoot | settling | max error | RMS error | cost |\n|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < result.plants.size(); ++i) {
    const std::string plant = fmt::format("{} ({:.4g} N/m)", result.plants[i].label, result.plants[i].stiffness);
    out += outcome_row("scenario's", plant, start, i);
    out += outcome_row("tuned", plant, best, i);
  }
  return out;
}

}  // namespace grindforce::tune
