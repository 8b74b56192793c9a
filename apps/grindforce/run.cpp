#include <fmt/format.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/realtime.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"

namespace grindforce::cli {
namespace {

// set by SIGINT / SIGTERM: the loops end at their next cycle
std::atomic<bool> g_stop{false};

// the handler only sets the flag
extern "C" void on_signal(int) { g_stop.store(true); }

// installs the handler for SIGINT and SIGTERM
void catch_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

// asks for real-time scheduling on the calling thread; throws when required and refused
void realtime_or_warn(const runtime::RuntimeConfig& c, runtime::RunStats* stats) {
  if (!c.realtime) return;
  const runtime::RealtimeResult r = runtime::enable_realtime(c.priority);
  if (stats != nullptr) {
    stats->realtime_scheduling = r.scheduling;
    stats->memory_locked = r.memory_locked;
  }
  if (r.warning.empty()) return;
  if (c.require_realtime) throw std::runtime_error("real-time required but " + r.warning);
  fmt::print(stderr, "grindforce: warning: {}continuing without\n", r.warning);
}

int run_run(const std::string& path) {
  // config, scenario, socket and log, all before the loop
  const runtime::RuntimeConfig c = runtime::load_runtime_config(path);
  // the law from the config's `control:` section, or from the scenario's controller
  std::optional<sim::Scenario> scenario;
  if (!c.control || c.robot.command == runtime::CommandMode::pose) scenario = sim::load_scenario(c.scenario);
  const runtime::RuntimeParams params = c.control ? *c.control : simserver::runtime_params(*scenario, c.controller);
  ensure_directory(c.output);
  std::unique_ptr<runtime::PoseReference> pose;
  if (c.robot.command == runtime::CommandMode::pose) pose = simserver::make_pose_reference(*scenario);
  runtime::RuntimeLoop loop(c, params, runtime::make_sensor_link(c.sensor),
                            runtime::make_robot_link(c.robot, params.x_start), std::move(pose));
  runtime::TraceWriter writer((std::filesystem::path(c.output) / "trace.csv").string());
  loop.set_writer(&writer);
  catch_signals();
  // the loop in a thread of its own, real-time when permitted
  runtime::RunStats stats;
  std::exception_ptr error;
  std::thread rt([&] {
    try {
      runtime::RunStats granted;
      realtime_or_warn(c, &granted);
      if (const std::string missing = loop.wait_for_hardware(); !missing.empty()) throw std::runtime_error(missing);
      stats = loop.run(&g_stop);
      stats.realtime_scheduling = granted.realtime_scheduling;
      stats.memory_locked = granted.memory_locked;
    } catch (...) {
      error = std::current_exception();
    }
  });
  rt.join();
  writer.close();
  if (error) std::rethrow_exception(error);
  // the statistics, printed and saved
  stats.log_overflows = writer.overflows();
  const auto json_path = std::filesystem::path(c.output) / "stats.json";
  std::ofstream(json_path) << runtime::stats_json(stats);
  fmt::print("{} / {} over UDP (sensor {}, robot {} {}): {}", params.name, params.controller,
             to_string(c.sensor.protocol), to_string(c.robot.protocol), to_string(c.robot.command),
             runtime::stats_text(stats));
  fmt::print("wrote {}/trace.csv and {}\n", c.output, json_path.string());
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
      realtime_or_warn(c, nullptr);
      server.run(&g_stop);
    } catch (...) {
      error = std::current_exception();
    }
  });
  fmt::print("sim-server: {} as a {} sensor on {}:{} and a {} robot on {}:{}, for the controller at {}:{} and {}:{}\n",
             scenario.name, to_string(c.sensor.protocol), c.sensor.remote.address, c.sensor.remote.port,
             to_string(c.robot.protocol), c.robot.remote.address, c.robot.remote.port, c.sensor.local.address,
             c.sensor.local.port, c.robot.local.address, c.robot.local.port);
  if (!c.server.calibration_out.empty())
    fmt::print("sim-server: wrote the arm's sensor calibration to {}\n", c.server.calibration_out);
  std::fflush(stdout);
  rt.join();
  if (error) std::rethrow_exception(error);
  fmt::print("sim-server: {} commands applied, {} datagrams dropped", server.commands(), server.dropped());
  if (server.robot_late() > 0 || server.robot_stopped())
    fmt::print(", {} late answers{}", server.robot_late(), server.robot_stopped() ? " (the robot stopped)" : "");
  fmt::print("\n");
  return 0;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("run", "Run the 1 kHz force loop against a sensor and robot over UDP");
  cmd->add_option("config", *path, "Runtime YAML config (see docs/runtime.md)")->required();
  cmd->footer(
      "Writes OUTPUT/trace.csv (every cycle) and OUTPUT/stats.json (timing and packet counts).\n"
      "Exit code 2 when the safety supervisor latched a fault.");
  return [path] { return run_run(*path); };
}

Command add_sim_server(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("sim-server",
                                     "Serve the scenario's plant (1-D or the Panda arm) as a UDP sensor and robot");
  cmd->add_option("config", *path, "Runtime YAML config (the same file `run` reads)")->required();
  return [path] { return run_sim_server(*path); };
}

}  // namespace grindforce::cli
