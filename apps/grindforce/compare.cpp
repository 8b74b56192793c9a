#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "grindforce/sim/output.hpp"

namespace grindforce::cli {
namespace {

struct CompareOptions {
  std::vector<std::string> scenarios;
  std::string out{"out/compare"};
  std::vector<std::string> sets;
  bool allow_unstable{false};
};

int run_compare(const CompareOptions& o) {
  // load every scenario first, so a bad one stops the run before any output
  const std::vector<std::string> names = o.scenarios.empty() ? sim::builtin_scenario_names() : o.scenarios;
  const auto overrides = parse_overrides(o.sets);
  std::vector<sim::Scenario> scenarios;
  for (const auto& name : names) scenarios.push_back(sim::load_scenario(name, overrides));
  if (!o.allow_unstable)
    for (const auto& s : scenarios)
      for (const auto& c : s.controllers) refuse_unstable(s, c);

  // run every controller of every scenario
  std::vector<sim::ComparisonRow> rows;
  for (const auto& s : scenarios) {
    const auto part = sim::compare_scenario(s);
    rows.insert(rows.end(), part.begin(), part.end());
  }

  // the tables, on screen and on disk
  const std::string markdown = sim::comparison_markdown(rows);
  ensure_directory(o.out);
  sim::OutputBatch batch;
  batch.add(std::filesystem::path(o.out) / "compare.csv", sim::comparison_csv(rows));
  batch.add(std::filesystem::path(o.out) / "compare.md", markdown);
  batch.commit();
  fmt::print("{}\nwrote {}/compare.csv and {}/compare.md\n", markdown, o.out, o.out);
  return 0;
}

}  // namespace

Command add_compare(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare the controllers of scenarios (default: all built-in ones)");
  cmd->add_option("scenarios", options->scenarios, "Built-in scenario names or YAML files");
  cmd->add_option("--out", options->out, "Output directory for compare.csv and compare.md")->capture_default_str();
  cmd->add_option("--set", options->sets, "Override a value in every scenario, KEY=VALUE (repeatable)")->allow_extra_args(false)->type_name("KEY=VALUE");
  cmd->add_flag("--allow-unstable", options->allow_unstable, "Run even if a loop's exact stability test fails");
  cmd->footer("Prints one table per scenario: controller, overshoot %, settling time, max |error|, RMS error,\n"
              "and the paper's reported figures beside ours. Metrics are taken on the true contact force.");
  return [options] { return run_compare(*options); };
}

}  // namespace grindforce::cli
