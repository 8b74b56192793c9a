#include <fmt/format.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "grindforce/io/directory_lock.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/runtime/protocols.hpp"
#include "grindforce/runtime/realtime.hpp"
#include "grindforce/runtime/runner.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"

namespace grindforce::cli {
namespace {

// set by SIGINT / SIGTERM: the sim-server ends at its next cycle (`run` stops through its runner)
std::atomic<bool> g_stop{false};
// the handler only sets the flag
extern "C" void on_signal(int) { g_stop.store(true); }

// installs the handler for SIGINT and SIGTERM
void catch_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

// asks for real-time scheduling on the calling thread (the sim-server's); throws when required and refused
void realtime_or_warn(const runtime::RuntimeConfig& c) {
  if (!c.realtime) return;
  const runtime::RealtimeResult r = runtime::enable_realtime(c.priority);
  if (r.warning.empty()) return;
  if (c.require_realtime) throw std::runtime_error("real-time required but " + r.warning);
  fmt::print(stderr, "grindforce: warning: {}continuing without\n", r.warning);
}

// the exit code of an interrupted run: 128 + the signal, as a shell reports it
int interrupted_code(int signal) { return 128 + (signal != 0 ? signal : SIGINT); }

int run_run(const std::string& path, const std::vector<sim::Override>& overrides) {
  // config (with the overrides: tune's tuned.yaml applies to a `control:` section), scenario,
  // socket and log, all before the loop
  std::vector<runtime::ConfigOverride> to_config;
  for (const sim::Override& o : overrides) to_config.push_back({o.key, o.value, o.origin});
  const runtime::RuntimeConfig c = runtime::load_runtime_config(path, to_config);
  // a config without `control:` runs a scenario's controller: the controllers.* overrides are its
  std::vector<sim::Override> to_scenario;
  if (!c.control)
    for (const sim::Override& o : overrides)
      if (o.key.rfind("controllers.", 0) == 0) to_scenario.push_back(o);
  // the law from the config's `control:` section, or from the scenario's controller
  std::optional<sim::Scenario> scenario;
  if (!c.control || c.robot.command == runtime::CommandMode::pose) scenario = sim::load_scenario(c.scenario, to_scenario);
  const runtime::RuntimeParams params = c.control ? *c.control : simserver::runtime_params(*scenario, c.controller);
  // the output directory, writable and ours alone, with no output there that is not a regular file
  // (a symbolic link is never followed); the previous run's statistics never beside this run's trace
  const auto json_path = std::filesystem::path(c.output) / "stats.json";
  const auto trace_path = std::filesystem::path(c.output) / "trace.csv";
  io::prepare_output_directory(c.output, {json_path, trace_path, std::filesystem::path(c.output) / "run.lock"});
  const io::DirectoryLock lock(c.output);
  std::error_code removed;
  std::filesystem::remove(json_path, removed);
  if (removed) {
    throw std::runtime_error(json_path.string() + ": cannot remove the previous run's: " + removed.message());
  }
  // the runner: the loop on its own thread, stopped (and retracted) by SIGINT or SIGTERM, which stay
  // caught until the statistics are written
  runtime::CellLinks links;
  if (c.robot.command == runtime::CommandMode::pose) links.pose = simserver::make_pose_reference(*scenario);
  runtime::RunOptions options;
  options.stop_on = runtime::StopOn::signals;
  options.trace_path = trace_path.string();
  options.on_warning = [](const std::string& w) { fmt::print(stderr, "grindforce: warning: {}\n", w); };
  runtime::CellRunner runner(c, params, std::move(options), std::move(links));
  const runtime::RunResult result = runner.run();
  if (result.outcome == runtime::RunOutcome::startup_failed) throw std::runtime_error(result.failure);
  if (result.outcome == runtime::RunOutcome::stopped_at_startup) {
    fmt::print(stderr, "grindforce: interrupted while waiting for the hardware; nothing was commanded but the start\n");
    return interrupted_code(result.signal);
  }
  // the statistics, printed and saved whole or not at all
  const runtime::RunStats& stats = result.stats;
  std::string stats_error;
  try {
    io::OutputBatch batch;
    batch.add(json_path, runtime::stats_json(stats));
    batch.commit();
  } catch (const std::exception& e) {
    stats_error = e.what();
  }
  fmt::print("{} / {} over UDP (sensor {}, robot {} {}): {}", params.name, params.controller,
             to_string(c.sensor.protocol), to_string(c.robot.protocol), to_string(c.robot.command),
             runtime::stats_text(stats));
  // only what was written is said to be
  if (!stats.log_error.empty()) fmt::print(stderr, "grindforce: {}\n", stats.log_error);
  if (!stats_error.empty()) fmt::print(stderr, "grindforce: {}\n", stats_error);
  if (stats.log_error.empty()) fmt::print("wrote {}\n", trace_path.string());
  if (stats_error.empty()) fmt::print("wrote {}\n", json_path.string());
  if (result.outcome == runtime::RunOutcome::interrupted) {
    fmt::print(stderr, "grindforce: interrupted by signal {}: retracted, then stopped\n", result.signal);
    return interrupted_code(result.signal);
  }
  if (!stats.log_error.empty() || !stats_error.empty()) return 1;
  return stats.fault == FaultCause::none ? 0 : 2;
}

int run_sim_server(const std::string& path) {
  // config, scenario and socket, then the plant's loop until the controller goes quiet
  const runtime::RuntimeConfig c = runtime::load_runtime_config(path);
  const sim::Scenario scenario = sim::load_scenario(c.scenario);
  simserver::SimServer server(c, scenario);
  catch_signals();
  std::exception_ptr error;
  std::thread rt([&] {
    try {
      realtime_or_warn(c);
      server.run(&g_stop);
    } catch (...) {
      error = std::current_exception();
    }
  });
  fmt::print("sim-server: {} as a {} sensor on {}:{} and a {} robot on {}:{}, for the controller at {}:{} and {}:{}\n",
             scenario.name, to_string(c.sensor.protocol), c.sensor.remote.address, c.sensor.remote.port,
             to_string(c.robot.protocol), c.robot.remote.address, server.robot_port(), c.sensor.local.address,
             c.sensor.local.port, c.robot.local.address, c.robot.local.port);
  if (!c.server.calibration_out.empty())
    fmt::print("sim-server: wrote the arm's sensor calibration to {}\n", c.server.calibration_out);
  if (const std::string_view note = runtime::robot_protocol(c.robot.protocol).sim_note; !note.empty())
    fmt::print("sim-server: {}\n", note);
  std::fflush(stdout);
  rt.join();
  if (error) std::rethrow_exception(error);
  fmt::print("sim-server: {} commands applied, {} datagrams dropped", server.commands(), server.dropped());
  fmt::print("{}\n", server.robot_summary());
  return 0;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("run", "Run the 1 kHz force loop against a sensor and robot over UDP");
  cmd->add_option("config", *path, "Runtime YAML config (see docs/runtime.md)")->required();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto set_files = std::make_shared<std::vector<std::string>>();
  add_override_options(cmd, *sets, *set_files,
                       "Override a config key, e.g. control.b=7.5 or safety.force_limit=20 (repeatable); tune's "
                       "controllers.NAME.KEY is taken as control.KEY");
  cmd->footer(
      "Writes OUTPUT/trace.csv (every cycle) and OUTPUT/stats.json (timing and packet counts), holding\n"
      "OUTPUT/run.lock: a second run into the same directory is refused.\n"
      "SIGINT or SIGTERM retracts, then stops. Exit code 2 when the safety supervisor latched a fault,\n"
      "128 + the signal when interrupted, 1 on an error (a file that could not be written included).");
  return [path, sets, set_files] { return run_run(*path, parse_overrides(*sets, *set_files)); };
}

Command add_sim_server(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("sim-server",
                                     "Serve the scenario's plant (1-D or the Panda arm) as a UDP sensor and robot");
  cmd->add_option("config", *path, "Runtime YAML config (the same file `run` reads)")->required();
  return [path] { return run_sim_server(*path); };
}

}  // namespace grindforce::cli
