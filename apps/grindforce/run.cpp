#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stop_token>
#include <string_view>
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

// the status line `run` shows on a terminal, about 4.5 times a second: force against f_d, the
// supervisor's state, the faults, the cycles and the time left. It reads the trace as its writer
// thread flushes it (whole lines, every 100 ms) on a thread of its own, so the loop's thread is never
// asked for anything; the line is rewritten in place with '\r' and cleared when it stops
class StatusLine {
 public:
  //! Starts showing the newest state of the trace at `trace` (its header written) on `out`, for a
  //! run of `duration` [s].
  StatusLine(std::filesystem::path trace, double duration, std::FILE* out)
      : trace_(std::move(trace)), duration_(duration), out_(out), thread_([this](std::stop_token s) { show(s); }) {}
  //! Stops and clears the line.
  ~StatusLine() { stop(); }
  //! Not copyable.
  StatusLine(const StatusLine&) = delete;
  //! Not assignable.
  StatusLine& operator=(const StatusLine&) = delete;
  //! Stops the thread and clears the line it showed; idempotent.
  void stop() {
    if (!thread_.joinable()) return;
    thread_.request_stop();
    thread_.join();
  }

 private:
  // the thread: every 220 ms the lines flushed since, then the line; cleared at the stop
  void show(const std::stop_token& stop) {
    const int fd = ::open(trace_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    while (!stop.stop_requested()) {
      // a sleep the stop cuts short
      for (int i = 0; i < 22 && !stop.stop_requested(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      // the lines flushed since the last read
      char buffer[65536];
      ssize_t n = 0;
      while ((n = ::read(fd, buffer, sizeof buffer)) > 0) pending_.append(buffer, static_cast<std::size_t>(n));
      std::size_t start = 0;
      for (std::size_t end = pending_.find('\n'); end != std::string::npos; end = pending_.find('\n', start)) {
        take(std::string_view(pending_).substr(start, end - start));
        start = end + 1;
      }
      pending_.erase(0, start);
      if (have_cycle_ && !stop.stop_requested()) print();
    }
    ::close(fd);
    // the line cleared, so what the run prints next starts on a clean line
    if (width_ > 0) {
      std::fprintf(out_, "\r%*s\r", static_cast<int>(width_), "");
      std::fflush(out_);
    }
  }

  // one line of the trace: the header's column numbers, or a cycle's values
  void take(std::string_view line) {
    std::string_view fields[16];
    std::size_t count = 0;
    for (std::size_t from = 0; count < 16;) {
      const std::size_t comma = line.find(',', from);
      fields[count++] = line.substr(from, comma == std::string_view::npos ? std::string_view::npos : comma - from);
      if (comma == std::string_view::npos) break;
      from = comma + 1;
    }
    // the header names the columns
    if (!have_header_) {
      for (std::size_t i = 0; i < count; ++i) {
        if (fields[i] == "cycle") columns_.cycle = i;
        if (fields[i] == "t") columns_.t = i;
        if (fields[i] == "f_desired") columns_.f_desired = i;
        if (fields[i] == "f_measured") columns_.f_measured = i;
        if (fields[i] == "state") columns_.state = i;
        if (fields[i] == "fault") columns_.fault = i;
      }
      have_header_ = true;
      return;
    }
    const std::size_t last = std::max(
        {columns_.cycle, columns_.t, columns_.f_desired, columns_.f_measured, columns_.state, columns_.fault});
    if (count <= last) return;
    // the cycle's values; the force is averaged over the lines since the last status
    cycles_ = std::strtoull(std::string(fields[columns_.cycle]).c_str(), nullptr, 10) + 1;
    t_ = std::strtod(std::string(fields[columns_.t]).c_str(), nullptr);
    f_desired_ = std::strtod(std::string(fields[columns_.f_desired]).c_str(), nullptr);
    if (const double f = std::strtod(std::string(fields[columns_.f_measured]).c_str(), nullptr); std::isfinite(f)) {
      force_sum_ += f;
      ++force_count_;
    }
    state_ = std::string(fields[columns_.state]);
    // a fault counted when the latched cause changes to one
    const std::string fault(fields[columns_.fault]);
    if (fault != fault_ && fault != "none") {
      ++faults_;
      fault_at_ = t_;
      last_fault_ = fault;
    }
    fault_ = fault;
    have_cycle_ = true;
  }

  // the line, padded over a longer previous one
  void print() {
    if (force_count_ > 0) force_ = force_sum_ / static_cast<double>(force_count_);
    force_sum_ = 0.0;
    force_count_ = 0;
    const std::string faults = faults_ == 0
                                   ? "faults 0"
                                   : fmt::format("faults {} (last {} at {:.2f} s)", faults_, last_fault_, fault_at_);
    const std::string line = fmt::format("f {:6.3f} N (f_d {:.3f} N)  {}  {}  cycles {}  {:.1f} s left", force_,
                                         f_desired_, state_, faults, cycles_, std::max(0.0, duration_ - t_));
    const std::size_t pad = width_ > line.size() ? width_ - line.size() : 0;
    std::fprintf(out_, "\r%s%*s", line.c_str(), static_cast<int>(pad), "");
    std::fflush(out_);
    width_ = std::max(width_, line.size());
  }

  // the trace's column numbers this line reads
  struct Columns {
    std::size_t cycle{0}, t{1}, f_desired{2}, f_measured{4}, state{13}, fault{14};
  };

  std::filesystem::path trace_;
  double duration_;
  std::FILE* out_;
  std::string pending_;  // a line not yet whole
  Columns columns_{};
  bool have_header_{false};
  bool have_cycle_{false};
  std::uint64_t cycles_{0};
  double t_{0.0};
  double f_desired_{0.0};
  double force_{std::nan("")};
  double force_sum_{0.0};
  std::uint64_t force_count_{0};
  std::string state_;
  std::string fault_{"none"};
  std::string last_fault_;
  double fault_at_{0.0};
  std::uint64_t faults_{0};
  std::size_t width_{0};  // the longest line shown
  std::jthread thread_;   // last: it starts once every member above is ready
};

int run_run(const std::string& path, const std::vector<sim::Override>& overrides, bool status) {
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
  // the status line on a terminal only, beside the loop, cleared before the statistics are printed
  std::optional<StatusLine> line;
  if (status && ::isatty(STDOUT_FILENO) == 1) line.emplace(trace_path, c.duration, stdout);
  const runtime::RunResult result = runner.run();
  line.reset();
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
  auto no_status = std::make_shared<bool>(false);
  cmd->add_flag("--no-status", *no_status,
                "No status line on a terminal (force, state, faults, cycles, time left; never when stdout is not "
                "a terminal)");
  cmd->footer(
      "Writes OUTPUT/trace.csv (every cycle) and OUTPUT/stats.json (timing and packet counts), holding\n"
      "OUTPUT/run.lock: a second run into the same directory is refused. On a terminal (stdout), a status\n"
      "line about 4.5 times a second, cleared at the end: the measured force (its mean since the last) against\n"
      "f_d, the supervisor's state, its faults, the cycles and the time left; --no-status: none.\n"
      "SIGINT or SIGTERM retracts, then stops. Exit code 2 when the safety supervisor latched a fault,\n"
      "128 + the signal when interrupted, 1 on an error (a file that could not be written included).");
  return [path, sets, set_files, no_status] { return run_run(*path, parse_overrides(*sets, *set_files), !*no_status); };
}

Command add_sim_server(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("sim-server",
                                     "Serve the scenario's plant (1-D or the Panda arm) as a UDP sensor and robot");
  cmd->add_option("config", *path, "Runtime YAML config (the same file `run` reads)")->required();
  return [path] { return run_sim_server(*path); };
}

}  // namespace grindforce::cli
