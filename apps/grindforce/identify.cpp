#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "grindforce/identify/cell_output.hpp"
#include "grindforce/identify/fit.hpp"
#include "grindforce/identify/identification_data.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/report/identify_figures.hpp"

namespace grindforce::cli {
namespace {

struct IdentifyOptions {
  std::string trace;
  std::string out{"out/identify"};
  std::string name{"identified-cell"};
  int max_delay{8};
  bool plot{false};
};

// identify --trace TRACE.csv --out DIR: fit, then cell.yaml, identify.json, identify.md (and the figure)
int run_identify_trace(const IdentifyOptions& o) {
  if (o.trace.empty())
    throw std::invalid_argument("identify: --trace TRACE.csv is required (a run's trace.csv, or the experiment's)");
  // the outputs checked before the fit
  const std::filesystem::path dir(o.out);
  std::vector<std::filesystem::path> files{dir / "cell.yaml", dir / "identify.json", dir / "identify.md"};
  if (o.plot) files.insert(files.end(), {dir / "identify-model.csv", dir / "identify.png", dir / "identify.svg"});
  io::prepare_output_directory(dir, files);
  // the trace, the fit and the cell as a scenario that loads
  const auto data = identify::parse_identification_trace(
      io::read_text_file(o.trace, identify::kMaxIdentifyTraceBytes, "trace"), o.trace);
  identify::FitOptions fit;
  fit.max_delay = o.max_delay;
  const identify::IdentifiedCell cell = identify::fit_cell(data, fit);
  const std::string yaml = identify::cell_yaml(cell, o.name);
  sim::parse_scenario(yaml, (dir / "cell.yaml").string());
  // every file whole or none
  io::OutputBatch batch;
  batch.add(dir / "cell.yaml", yaml);
  batch.add(dir / "identify.json", identify::identify_json(cell));
  batch.add(dir / "identify.md", identify::identify_md(cell));
  if (o.plot) batch.add(dir / "identify-model.csv", identify::model_csv(data, identify::model_response(cell, data)));
  batch.commit();
  // what was found
  fmt::print("identified {} ({} samples, {} in free space, {} in contact) in {:.2f} s:\n", o.trace, cell.samples,
             cell.free_samples, cell.contact_samples, cell.seconds);
  const auto line = [](const char* what, const identify::Estimate& e, double scale, const char* unit) {
    fmt::print("  {:<26} {:>10.5g} {:<6} (95 %: {:.5g} .. {:.5g})\n", what, e.value * scale, unit, e.lo * scale,
               e.hi * scale);
  };
  line("position loop frequency", cell.natural_frequency_hz, 1.0, "Hz");
  line("position loop damping", cell.damping_ratio, 1.0, "");
  fmt::print("  {:<26} {:>10} {:<6} (not rejected: {} .. {})\n", "command delay", cell.command_delay.value, "samples",
             cell.command_delay.lo, cell.command_delay.hi);
  line("contact stiffness", cell.contact_stiffness, 1.0, "N/m");
  line("contact damping", cell.contact_damping, 1.0, "N*s/m");
  line("gap", cell.gap, 1e3, "mm");
  line("sensor cutoff", cell.sensor_cutoff_hz, 1.0, "Hz");
  fmt::print("  {:<26} {:>10} {:<6} (not rejected: {} .. {})\n", "sensor delay", cell.sensor_delay.value, "samples",
             cell.sensor_delay.lo, cell.sensor_delay.hi);
  line("sensor noise sigma", cell.noise_std, 1.0, "N");
  line("sensor bias", cell.bias, 1.0, "N");
  fmt::print("wrote {}, {}, {}\n", (dir / "cell.yaml").string(), (dir / "identify.json").string(),
             (dir / "identify.md").string());
  // the figure: measured against the model, phase by phase
  if (o.plot) {
    report::plot_identification(dir / "identify-model.csv", dir, o.name);
    fmt::print("wrote {} and identify.png, .svg beside it\n", (dir / "identify-model.csv").string());
  }
  return 0;
}

}  // namespace

Command add_identify(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify", "Identify the cell (position loop, contact, sensor) from a recorded trace; write it as a scenario");
  cmd->add_option("--trace", o->trace,
                  "A run's trace.csv (t, x_command, x_measured, f_measured; an optional phase column)");
  cmd->add_option("--out", o->out, "Output directory: cell.yaml, identify.json, identify.md (default out/identify)");
  cmd->add_option("--name", o->name, "The identified scenario's name (default identified-cell)");
  cmd->add_option("--max-delay", o->max_delay, "Largest command and sensor delay searched [samples] (default 8)")
      ->check(CLI::Range(0, 64));
  cmd->add_flag("--plot", o->plot, "Also draw the measured data against the model, per phase (needs gnuplot)");
  cmd->footer(
      "The fit: least squares on the simulator's own 1-D plant (second-order position loop with a command delay,\n"
      "Kelvin-Voigt contact with the surface at a gap, first-order sensor with a delay), each integer delay searched;\n"
      "every value with a 95 % interval (docs/identify.md). Data that cannot identify the cell (never in contact, no\n"
      "excitation in free space, too few samples) is refused, saying what is missing.");
  return [o] { return run_identify_trace(*o); };
}

}  // namespace grindforce::cli
