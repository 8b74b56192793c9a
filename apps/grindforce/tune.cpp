#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"
#include "grindforce/tune/tune_output.hpp"
#include "grindforce/tune/tuner.hpp"
#include "progress.hpp"

namespace grindforce::cli {
namespace {

struct TuneCommandOptions {
  std::string scenario;
  std::string controller;
  std::vector<std::string> sets;
  std::vector<std::string> set_files;
  std::string stiffness_range;
  std::string delay_range;
  std::vector<std::string> weights;
  std::string parameters;
  std::string out{"out/tune"};
  bool plot{false};
  tune::TuneOptions tune{};
};

// the largest high end of --stiffness-range, times the scenario's stiffness (TuneOptions::stiffness_hi_factor's) [-]
constexpr double kMaxStiffnessFactor = 1e3;

// "LO:HI" as two numbers with LO <= HI, or throws naming the option and the form
std::pair<double, double> parse_pair(const std::string& option, const std::string& text, const std::string& form) {
  const auto pair = parse_number_pair(text);
  if (!pair || pair->first > pair->second)
    throw std::invalid_argument(fmt::format("{} {}: expected {}", option, text, form));
  return *pair;
}

// the options the command line gives, into the tuner's
tune::TuneOptions tune_options(const TuneCommandOptions& o, const sim::Scenario& scenario) {
  tune::TuneOptions t = o.tune;
  t.controller = o.controller;
  // the stiffness range [N/m] as factors of the scenario's stiffness
  if (!o.stiffness_range.empty()) {
    const auto [lo, hi] = parse_pair("--stiffness-range", o.stiffness_range, "LO:HI in N/m with 0 < LO <= k_e <= HI");
    const double k = scenario.plant.environment.stiffness;
    if (!(lo > 0.0) || lo > k || hi < k)
      throw std::invalid_argument(
          fmt::format("--stiffness-range {}: must contain the scenario's contact stiffness {} N/m (0 < LO <= k_e <= HI)",
                      o.stiffness_range, k));
    // the tuner's limit on the high end, said in N/m
    if (hi > kMaxStiffnessFactor * k)
      throw std::invalid_argument(
          fmt::format("--stiffness-range {}: HI = {:g} N/m is out of range: must satisfy k_e <= HI <= {:g} k_e, here "
                      "{:g} <= HI <= {:g} N/m (the scenario's contact stiffness k_e = {:g} N/m)",
                      o.stiffness_range, hi, kMaxStiffnessFactor, k, kMaxStiffnessFactor * k, k));
    t.stiffness_lo_factor = lo / k;
    t.stiffness_hi_factor = hi / k;
  }
  // the delay range [samples]
  if (!o.delay_range.empty()) {
    const auto [lo, hi] = parse_pair("--delay-range", o.delay_range, "A:B in samples with 0 <= A <= B <= 64");
    if (lo < 0.0 || hi > 64.0 || lo != std::floor(lo) || hi != std::floor(hi))
      throw std::invalid_argument(
          fmt::format("--delay-range {}: expected whole samples A:B with 0 <= A <= B <= 64", o.delay_range));
    t.delay_lo = static_cast<int>(lo);
    t.delay_hi = static_cast<int>(hi);
  }
  // a cell `identify` wrote: a range not given is its identified interval widened 1.5 times each way
  // (the contact changes along a part and with the tool's wear), and the delays it did not reject and
  // one more (a loaded link adds one); an unidentified plant's k_e/3..3 k_e is more than a measured
  // cell needs, and behind a slow loop on stiff contact no DPAVIC set is stable over it
  if (scenario.identified) {
    const sim::IdentifiedRanges& id = *scenario.identified;
    const double k = scenario.plant.environment.stiffness;
    if (o.stiffness_range.empty()) {
      t.stiffness_lo_factor = std::min(id.stiffness_lo / k, 1.0) / 1.5;
      t.stiffness_hi_factor = std::min(std::max(id.stiffness_hi / k, 1.0) * 1.5, kMaxStiffnessFactor);
    }
    if (o.delay_range.empty()) {
      t.delay_lo = id.delay_lo;
      t.delay_hi = std::min(id.delay_hi + 1, sim::PositionLoopParams::kMaxDelay);
    }
  }
  // the weights, NAME=VALUE
  for (const auto& w : o.weights) {
    const auto eq = w.find('=');
    const std::string name = w.substr(0, eq == std::string::npos ? 0 : eq);
    double* field = name == "overshoot"  ? &t.weights.overshoot
                    : name == "band"     ? &t.weights.band
                    : name == "settling" ? &t.weights.settling
                    : name == "rms"      ? &t.weights.rms
                    : name == "ise"      ? &t.weights.ise
                                         : nullptr;
    if (field == nullptr)
      throw std::invalid_argument(
          fmt::format("--weight {}: expected NAME=VALUE with NAME one of overshoot, band, settling, rms, ise", w));
    try {
      std::size_t used = 0;
      *field = std::stod(w.substr(eq + 1), &used);
      if (used != w.size() - eq - 1) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw std::invalid_argument(fmt::format("--weight {}: the value is not a number", w));
    }
  }
  // the parameters, comma-separated, each once
  for (std::size_t start = 0; start < o.parameters.size();) {
    const auto comma = o.parameters.find(',', start);
    const std::string key = o.parameters.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (std::find(t.parameters.begin(), t.parameters.end(), key) != t.parameters.end())
      throw std::invalid_argument(
          fmt::format("--params {}: '{}' is given twice; name each parameter once", o.parameters, key));
    if (!key.empty()) t.parameters.push_back(key);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  t.validate();
  return t;
}

// one candidate, in a line: its cost and nominal figures, or why it was rejected
std::string describe(const tune::Candidate& c) {
  if (c.outcomes.empty()) return fmt::format("rejected: {}", c.rejection);
  const tune::PlantOutcome& n = c.outcomes.front();
  return fmt::format("cost {:.4g}; nominal: overshoot {:.2f} %, settling {}, max |error| {:.3f} N{}", c.cost,
                     n.overshoot_pct,
                     std::isnan(n.settling_time) ? std::string("never") : fmt::format("{:.3f} s", n.settling_time),
                     n.max_error, c.feasible ? "" : fmt::format(" ({})", c.rejection));
}

int run_tune(const TuneCommandOptions& o) {
  // load and check everything before the search, the output directory and its files included
  const sim::Scenario scenario = sim::load_scenario(o.scenario, parse_overrides(o.sets, o.set_files));
  const tune::TuneOptions options = tune_options(o, scenario);
  if (!o.controller.empty()) require_controller(scenario, o.controller);
  namespace fs = std::filesystem;
  const fs::path dir(o.out);
  const std::vector<fs::path> results{dir / "tuned.yaml", dir / "tune.csv", dir / "tune.md", dir / "trace-scenario.csv",
                                      dir / "trace-tuned.csv"};
  std::vector<fs::path> outputs = results;
  outputs.push_back(dir / io::kManifestName);
  if (o.plot) {
    for (const auto& f : report::figure_files(dir)) outputs.push_back(f);
    outputs.push_back(dir / "convergence.png");
    outputs.push_back(dir / "convergence.svg");
  }
  io::prepare_output_directory(dir, outputs);

  // the search, with a progress line on a terminal: candidates, best cost, time left
  std::optional<ProgressBar> bar;
  std::mutex bar_mutex;
  const tune::TuneResult result =
      tune::tune(scenario, options, [&](std::size_t /*done*/, std::size_t total, double best, double /*elapsed*/) {
        std::lock_guard<std::mutex> lock(bar_mutex);
        if (!bar) bar.emplace(total, options.budget_s);
        bar->advance();
        bar->start(std::isfinite(best) ? fmt::format("candidates, best cost {:.4g}", best)
                                       : std::string("candidates, none feasible yet"));
      });
  bar.reset();
  const tune::Candidate& best = result.tuned();
  const tune::Candidate& start = result.start();
  fmt::print("{} / {}: {} candidates in {:.1f} s on {} thread(s){}\n", scenario.name, result.controller,
             result.candidates.size(), result.elapsed_s, result.jobs,
             result.stopped_by_budget ? " (stopped by the budget: the best so far)" : "");

  // no feasible set: the search log alone, and no result (an earlier run's goes)
  if (!best.feasible) {
    {
      io::OutputBatch batch;
      batch.add(dir / "tune.csv", tune::tune_csv(result));
      batch.commit();
    }
    io::replace_outputs(dir, {dir / "tune.csv"});
    fmt::print("  scenario's parameters: {}\n  best candidate:        {}\n", describe(start), describe(best));
    fmt::print(stderr,
               "grindforce: no feasible set: none of the {} candidates passed the robust stability verdict and the "
               "limits; the best was rejected: {}. No tuned.yaml was written; {}/tune.csv is the search log (every "
               "candidate and its verdict)\n",
               result.candidates.size(), best.rejection, o.out);
    return 2;
  }

  // both parameter sets on the nominal plant, for the figures
  const sim::ControllerSpec* controller = &require_controller(scenario, result.controller);
  std::string start_csv, tuned_csv;
  for (auto [candidate, csv] : {std::pair{&start, &start_csv}, std::pair{&best, &tuned_csv}}) {
    sim::ControllerSpec spec = *controller;
    spec.params = tune::apply(controller->params, result.space, candidate->values);
    sim::Simulation simulation(scenario, spec);
    sim::Trace trace;
    simulation.run(trace);
    sim::append_trace_csv(trace, *csv);
  }

  // everything together, or nothing; an earlier run's other files go
  {
    io::OutputBatch batch;
    batch.add(results[0], tune::tuned_yaml(scenario, result));
    batch.add(results[1], tune::tune_csv(result));
    batch.add(results[2], tune::tune_report_markdown(scenario, options, result));
    batch.add(results[3], start_csv);
    batch.add(results[4], tuned_csv);
    batch.commit();
  }
  io::replace_outputs(dir, results);

  // a summary
  fmt::print("  scenario's parameters: {}\n  tuned:                 {}\n", describe(start), describe(best));
  std::string values;
  for (std::size_t i = 0; i < result.space.size(); ++i)
    values += fmt::format("{}{} {:.6g}", i == 0 ? "" : ", ", result.space[i].key, best.values[i]);
  fmt::print("  {}\n", values);
  fmt::print("wrote {0}/tuned.yaml, tune.csv, tune.md, trace-scenario.csv and trace-tuned.csv\n", o.out);
  // the figures: convergence, and the force of both on the nominal plant
  if (o.plot) {
    io::add_outputs(dir, report::plot_tuning(dir / "tune.csv", dir, scenario.name + " / " + result.controller));
    io::add_outputs(dir,
                    report::plot_runs({scenario.name + " / " + result.controller + ": scenario's against tuned",
                                       {{"scenario's", dir / "trace-scenario.csv"}, {"tuned", dir / "trace-tuned.csv"}},
                                       scenario.metrics.band,
                                       dir}));
    fmt::print("drew convergence, force, force-transient, dx and gamma (.png, .svg) in {}\n", o.out);
  }
  return 0;
}

}  // namespace

Command add_tune(CLI::App& app) {
  auto options = std::make_shared<TuneCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Tune a controller's parameters for a scenario's cell, robust over contact stiffness and delay");
  cmd->add_option("scenario", options->scenario, "Built-in scenario name or a YAML file")->required();
  cmd->add_option("--controller", options->controller,
                  "Controller of the scenario to tune: its law and its start values (default: the last one)");
  cmd->add_option("--stiffness-range", options->stiffness_range,
                  "Contact stiffness the result must be robust over, LO:HI [N/m] (default: k_e/3 to 3 k_e)");
  cmd->add_option("--delay-range", options->delay_range,
                  "Robot command delays the result must be stable over, A:B [samples] (default: the scenario's +-1)");
  cmd->add_option("--params", options->parameters,
                  "Parameters to search, comma-separated (default: every one the law reads, and contact_threshold "
                  "when it adapts from contact)");
  cmd->add_option("--weight", options->weights,
                  "A cost weight, NAME=VALUE with NAME overshoot [1/%], band, settling [1/s], rms or ise [1/(N^2 s)] "
                  "(repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--margin", options->tune.stability_margin,
                  "Required stability margin: spectral radius <= 1 - margin everywhere")
      ->capture_default_str();
  cmd->add_option("--displacement-limit", options->tune.displacement_limit,
                  "Reject a set whose |dx| exceeds this on any robust plant [m] (give the cell's "
                  "safety.displacement_limit; 0: none)")
      ->capture_default_str();
  cmd->add_option("--displacement-rate-limit", options->tune.displacement_rate_limit,
                  "Reject a set whose |d dx/dt| exceeds this [m/s] (the cell's safety.displacement_rate_limit; 0: "
                  "none)")
      ->capture_default_str();
  cmd->add_option("--evaluations", options->tune.evaluations,
                  "Candidates at most (default: 1500 on the 1-D plant, 200 on the arm)");
  cmd->add_option("--budget", options->tune.budget_s, "Stop after this many seconds with the best so far (0: none)")
      ->capture_default_str();
  cmd->add_option("--jobs", options->tune.jobs, "Worker threads (default: every core); the result does not depend on it");
  cmd->add_option("--seed", options->tune.seed, "Seed of the search")->capture_default_str();
  cmd->add_option("--out", options->out, "Output directory")->capture_default_str();
  add_override_options(cmd, options->sets, options->set_files, "Override a scenario value, KEY=VALUE (repeatable)");
  cmd->add_flag("--plot", options->plot, "Draw the convergence and the force of both parameter sets (needs gnuplot)");
  cmd->footer(
      "Writes DIR/tuned.yaml (overrides: grindforce simulate SCENARIO --set-file DIR/tuned.yaml), DIR/tune.csv\n"
      "(every candidate: the search log), DIR/tune.md (the scenario's parameters against the tuned ones on every\n"
      "plant) and the two nominal traces. Every candidate passes the exact stability verdict with the margin over\n"
      "the whole stiffness and delay range before it is simulated; its cost is its worst over the nominal plant\n"
      "and the ranges' corners. Deterministic for a seed and a number of evaluations, whatever --jobs. When no\n"
      "candidate is feasible it says \"no feasible set\" with the best one's verdict, writes only the search log\n"
      "tune.csv (no tuned.yaml) and exits 2. DIR is checked (created, written to) before the search.");
  return [options] { return run_tune(*options); };
}

}  // namespace grindforce::cli
