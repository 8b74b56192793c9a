#include "grindforce/sim/comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <map>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "grindforce/io/json.hpp"

namespace grindforce::sim {

namespace {

std::string step_json(const StepMetrics& m, std::string_view indent) {
  return fmt::format(
      "{0}\"step_time_s\": {1},\n{0}\"f_initial_N\": {2},\n{0}\"f_desired_N\": {3},\n"
      "{0}\"peak_N\": {4},\n{0}\"overshoot_pct\": {5},\n{0}\"settled\": {6},\n"
      "{0}\"settling_time_s\": {7},\n{0}\"steady_window_start_s\": {8},\n"
      "{0}\"max_abs_error_N\": {9},\n{0}\"rms_error_N\": {10},\n{0}\"mean_error_N\": {11},\n"
      "{0}\"disturbance_start_s\": {12},\n{0}\"disturbance_peak_pct\": {13}",
      indent, io::json_number(m.step_time), io::json_number(m.f_initial), io::json_number(m.f_desired),
      io::json_number(m.peak), io::json_number(m.overshoot_pct), m.settled ? "true" : "false",
      io::json_number(m.settling_time), io::json_number(m.steady_start), io::json_number(m.max_abs_error),
      io::json_number(m.rms_error), io::json_number(m.mean_error), io::json_number(m.disturbance_start),
      io::json_number(m.disturbance_peak_pct));
}

// a table cell: fixed decimals, or "-" for nothing
std::string cell(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; }
std::string cell(const std::optional<double>& v, int decimals) { return v ? cell(*v, decimals) : ""; }

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }
std::string csv_number(const std::optional<double>& v) { return v ? csv_number(*v) : ""; }

}  // namespace

std::string metrics_json(const Scenario& scenario, const ControllerSpec& controller,
                         const std::vector<StepMetrics>& steps, std::size_t faults, std::string_view extra_member) {
  std::string out = "{\n";
  out += fmt::format("  \"scenario\": {},\n  \"controller\": {},\n  \"law\": {},\n", io::json_string(scenario.name),
                     io::json_string(controller.name), io::json_string(to_string(controller.params.law)));
  const StepMetrics first = steps.empty() ? StepMetrics{} : steps.front();
  out += fmt::format(
      "  \"overshoot_pct\": {},\n  \"settling_time_s\": {},\n  \"max_abs_error_N\": {},\n"
      "  \"rms_error_N\": {},\n  \"mean_error_N\": {},\n  \"disturbance_peak_pct\": {},\n  \"band_N\": {},\n"
      "  \"faults\": {},\n",
      io::json_number(first.overshoot_pct), io::json_number(first.settling_time), io::json_number(first.max_abs_error),
      io::json_number(first.rms_error), io::json_number(first.mean_error), io::json_number(first.disturbance_peak_pct),
      io::json_number(scenario.metrics.band), faults);
  if (!extra_member.empty()) out += fmt::format("  {},\n", extra_member);
  out += "  \"steps\": [";
  for (std::size_t i = 0; i < steps.size(); ++i)
    out += fmt::format("{}\n    {{\n{}\n    }}", i == 0 ? "" : ",", step_json(steps[i], "      "));
  out += "\n  ]\n}\n";
  return out;
}

namespace {

// the rows of one run: one per step of the desired force
void append_rows(const Scenario& scenario, const ControllerSpec& c, const Trace& trace,
                 const std::vector<StepMetrics>& steps, std::vector<ComparisonRow>& rows) {
  for (std::size_t i = 0; i < steps.size(); ++i) {
    ComparisonRow row;
    row.scenario = scenario.name;
    row.controller = i == 0 ? c.name : fmt::format("{}@{}s", c.name, steps[i].step_time);
    row.metrics = steps[i];
    row.faults = trace.faults;
    if (i < c.paper.overshoot_pct.size()) row.paper_overshoot_pct = c.paper.overshoot_pct[i];
    if (i < c.paper.error_N.size()) row.paper_error_N = c.paper.error_N[i];
    rows.push_back(row);
  }
}

}  // namespace

std::vector<ComparisonRow> compare_scenario(const Scenario& scenario, const RunObserver& on_run) {
  std::vector<ComparisonRow> rows;
  Trace trace;
  for (const auto& c : scenario.controllers) {
    Simulation sim(scenario, c);
    sim.run(trace);
    const auto steps = evaluate(scenario, trace);
    if (on_run) on_run(c, trace, steps);
    append_rows(scenario, c, trace, steps, rows);
  }
  return rows;
}

int resolve_jobs(int jobs) {
  if (jobs < 0 || jobs > kMaxJobs)
    throw std::invalid_argument(
        fmt::format("jobs = {} is out of range: must be 0 (one per processor) or 1..{}", jobs, kMaxJobs));
  return jobs > 0 ? jobs : static_cast<int>(std::clamp<unsigned>(std::thread::hardware_concurrency(), 1u, kMaxJobs));
}

std::vector<std::vector<ComparisonRow>> compare_scenarios(const std::vector<Scenario>& scenarios, int jobs,
                                                          const IndexedRunObserver& on_run) {
  // every run by its place: scenario after scenario, controller after controller
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (std::size_t c = 0; c < scenarios[s].controllers.size(); ++c) runs.emplace_back(s, c);
  std::vector<std::vector<ComparisonRow>> rows(runs.size());
  std::vector<std::exception_ptr> errors(runs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  // each thread takes the next run until none is left or one has failed (a run under way is finished, so
  // every run before a failed one ends and the failure reported is always the same); its trace is reused
  const auto work = [&] {
    Trace trace;
    for (std::size_t i = 0; !failed.load() && (i = next++) < runs.size();) {
      const Scenario& scenario = scenarios[runs[i].first];
      const ControllerSpec& c = scenario.controllers[runs[i].second];
      try {
        Simulation sim(scenario, c);
        sim.run(trace);
        const auto steps = evaluate(scenario, trace);
        if (on_run) on_run(runs[i].first, runs[i].second, trace, steps);
        append_rows(scenario, c, trace, steps, rows[i]);
      } catch (...) {
        errors[i] = std::current_exception();
        failed.store(true);
      }
    }
  };
  std::vector<std::thread> threads;
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(resolve_jobs(jobs)), runs.size());
  for (std::size_t j = 1; j < workers; ++j) {
    // fewer threads when the system has no more to give
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break;
    }
  }
  work();
  for (auto& t : threads) t.join();
  // the first failure in the order of the runs, else every scenario's rows in that order
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<std::vector<ComparisonRow>> out(scenarios.size());
  for (std::size_t i = 0; i < runs.size(); ++i)
    out[runs[i].first].insert(out[runs[i].first].end(), std::make_move_iterator(rows[i].begin()),
                              std::make_move_iterator(rows[i].end()));
  return out;
}

std::string comparison_csv(const std::vector<ComparisonRow>& rows) {
  // the extra columns any row has, in the order first seen
  std::vector<std::string> extra;
  for (const auto& r : rows)
    for (const auto& [name, value] : r.extra)
      if (std::find(extra.begin(), extra.end(), name) == extra.end()) extra.push_back(name);
  // the disturbance's peak, where any row's plant has a disturbance
  const bool disturbed = std::any_of(rows.begin(), rows.end(),
                                     [](const ComparisonRow& r) { return r.metrics.disturbed(); });
  std::string out =
      "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,"
      "paper_overshoot_pct,paper_error_N";
  if (disturbed) out += ",disturbance_peak_pct";
  for (const auto& name : extra) out.append(",").append(name);
  out += "\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{},{},{},{},{},{}", r.scenario, r.controller, csv_number(r.metrics.overshoot_pct),
                       csv_number(r.metrics.settling_time), csv_number(r.metrics.max_abs_error),
                       csv_number(r.metrics.rms_error), csv_number(r.paper_overshoot_pct), csv_number(r.paper_error_N));
    if (disturbed) out.append(",").append(csv_number(r.metrics.disturbance_peak_pct));
    for (const auto& name : extra) {
      const auto it = std::find_if(r.extra.begin(), r.extra.end(), [&](const auto& e) { return e.first == name; });
      out += ',';
      if (it != r.extra.end()) out += csv_number(it->second);
    }
    out += "\n";
  }
  return out;
}

std::string comparison_markdown(const std::vector<ComparisonRow>& rows) {
  std::string out;
  std::string current;
  bool disturbed = false;
  for (const auto& r : rows) {
    // a heading and a table header at each new scenario; a column for the disturbance's peak where it has one
    if (r.scenario != current) {
      current = r.scenario;
      disturbed = std::any_of(rows.begin(), rows.end(),
                              [&](const ComparisonRow& o) { return o.scenario == current && o.metrics.disturbed(); });
      out += fmt::format("{}## {}\n\n", out.empty() ? "" : "\n", r.scenario);
      out +=
          "| controller | overshoot % | settling time s | max abs error N | RMS error N | paper overshoot % "
          "| paper error N |";
      out += disturbed ? " disturbance peak % |\n" : "\n";
      out += disturbed ? "|---|---:|---:|---:|---:|---:|---:|---:|\n" : "|---|---:|---:|---:|---:|---:|---:|\n";
    }
    const std::string settling = r.metrics.settled ? cell(r.metrics.settling_time, 3) : "never";
    out += fmt::format("| {}{} | {} | {} | {} | {} | {} | {} |", r.controller,
                       r.faults > 0 ? fmt::format(" ({} faults)", r.faults) : "", cell(r.metrics.overshoot_pct, 2),
                       settling, cell(r.metrics.max_abs_error, 3), cell(r.metrics.rms_error, 3),
                       cell(r.paper_overshoot_pct, 2), cell(r.paper_error_N, 3));
    out += disturbed ? fmt::format(" {} |\n", cell(r.metrics.disturbance_peak_pct, 2)) : "\n";
  }
  return out;
}

}  // namespace grindforce::sim
