#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "grindforce/core/impedance_law.hpp"
#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/process/process_result.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/report/report.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/trace_csv.hpp"
#include "progress.hpp"

namespace grindforce::cli {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::vector<std::string> scenarios;
  std::string out{"out/compare"};
  std::vector<std::string> sets;
  std::vector<std::string> set_files;
  bool allow_unstable{false};
  bool plot{false};
  int jobs{0};
};

// writes the report, with or without the figures
void write_report(const report::ReportInput& input) {
  io::OutputBatch batch;
  batch.add(input.dir / "report.md", report::report_markdown(input));
  batch.add(input.dir / "report.html", report::report_html(input));
  batch.commit();
}

int run_compare(const CompareOptions& o) {
  // load every scenario first, so a bad one stops the run before any output
  const std::vector<std::string> names = o.scenarios.empty() ? sim::builtin_scenario_names() : o.scenarios;
  const auto overrides = parse_overrides(o.sets, o.set_files);
  std::vector<sim::Scenario> scenarios;
  for (const auto& name : names) scenarios.push_back(sim::load_scenario(name, overrides));
  std::vector<std::optional<process::ProcessParams>> processes;
  for (const auto& s : scenarios) processes.push_back(process::read_process_params(s));
  // each scenario gets a folder of its own, so names must differ
  for (std::size_t i = 0; i < scenarios.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (scenarios[i].name == scenarios[j].name)
        throw std::invalid_argument(fmt::format("{} and {}: both scenarios are named '{}'; compare each once", names[j],
                                                names[i], scenarios[i].name));
  // names distinct from the report's own files, and every run's data within the memory limit
  report::check_output_names(scenarios);
  std::size_t memory = 0;
  for (const auto& s : scenarios) memory += s.controllers.size() * s.run_memory_bytes();
  sim::require_memory_fits(memory, "compare: the runs of these scenarios, each run's CSV held until all are written,");
  if (!o.allow_unstable)
    for (const auto& s : scenarios)
      for (const auto& c : s.controllers) refuse_unstable(s, c);
  // the output directory and each run's folder in it (never through a symbolic link), before the runs
  const fs::path out(o.out);
  io::prepare_output_directory(out, {out / "compare.csv", out / "compare.md", out / "report.md", out / "report.html",
                                     out / io::kManifestName});
  for (const auto& s : scenarios)
    for (const auto& c : s.controllers) io::make_directories_inside(out, fs::path(s.name) / c.name);

  // the same scenarios under the spec's default reading, where theirs differs, for the report: only the
  // adaptive controllers the paper gives an overshoot for (the report reads no other), run with the rest
  std::vector<sim::Scenario> all = scenarios;
  const auto unread = [](const sim::ControllerSpec& c) {
    return !law_traits(c.params.law).adaptive || c.paper.overshoot_pct.empty();
  };
  for (const auto& s : scenarios)
    if (auto d = sim::spec_default_reading(s)) {
      std::erase_if(d->controllers, unread);
      if (!d->controllers.empty()) all.push_back(std::move(*d));
    }

  // run every controller of them all, `jobs` at once, keeping each of the scenarios' runs' trace and metrics
  // as files to write in its own slot (the runs finish in any order; their files are collected in their order)
  struct RunOutput {
    std::vector<std::pair<fs::path, std::string>> files;
    std::vector<std::pair<std::string, double>> removal_metrics;
  };
  std::vector<std::vector<RunOutput>> outputs;
  std::size_t runs = 0;
  for (const auto& s : scenarios) {
    outputs.emplace_back(s.controllers.size());
    runs += s.controllers.size();
  }
  std::vector<std::vector<sim::ComparisonRow>> parts;
  {
    ProgressBar progress(runs);
    std::mutex progress_mutex;
    progress.start(scenarios.empty() ? std::string() : scenarios.front().name);
    const auto keep = [&](std::size_t si, std::size_t ci, const sim::Trace& trace,
                          const std::vector<StepMetrics>& steps) {
      const sim::Scenario& s = all[si];
      const sim::ControllerSpec& c = s.controllers[ci];
      if (si < scenarios.size()) {
        const std::optional<process::ProcessParams>& process = processes[si];
        RunOutput& run = outputs[si][ci];
        const fs::path dir = out / s.name / c.name;
        // what the run leaves on the plate
        std::string process_member;
        if (process) {
          const process::ProcessResult removal = process::evaluate_process(*process, s, trace);
          run.files.emplace_back(dir / "removal.csv", process::removal_csv(removal.map));
          run.files.emplace_back(dir / "profile.csv", process::profile_csv(removal));
          process_member = process::process_json(*process, removal);
          run.removal_metrics = process::process_metrics(removal);
        }
        std::string csv;
        sim::append_trace_csv(trace, csv);
        run.files.emplace_back(dir / "trace.csv", std::move(csv));
        if (!trace.arm.empty()) {
          std::string joints;
          sim::append_joints_csv(trace, joints);
          run.files.emplace_back(dir / "joints.csv", std::move(joints));
        }
        run.files.emplace_back(dir / "metrics.json", sim::metrics_json(s, c, steps, trace.faults, process_member));
      }
      // the bar of the scenarios' runs, one thread at a time
      if (si >= scenarios.size()) return;
      const std::lock_guard<std::mutex> lock(progress_mutex);
      progress.advance();
      progress.start(s.name + "/" + c.name + " done");
    };
    parts = sim::compare_scenarios(all, o.jobs, keep);
  }
  // the scenarios' rows, the process metrics beside each run's first, and every file in the order of the runs;
  // then the default readings' rows
  std::vector<sim::ComparisonRow> rows, default_rows;
  std::vector<std::pair<fs::path, std::string>> files;
  for (std::size_t si = 0; si < all.size(); ++si) {
    if (si >= scenarios.size()) {
      default_rows.insert(default_rows.end(), parts[si].begin(), parts[si].end());
      continue;
    }
    for (auto& row : parts[si])
      for (std::size_t ci = 0; ci < scenarios[si].controllers.size(); ++ci)
        if (scenarios[si].controllers[ci].name == row.controller && !outputs[si][ci].removal_metrics.empty())
          row.extra = outputs[si][ci].removal_metrics;
    rows.insert(rows.end(), parts[si].begin(), parts[si].end());
    for (auto& run : outputs[si])
      for (auto& file : run.files) files.push_back(std::move(file));
  }

  // the tables and every run's data, all together
  const std::string markdown = sim::comparison_markdown(rows);
  {
    io::OutputBatch batch;
    batch.add(out / "compare.csv", sim::comparison_csv(rows));
    batch.add(out / "compare.md", markdown);
    for (const auto& [path, text] : files) batch.add(path, text);
    batch.commit();
  }
  report::ReportInput input{scenarios, rows, default_rows, out, false};
  write_report(input);
  // the earlier run's files that this one did not write again (other scenarios, controllers, figures) go
  std::vector<fs::path> written{out / "compare.csv", out / "compare.md", out / "report.md", out / "report.html"};
  for (const auto& file : files) written.push_back(file.first);
  io::replace_outputs(out, written);
  fmt::print("{}\nwrote {}/compare.csv, compare.md, report.md, report.html and each run's trace.csv and metrics.json\n",
             markdown, o.out);

  // the figures, then the report again with them inline
  if (o.plot) {
    // every scenario's figures drawn together, `jobs` gnuplots at once, all in place or none
    report::FigureBatch figures(o.jobs);
    for (const auto& s : scenarios) {
      report::FigureRequest rq{s.name, {}, s.metrics.band, out / s.name};
      for (const auto& c : s.controllers) rq.runs.push_back({c.name, out / s.name / c.name / "trace.csv"});
      figures.add_runs(rq);
      if (!s.process) continue;
      std::vector<report::ProcessSeries> series;
      for (const auto& c : s.controllers)
        series.push_back({c.name, out / s.name / c.name / "removal.csv", out / s.name / c.name / "profile.csv"});
      figures.add_process(s.name, series, out / s.name);
    }
    io::add_outputs(out, figures.render());
    input.figures = true;
    write_report(input);
    fmt::print("drew the figures under {}/<scenario>/ and embedded them in {}/report.html\n", o.out, o.out);
  }
  return 0;
}

}  // namespace

Command add_compare(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare the controllers of scenarios (default: all built-in ones)");
  cmd->add_option("scenarios", options->scenarios, "Built-in scenario names or YAML files");
  cmd->add_option("--out", options->out, "Output directory")->capture_default_str();
  add_override_options(cmd, options->sets, options->set_files,
                       "Override a value in every scenario, KEY=VALUE (repeatable)");
  cmd->add_flag("--plot", options->plot, "Draw the figures (PNG and SVG, needs gnuplot) and embed them in the report");
  cmd->add_option("--jobs", options->jobs,
                  "Runs and gnuplots at once (default 0: one per processor); the outputs do not depend on it")
      ->check(CLI::Range(0, sim::kMaxJobs));
  cmd->add_flag("--allow-unstable", options->allow_unstable, "Run even if a loop's exact stability test fails");
  cmd->footer(
      "Prints one table per scenario: controller, overshoot %, settling time, max |error|, RMS error, and the\n"
      "paper's reported figures beside ours. Metrics are taken on the true contact force. Writes DIR/compare.csv,\n"
      "DIR/compare.md, DIR/report.md, DIR/report.html and DIR/<scenario>/<controller>/{trace.csv,metrics.json};\n"
      "a scenario with a `process:` section also gets removal.csv and profile.csv per run and the removal and\n"
      "waviness metrics in metrics.json, compare.csv and the report.");
  return [options] { return run_compare(*options); };
}

}  // namespace grindforce::cli
