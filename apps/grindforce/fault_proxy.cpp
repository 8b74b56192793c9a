#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/simserver/fault_proxy.hpp"

namespace grindforce::cli {
namespace {

// set by SIGINT / SIGTERM: the proxy stops and reports
std::atomic<bool> g_proxy_stop{false};

// the handler only sets the flag
extern "C" void on_proxy_signal(int) { g_proxy_stop.store(true); }

// what the command line gives beside the config
struct ProxyOptions {
  std::string config;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::string report;
  std::string events;
};

int run_fault_proxy(const ProxyOptions& o) {
  // the config, with the command line's seed and duration over it
  simserver::FaultProxyConfig c = simserver::load_fault_proxy_config(o.config);
  if (o.seed) c.seed = *o.seed;
  if (o.duration) {
    if (!(*o.duration >= 0.0 && *o.duration <= 86400.0 * 7))
      throw std::invalid_argument(
          fmt::format("--duration: {} is outside [0, 604800] s (0: until a signal)", *o.duration));
    c.duration = *o.duration;
  }
  // the output paths checked before anything runs: a report that cannot be written is an error now
  for (const std::string* path : {&o.report, &o.events}) {
    if (path->empty()) continue;
    const std::filesystem::path p(*path);
    const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    const auto st = std::filesystem::symlink_status(p, ec);
    if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
      throw std::invalid_argument(*path + ": not a regular file (the proxy writes only regular files)");
    if (!std::filesystem::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0)
      throw std::invalid_argument(*path + ": its directory " + dir.string() + " is not a writable directory");
  }
  simserver::FaultProxy proxy(c);
  std::signal(SIGINT, on_proxy_signal);
  std::signal(SIGTERM, on_proxy_signal);
  fmt::print(
      "fault-proxy: seed {}; sensor: {}:{} (controller side) <-> {}:{} (hardware side); "
      "robot: {}:{} <-> {}:{}\n",
      c.seed, c.sensor.controller_side.address, proxy.controller_port(false), c.sensor.hardware_side.address,
      proxy.hardware_port(false), c.robot.controller_side.address, proxy.controller_port(true),
      c.robot.hardware_side.address, proxy.hardware_port(true));
  std::fflush(stdout);
  // the forwarding loop in a thread of its own (real-time when `priority` is set)
  std::string warning;
  std::thread forward([&] { warning = proxy.run(&g_proxy_stop); });
  forward.join();
  if (!warning.empty()) fmt::print(stderr, "grindforce: warning: fault-proxy: {}continued without\n", warning);
  // the counts, printed and written whole or not at all
  fmt::print("{}", proxy.counts_json());
  io::OutputBatch batch;
  if (!o.report.empty()) batch.add(o.report, proxy.counts_json());
  if (!o.events.empty()) batch.add(o.events, proxy.events_csv());
  batch.commit();
  if (!o.report.empty()) fmt::print("wrote {}\n", o.report);
  if (!o.events.empty()) fmt::print("wrote {}\n", o.events);
  return 0;
}

}  // namespace

Command add_fault_proxy(CLI::App& app) {
  auto o = std::make_shared<ProxyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fault-proxy", "Forward UDP between `run` and the hardware, injecting seeded network faults (loss, delay, ...)");
  cmd->add_option("config", o->config, "Fault proxy YAML config (see docs/runtime.md, \"Network faults\")")->required();
  cmd->add_option("--seed", o->seed, "Seed of the faults (overrides the config's `seed`)");
  cmd->add_option("--duration", o->duration, "Stop after this long [s] (overrides `duration`; 0: until a signal)");
  cmd->add_option("--report", o->report, "Write the fault counts per direction here (JSON) at the end");
  cmd->add_option("--events", o->events, "Write every injected fault, silence and stall here (CSV) at the end");
  cmd->footer("SIGINT or SIGTERM stops it; the counts are printed (and written) then.");
  return [o] { return run_fault_proxy(*o); };
}

}  // namespace grindforce::cli
