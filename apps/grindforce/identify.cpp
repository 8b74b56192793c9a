#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grindforce/identify/cell_output.hpp"
#include "grindforce/identify/experiment.hpp"
#include "grindforce/identify/fit.hpp"
#include "grindforce/identify/identification_data.hpp"
#include "grindforce/io/directory_lock.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/report/identify_figures.hpp"
#include "grindforce/runtime/runner.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"

namespace grindforce::cli {
namespace {

struct IdentifyOptions {
  std::string config;
  std::vector<std::string> sets;
  std::vector<std::string> set_files;
  std::string trace;
  std::string out{"out/identify"};
  std::string name{"identified-cell"};
  int max_delay{8};
  bool plot{false};
};

// the files identify writes into `dir`
std::vector<std::filesystem::path> output_files(const std::filesystem::path& dir, bool plot) {
  std::vector<std::filesystem::path> files{dir / "cell.yaml", dir / "identify.json", dir / "identify.md"};
  if (plot) files.insert(files.end(), {dir / "identify-model.csv", dir / "identify.png", dir / "identify.svg"});
  return files;
}

// the fit of `trace`, then cell.yaml, identify.json, identify.md (and the figure) into o.out
int fit_and_write(const std::string& trace, const IdentifyOptions& o) {
  const std::filesystem::path dir(o.out);
  // the trace, the fit and the cell as a scenario that loads
  const auto data =
      identify::parse_identification_trace(io::read_text_file(trace, identify::kMaxIdentifyTraceBytes, "trace"), trace);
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
  fmt::print("identified {} ({} samples, {} in free space, {} in contact) in {:.2f} s:\n", trace, cell.samples,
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

// identify --trace TRACE.csv --out DIR: the outputs checked first, then the fit
int run_identify_trace(const IdentifyOptions& o) {
  io::prepare_output_directory(o.out, output_files(o.out, o.plot));
  return fit_and_write(o.trace, o);
}

// the experiment as the runtime's motion source: each cycle's command and phase
class ExperimentSource final : public runtime::MotionSource {
 public:
  explicit ExperimentSource(identify::IdentificationExperiment experiment) : experiment_(experiment) {}
  runtime::MotionCommand step(double, double f_measured, double) noexcept override {
    // a force that could not be had holds the last command (the supervisor faults on it)
    if (!std::isfinite(f_measured)) return {last_.x_command, static_cast<std::uint8_t>(last_.phase), false};
    last_ = experiment_.step(f_measured);
    return {last_.x_command, static_cast<std::uint8_t>(last_.phase), last_.done};
  }
  const identify::IdentificationExperiment& experiment() const noexcept { return experiment_; }

 private:
  identify::IdentificationExperiment experiment_;
  identify::ExperimentCommand last_{};
};

// identify CONFIG --out DIR: the experiment on the configured sensor and robot, through the runtime
// and under its supervisor (the experiment's own force limit; the travel limit as its displacement
// limit), its trace, then the fit
int run_identify_cell(const IdentifyOptions& o) {
  // the config with its overrides, and what runs: the start and the sample time
  std::vector<runtime::ConfigOverride> overrides;
  for (const sim::Override& v : parse_overrides(o.sets, o.set_files)) overrides.push_back({v.key, v.value, v.origin});
  runtime::RuntimeConfig c = runtime::load_runtime_config(o.config, overrides);
  const runtime::RuntimeParams params = c.control
                                            ? *c.control
                                            : simserver::runtime_params(sim::load_scenario(c.scenario), c.controller);
  if (c.robot.command == runtime::CommandMode::pose)
    throw std::invalid_argument(o.config + ": robot.command: identify commands along the force axis (axis)");
  // the experiment's bounds; the supervisor's force limit 3 f_d unless given, its displacement
  // limit the travel, its rate check left to the command's rate limit (the PRBS steps its offset)
  const runtime::IdentifyConfig& id = c.identify;
  identify::ExperimentParams e;
  e.amplitude = id.amplitude;
  e.travel_limit = id.travel_limit;
  e.approach_speed = std::min(id.approach_speed, c.safety.command_rate_limit);
  e.contact_force = id.contact_force;
  const double force_limit = id.force_limit > 0.0 ? id.force_limit : 3.0 * std::abs(params.force.desired);
  e.force_limit = force_limit;
  e.contact_threshold = std::min(e.contact_threshold, 0.5 * e.contact_force);
  e.rest_time = id.rest_time;
  e.free_time = id.free_time;
  e.contact_time = id.contact_time;
  // a tool's inertial force from the last free-space step rings out before the approach, and the
  // approach's start pushes less than the contact threshold (an arm's)
  e.free_settle_time = e.settle_time;
  e.approach_ramp_time = 0.1;
  e.retract_speed = std::min(e.retract_speed, c.safety.command_rate_limit);
  e.excitation_speed = std::min(e.excitation_speed, c.safety.command_rate_limit);
  e.validate("identify");
  if (!(force_limit > e.contact_force) || force_limit > 200.0)
    throw std::invalid_argument(
        fmt::format("{}: identify.force_limit: {} N must lie above identify.contact_force = "
                    "{} N and at most 200 N",
                    o.config, force_limit, e.contact_force));
  c.safety.force_limit = force_limit;
  // the law does not run; the supervisor checks the desired force against its limit, so the
  // experiment's own press force stands for it
  runtime::RuntimeParams experiment_params = params;
  experiment_params.force.desired = e.contact_force;
  c.safety.displacement_limit = id.travel_limit + id.amplitude;
  c.safety.displacement_rate_limit = 1e3;
  // long enough for every phase: rest, free, the approach over the whole travel, the press, the
  // contact, the retract; the experiment ends the run itself
  c.duration = e.rest_time + e.free_time + e.free_settle_time + e.approach_ramp_time +
               2.0 * e.travel_limit / e.approach_speed + e.contact_time + e.travel_limit / e.retract_speed +
               4.0 * e.settle_time + 2.0;
  ExperimentSource source(identify::identification_experiment(e, params.law.ts, params.x_start));
  // the outputs checked before anything moves; ours alone while it runs
  const std::filesystem::path dir(o.out);
  auto files = output_files(dir, o.plot);
  const auto trace = dir / "identify-trace.csv";
  files.push_back(trace);
  files.push_back(dir / "run.lock");
  io::prepare_output_directory(dir, files);
  const io::DirectoryLock lock(dir);
  // the experiment through the runtime, every cycle in the trace with its phase
  runtime::RunOptions options;
  options.stop_on = runtime::StopOn::signals;
  options.trace_path = trace.string();
  options.motion = &source;
  for (const auto p : {identify::Phase::rest, identify::Phase::free, identify::Phase::approach, identify::Phase::contact,
                       identify::Phase::retract})
    options.phase_names.emplace_back(identify::phase_name(p));
  options.on_warning = [](const std::string& w) { fmt::print(stderr, "grindforce: warning: {}\n", w); };
  fmt::print(
      "identify: the experiment on {} (sensor {}, robot {}): rest {} s, free-space PRBS of {} mm, approach "
      "at {} mm/s within {} mm, press to {} N, contact {} s; force limit {} N\n",
      o.config, to_string(c.sensor.protocol), to_string(c.robot.protocol), e.rest_time, e.amplitude * 1e3,
      e.approach_speed * 1e3, e.travel_limit * 1e3, e.contact_force, e.contact_time, force_limit);
  std::fflush(stdout);
  runtime::CellRunner runner(c, experiment_params, options);
  const runtime::RunResult r = runner.run();
  // a start-up that failed, a stop, a fault, an experiment that could not finish: retracted, said
  if (r.outcome == runtime::RunOutcome::startup_failed) throw std::runtime_error(r.failure);
  if (r.stopped()) {
    fmt::print(stderr, "grindforce: identify interrupted: retracted, then stopped; {} kept\n", trace.string());
    return 128 + (r.signal != 0 ? r.signal : 2);
  }
  fmt::print("{}", runtime::stats_text(r.stats));
  if (r.stats.fault != FaultCause::none) {
    fmt::print(stderr,
               "grindforce: identify: the supervisor latched {} at cycle {} and retracted; nothing was fitted "
               "({} kept)\n",
               to_string(r.stats.fault), r.stats.fault_cycle, trace.string());
    return 2;
  }
  const identify::ExperimentOutcome outcome = source.experiment().outcome();
  if (outcome != identify::ExperimentOutcome::completed) {
    fmt::print(stderr, "grindforce: identify: {}; nothing was fitted ({} kept)\n", identify::outcome_text(outcome),
               trace.string());
    return 2;
  }
  if (!runner.loop().source_done()) {
    fmt::print(stderr, "grindforce: identify: the experiment did not finish within {:.1f} s; nothing was fitted\n",
               c.duration);
    return 2;
  }
  fmt::print("wrote {}\n", trace.string());
  return fit_and_write(trace.string(), o);
}

}  // namespace

Command add_identify(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Identify the cell (position loop, contact, sensor) by an experiment on it, or from a recorded trace; write "
      "it as a scenario");
  cmd->add_option("config", o->config,
                  "A runtime config (as `run` takes): run the identification experiment on its sensor and robot");
  cmd->add_option("--trace", o->trace,
                  "Instead: fit a recorded run's trace.csv (t, x_command, x_measured, f_measured; an optional phase "
                  "column)");
  add_override_options(cmd, o->sets, o->set_files, "Override a config key, e.g. identify.travel_limit=0.01");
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
  return [o] {
    // one source of data: the cell, or a trace
    if (o->config.empty() == o->trace.empty())
      throw std::invalid_argument(
          "identify: give a runtime CONFIG (run the experiment on the cell) or --trace TRACE.csv (fit a recording), "
          "one of them");
    return o->trace.empty() ? run_identify_cell(*o) : run_identify_trace(*o);
  };
}

}  // namespace grindforce::cli
