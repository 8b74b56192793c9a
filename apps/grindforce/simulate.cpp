#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/process/process_result.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/helper_thread.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::cli {
namespace {

struct SimulateOptions {
  std::string scenario;
  std::string controller;
  std::string out{"out/simulate"};
  std::vector<std::string> sets;
  std::vector<std::string> set_files;
  bool allow_unstable{false};
  bool plot{false};
};

int run_simulate(const SimulateOptions& o) {
  // load and check everything before anything is written
  const sim::Scenario scenario = sim::load_scenario(o.scenario, parse_overrides(o.sets, o.set_files));
  const sim::ControllerSpec* controller = o.controller.empty() ? &scenario.controllers.back()
                                                               : &require_controller(scenario, o.controller);
  if (!o.allow_unstable) refuse_unstable(scenario, *controller);
  const std::optional<process::ProcessParams> process = process::read_process_params(scenario);
  // the output directory, writable, and no output there that would be refused after the run
  const std::filesystem::path out(o.out);
  std::vector<std::filesystem::path> outputs{out / "trace.csv",   out / "metrics.json", out / "removal.csv",
                                             out / "profile.csv", out / "joints.csv",   out / io::kManifestName};
  if (o.plot)
    for (const auto& f : report::figure_files(out)) outputs.push_back(f);
  io::prepare_output_directory(out, outputs);

  // the run's trace sized on a helper thread while the plant is built; the run, with trace.csv and
  // joints.csv written beside it as its samples finish; the files are staged, and take their place
  // with the others at the end, or all are removed
  sim::Trace trace;
  sim::HelperThread sizing([&] { sim::size_trace(scenario, trace); });
  sim::Simulation simulation(scenario, *controller);
  sizing.join();
  simulation.prepare(trace);
  io::OutputBatch batch;
  std::vector<std::filesystem::path> written{out / "trace.csv", out / "metrics.json"};
  io::StagedFile& trace_file = batch.open(written[0]);
  io::StagedFile* joints_file = nullptr;
  if (!trace.arm.empty()) {
    written.push_back(out / "joints.csv");
    joints_file = &batch.open(written.back());
  }
  sim::TraceCsvStream stream(trace, trace_file, joints_file);
  simulation.run(trace, stream.progress());
  // the figures and the removal while the files go to the disk
  const auto steps = sim::evaluate(scenario, trace);
  std::optional<process::ProcessResult> removal;
  if (process) removal = process::evaluate_process(*process, scenario, trace);
  batch.add(written[1], sim::metrics_json(scenario, *controller, steps, trace.faults,
                                          removal ? process::process_json(*process, *removal) : std::string()));
  if (removal) {
    written.push_back(out / "removal.csv");
    batch.add(written.back(), process::removal_csv(removal->map));
    written.push_back(out / "profile.csv");
    batch.add(written.back(), process::profile_csv(*removal));
  }
  // the streamed files whole and on the disk, then all the files in place together, or none
  stream.finish();
  batch.commit();
  // an earlier run's files that this one did not write again (figures, joints.csv) go
  io::replace_outputs(out, written);

  // a short summary
  const auto& m = steps.front();
  fmt::print("{} / {}: {} samples, overshoot {:.2f} %, settling {}, max |error| {:.3f} N, RMS {:.3f} N{}\n",
             scenario.name, controller->name, trace.size(), m.overshoot_pct,
             m.settled ? fmt::format("{:.3f} s", m.settling_time) : std::string("never"), m.max_abs_error, m.rms_error,
             trace.faults > 0 ? fmt::format(", {} faulty samples", trace.faults) : "");
  if (removal)
    fmt::print(
        "removal: mean {:.4g} um, peak-to-valley {:.4g} um, Wa {:.4g} um, Wq {:.4g} um, Wt {:.4g} um "
        "(Wq {:.3g} % of the mean)\n",
        1e6 * removal->mean, 1e6 * removal->peak_to_valley, 1e6 * removal->waviness.wa, 1e6 * removal->waviness.wq,
        1e6 * removal->waviness.wt, 100.0 * removal->waviness.wq / removal->mean);
  fmt::print("wrote {}/trace.csv{}{} and {}/metrics.json\n", o.out, trace.arm.empty() ? "" : ", joints.csv",
             removal ? ", removal.csv, profile.csv" : "", o.out);
  // the figures, from the data just written
  if (o.plot) {
    io::add_outputs(out, report::plot_runs({scenario.name,
                                            {{controller->name, std::filesystem::path(o.out) / "trace.csv"}},
                                            scenario.metrics.band,
                                            o.out}));
    if (removal)
      io::add_outputs(out, report::plot_process(scenario.name,
                                                {{controller->name, out / "removal.csv", out / "profile.csv"}}, out));
    fmt::print("drew force, force-transient, dx and gamma{} (.png, .svg) in {}\n",
               removal ? ", the removal map, removal-profile and waviness" : "", o.out);
  }
  return 0;
}

}  // namespace

Command add_simulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate",
                                     "Run one controller of a scenario on its plant (1-D, tool pad or the Panda arm)");
  cmd->add_option("scenario", options->scenario, "Built-in scenario name or a YAML file")->required();
  cmd->add_option("--controller", options->controller,
                  "Controller of the scenario to run (cic, avic, dpavic, ...; default: the last one)");
  cmd->add_option("--out", options->out, "Output directory for trace.csv and metrics.json")->capture_default_str();
  add_override_options(cmd, options->sets, options->set_files, "Override a scenario value, KEY=VALUE (repeatable)");
  cmd->add_flag("--plot", options->plot, "Draw the figures (PNG and SVG, needs gnuplot) next to the data");
  cmd->add_flag("--allow-unstable", options->allow_unstable, "Run even if the loop's exact stability test fails");
  cmd->footer(
      "Writes DIR/trace.csv (t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma;\n"
      "SI units, one row per sample) and DIR/metrics.json; with a `process:` section also DIR/removal.csv\n"
      "(x_m,y_m,depth_m: the removal map) and DIR/profile.csv (x_m,depth_m,waviness_m: the centre line).");
  return [options] { return run_simulate(*options); };
}

}  // namespace grindforce::cli
