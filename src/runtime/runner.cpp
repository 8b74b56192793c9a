#include "grindforce/runtime/runner.hpp"

#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <exception>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "grindforce/runtime/realtime.hpp"

namespace grindforce::runtime {
namespace {

// set by SIGINT / SIGTERM while a runner with StopOn::signals lives; the loop reads it
std::atomic<bool> g_signal_stop{false};
// the signal that set it
volatile std::sig_atomic_t g_signal = 0;
// a runner catches the signals: there is one flag, so one runner at a time
std::atomic<bool> g_signals_owned{false};

static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler sets an atomic<bool>");

// the handler only sets the flag and the signal
extern "C" void on_stop_signal(int signal) {
  g_signal = signal;
  g_signal_stop.store(true);
}

}  // namespace

std::string_view to_string(RunOutcome outcome) noexcept {
  switch (outcome) {
    case RunOutcome::completed: return "completed";
    case RunOutcome::interrupted: return "interrupted";
    case RunOutcome::stopped_at_startup: return "stopped-at-startup";
    case RunOutcome::startup_failed: return "startup-failed";
  }
  return "unknown";
}

CellRunner::CellRunner(const RuntimeConfig& config, const RuntimeParams& params, RunOptions options, CellLinks links)
    : config_(config), options_(std::move(options)) {
  // the options agree with each other before anything is bound
  if (options_.stop_on == StopOn::signals && options_.stop_flag != nullptr)
    throw std::invalid_argument(
        "RunOptions.stop_flag: set with stop_on = signals; the signal handler's flag is the one the loop reads "
        "(allowed: a stop_flag with stop_on = flag, or none with stop_on = signals)");
  // the loop, on the integrator's links or on those the config names
  if (!links.sensor) links.sensor = make_sensor_link(config_.sensor);
  if (!links.robot) links.robot = make_robot_link(config_.robot, params.x_start);
  loop_ = std::make_unique<RuntimeLoop>(config_, params, std::move(links.sensor), std::move(links.robot),
                                        std::move(links.pose));
  // the trace and its writer thread, pinned when asked
  loop_->set_motion_source(options_.motion);
  if (!options_.trace_path.empty()) {
    writer_ = std::make_unique<TraceWriter>(options_.trace_path, options_.phase_names);
    if (const std::string failed = pin_to_cpu(config_.writer_cpu, writer_->native_handle()); !failed.empty())
      warn(fmt::format("realtime.writer_cpu: {}; continuing unpinned", failed));
    loop_->set_writer(writer_.get());
  }
  // SIGINT and SIGTERM set the runner's flag, when asked for, and only then
  if (options_.stop_on == StopOn::signals) {
    if (g_signals_owned.exchange(true))
      throw std::logic_error("RunOptions.stop_on = signals: another CellRunner catches SIGINT and SIGTERM already");
    g_signal_stop.store(false);
    g_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
    signals_installed_ = true;
  }
}

CellRunner::~CellRunner() {
  // the trace first (its thread ends), then the handlers the runner replaced
  if (writer_) writer_->close();
  if (signals_installed_) {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
    g_signals_owned.store(false);
  }
}

void CellRunner::warn(std::string text) {
  if (options_.on_warning) options_.on_warning(text);
  warnings_.push_back(std::move(text));
}

RunResult CellRunner::run() {
  if (ran_) throw std::logic_error("CellRunner::run: called a second time; a runner runs its cell once");
  ran_ = true;
  const std::atomic<bool>* stop = options_.stop_on == StopOn::signals ? &g_signal_stop : options_.stop_flag;
  RunResult result;
  // the loop's thread: pinned, real-time when permitted, the start-up wait, then the loop; what goes
  // wrong on it is a status, never an exception out of run()
  const auto body = [&] {
    try {
      if (const std::string failed = pin_to_cpu(config_.cpu); !failed.empty())
        warn(fmt::format("realtime.cpu: {}; continuing unpinned", failed));
      if (config_.realtime) {
        const RealtimeResult granted = enable_realtime(config_.priority);
        result.stats.realtime_scheduling = granted.scheduling;
        result.stats.memory_locked = granted.memory_locked;
        if (!granted.warning.empty()) {
          if (config_.require_realtime) {
            result.outcome = RunOutcome::startup_failed;
            result.failure = "real-time required but " + granted.warning;
            return;
          }
          warn(granted.warning + "continuing without");
        }
      }
      const std::string missing = loop_->wait_for_hardware(stop);
      if (stop != nullptr && stop->load()) {
        result.outcome = RunOutcome::stopped_at_startup;
        return;
      }
      if (!missing.empty()) {
        result.outcome = RunOutcome::startup_failed;
        result.failure = missing;
        return;
      }
      const RunStats granted = result.stats;
      result.stats = loop_->run(stop);
      result.stats.realtime_scheduling = granted.realtime_scheduling;
      result.stats.memory_locked = granted.memory_locked;
      result.outcome = result.stats.interrupted ? RunOutcome::interrupted : RunOutcome::completed;
    } catch (const std::exception& e) {
      result.outcome = RunOutcome::startup_failed;
      result.failure = e.what();
    } catch (...) {
      result.outcome = RunOutcome::startup_failed;
      result.failure = "the loop's thread ended on an unknown exception";
    }
  };
  try {
    std::thread rt(body);
    rt.join();
  } catch (const std::system_error& e) {
    result.outcome = RunOutcome::startup_failed;
    result.failure = fmt::format("cannot start the loop's thread: {}", e.what());
  }
  // the trace whole, and what it lacks when the loop ran
  if (writer_) {
    writer_->close();
    if (result.outcome == RunOutcome::completed || result.outcome == RunOutcome::interrupted) {
      result.stats.log_overflows = writer_->overflows();
      result.stats.log_error = writer_->error();
    }
  }
  // which signal stopped it, and every warning
  if (options_.stop_on == StopOn::signals && result.stopped()) result.signal = static_cast<int>(g_signal);
  result.warnings = warnings_;
  return result;
}

RunResult run_cell(const RuntimeConfig& config, const RuntimeParams& params, RunOptions options, CellLinks links) {
  // a runner for one run
  CellRunner runner(config, params, std::move(options), std::move(links));
  return runner.run();
}

}  // namespace grindforce::runtime
