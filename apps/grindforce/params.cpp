// grindforce params: every parameter's unit, range, default and description, from the schema tables.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grindforce/core/impedance_params.hpp"
#include "grindforce/core/validation.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/process/process_params.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/pad_plant.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce::cli {
namespace {

struct ParamsOptions {
  bool markdown{false};
  std::string check;
};

// one row of a section's table
struct Row {
  std::string key;
  std::string unit;
  std::string allowed;
  std::string fallback;
  std::string when;
  std::string tuned;
  std::string description;
};

// one table: its title, the prefix of its keys and its rows
struct Section {
  std::string title;
  std::string prefix;
  std::string note;
  std::vector<Row> rows;
  bool law{false};
};

// the laws that read `group`, as the table's "read by" column says it
std::string readers(LawParameterGroup group) {
  if (group == LawParameterGroup::impedance || group == LawParameterGroup::common) return "every law";
  if (group == LawParameterGroup::ntd) return "use_ntd";
  std::string out;
  for (const LawTraits& t : kImpedanceLaws)
    if (law_reads(t.law, group, true)) out += (out.empty() ? "" : ", ") + std::string(t.name);
  return out;
}

// a law parameter's row, under `key` as a scenario names it
Row law_row(const LawParameter& f, std::string_view key) {
  const ranges::ParameterSpec spec{key, f.unit, f.allowed, f.description};
  const std::string tuned = f.tunable.tunable() ? validation::show(f.tunable.lo) + " .. " + validation::show(f.tunable.hi)
                                                : "";
  return {std::string(key),           std::string(f.unit),
          validation::describe(spec), validation::show(f.default_value()),
          readers(f.group),           tuned,
          std::string(f.description)};
}

// the rows of a schema table
template <class S, std::size_t N>
std::vector<Row> rows_of(const std::array<ranges::Field<S>, N>& table) {
  std::vector<Row> rows;
  for (const auto& f : table)
    rows.push_back({std::string(f.spec.key), std::string(f.spec.unit), validation::describe(f.spec),
                    validation::show(f.default_value()), std::string(f.spec.when), "", std::string(f.spec.description)});
  return rows;
}

std::vector<Section> sections() {
  std::vector<Section> out;
  // the scenario's own numbers, then the laws' parameters
  out.push_back({"Scenario", "", "`sample_time` is the laws' ts. duration / sample_time must lie in 1 .. 1e8 samples.",
                 rows_of(sim::kScenarioParameters)});
  out.push_back({"Desired force", "force.", "", rows_of(sim::kForceParameters)});
  Section laws{"Controllers", "controllers.<name>.", "", {}, true};
  for (const LawParameter& f : kImpedanceParameters) laws.rows.push_back(law_row(f, f.key));
  out.push_back(std::move(laws));
  // the plant and the sensor
  out.push_back({"Plant", "plant.", "", rows_of(sim::kPlantParameters)});
  out.push_back({"Robot position loop", "plant.robot.", "", rows_of(sim::kPositionLoopParameters)});
  out.push_back({"Contact", "plant.environment.", "", rows_of(sim::kEnvironmentParameters)});
  out.push_back({"Surface", "plant.environment.surface.", "", rows_of(sim::kSurfaceParameters)});
  out.push_back({"Stiffness disturbance", "plant.environment.disturbance.",
                 "The disturbed stiffness must also stay within the contact stiffness's range.",
                 rows_of(sim::kDisturbanceParameters)});
  out.push_back({"Stiffness patch", "plant.environment.patch.", "", rows_of(sim::kPatchParameters)});
  out.push_back({"Thin wall", "plant.environment.thin_wall.", "", rows_of(sim::kThinWallParameters)});
  out.push_back({"Panda arm", "plant.panda.", "`path_start` [m] must be three finite coordinates.",
                 rows_of(sim::kPandaPlantParameters)});
  out.push_back({"Tool pad", "plant.pad.", "", rows_of(sim::kPadParameters)});
  out.push_back({"Sensor", "sensor.", "", rows_of(sim::kSensorParameters)});
  out.push_back({"Sensor gravity", "sensor.gravity.", "", rows_of(sim::kSensorGravityParameters)});
  out.push_back(
      {"Metrics", "metrics.", "steady_after must also be <= duration - sample_time.", rows_of(sim::kMetricsParameters)});
  // the process
  out.push_back(
      {"Process", "process.", "profile_step must also be <= cutoff / 4.", rows_of(process::kProcessParameters)});
  return out;
}

// a row's unit, "-" when dimensionless
std::string unit(const Row& r) { return r.unit.empty() ? "-" : r.unit; }

// a cell of a Markdown table: its pipes escaped
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string markdown() {
  std::string out =
      "# Parameters\n\n"
      "Every parameter a scenario sets, from the schema the code reads: validate() checks these ranges, the\n"
      "Python docstrings and `tune`'s search bounds come from the same tables. Generated by\n"
      "`grindforce params --markdown`; a test fails when this file differs from what it prints.\n";
  for (const Section& s : sections()) {
    // each section's heading, note and table
    out += fmt::format("\n## {}{}\n\n", s.title, s.prefix.empty() ? "" : " (`" + s.prefix + "*`)");
    if (!s.note.empty()) out += s.note + "\n\n";
    if (s.law) {
      out += "| key | unit | allowed | default | read by | tuned over | description |\n";
      out += "|---|---|---|---:|---|---|---|\n";
      for (const Row& r : s.rows)
        out += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} |\n", r.key, unit(r), cell(r.allowed), r.fallback,
                           r.when, r.tuned, cell(r.description));
    } else {
      out += "| key | unit | allowed | default | read when | description |\n";
      out += "|---|---|---|---:|---|---|\n";
      for (const Row& r : s.rows)
        out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", r.key, unit(r), cell(r.allowed), r.fallback,
                           r.when.empty() ? "always" : r.when, cell(r.description));
    }
  }
  return out;
}

std::string text() {
  std::string out;
  for (const Section& s : sections())
    for (const Row& r : s.rows)
      out += fmt::format("{:<48} {:<8} {:<40} {:<10} {}\n", s.prefix + r.key, unit(r), r.allowed, r.fallback,
                         r.description);
  return out;
}

int run_params(const ParamsOptions& o) {
  const std::string out = o.markdown ? markdown() : text();
  if (o.check.empty()) {
    fmt::print("{}", out);
    return 0;
  }
  // the file against what this prints
  if (io::read_text_file(o.check, io::kMaxSmallOutputBytes, "--check file") == out) return 0;
  fmt::print(stderr, "grindforce params: {} differs from `grindforce params{}`: regenerate it with that command\n",
             o.check, o.markdown ? " --markdown" : "");
  return 1;
}

}  // namespace

Command add_params(CLI::App& app) {
  auto options = std::make_shared<ParamsOptions>();
  CLI::App* cmd = app.add_subcommand("params", "Every parameter's unit, allowed range, default and description");
  cmd->add_flag("--markdown", options->markdown, "Print docs/parameters.md: one Markdown table per section");
  cmd->add_option("--check", options->check,
                  "Print nothing; exit 1 when FILE differs from what would be printed (the docs' staleness test)");
  cmd->footer(
      "Read from the schema tables that validate(), the Python docstrings and tune's search bounds read:\n"
      "kImpedanceParameters (core/impedance_params.hpp), the scenario's and the plant's tables (sim/scenario.hpp,\n"
      "sim/position_loop.hpp, sim/environment.hpp, sim/pad_plant.hpp, sim/force_sensor.hpp,\n"
      "sim/sensor_gravity.hpp) and the process's (process/process_params.hpp).");
  return [options] { return run_params(*options); };
}

}  // namespace grindforce::cli
