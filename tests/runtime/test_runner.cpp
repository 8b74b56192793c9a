// the runner (runtime/runner.hpp) against the sim-server in a thread, on ephemeral loopback ports:
// a run to the end, a stop flag mid-run, a stop at start-up, a start-up failure, the signal option
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "grindforce/runtime/runner.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

// paper-6.1-flat's cell on four fresh loopback ports: the controller's sockets as CellLinks, the
// simulated hardware on its own (started by serve())
struct Cell {
  RuntimeConfig config;
  sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  RuntimeParams params;
  UdpSocket sensor{Endpoint{"127.0.0.1", 0}};
  UdpSocket robot{Endpoint{"127.0.0.1", 0}};
  std::unique_ptr<simserver::SimServer> server;
  std::atomic<bool> server_stop{false};
  std::thread plant;
  test::TempDir dir{"gf-runner-"};

  // the config on those ports, with a test process's margins (no real-time scheduling: a stall of
  // the machine of tens of ms must not fault the run, by a timeout or by missed deadlines);
  // `with_server`: bind the hardware's sockets
  explicit Cell(double duration, bool with_server = true) {
    config.duration = duration;
    config.realtime = false;
    config.startup_timeout = 20.0;
    test::tolerate_stalls(config);
    config.server.idle_timeout = 0.5;
    config.server.max_duration = 120.0;
    UdpSocket sim_sensor(Endpoint{"127.0.0.1", 0}), sim_robot(Endpoint{"127.0.0.1", 0});
    config.sensor.local = {"127.0.0.1", sensor.local_port()};
    config.robot.local = {"127.0.0.1", robot.local_port()};
    config.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
    config.robot.remote = {"127.0.0.1", sim_robot.local_port()};
    params = simserver::runtime_params(scenario, config.controller);
    if (with_server)
      server = std::make_unique<simserver::SimServer>(config, scenario, simserver::make_sim_plant(scenario),
                                                      std::move(sim_sensor), std::move(sim_robot));
  }
  // the controller's links on its two sockets (taken: once)
  CellLinks links() {
    CellLinks l;
    l.sensor = make_sensor_link(config.sensor, std::move(sensor));
    l.robot = make_robot_link(config.robot, params.x_start, std::move(robot));
    return l;
  }
  // the simulated hardware in a thread
  void serve() {
    plant = std::thread([this] { server->run(&server_stop); });
  }
  // ends it
  ~Cell() {
    server_stop.store(true);
    if (plant.joinable()) plant.join();
  }
};

// a run to the end: completed, every cycle run and logged, no fault, the force near f_d = 5 N, and the
// trace's overflows and write error (none) in the statistics
TEST(Runner, RunsToTheEnd) {
  Cell cell(2.0);
  cell.serve();
  RunOptions options;
  options.trace_path = (cell.dir.path() / "trace.csv").string();
  const RunResult r = run_cell(cell.config, cell.params, std::move(options), cell.links());
  EXPECT_EQ(r.outcome, RunOutcome::completed) << r.failure;
  EXPECT_FALSE(r.stopped());
  EXPECT_EQ(r.failure, "");
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.stats.cycles, 2000u);
  EXPECT_EQ(r.stats.fault, FaultCause::none) << stats_text(r.stats);
  EXPECT_FALSE(r.stats.interrupted);
  EXPECT_NEAR(r.stats.f_measured_final_mean, 5.0, 0.1) << stats_text(r.stats);
  EXPECT_EQ(r.stats.log_error, "");
  EXPECT_EQ(r.stats.log_overflows, 0u);
  // the header and one line a cycle, closed by the time run() returns
  EXPECT_EQ(test::lines_of(test::read_text(cell.dir.path() / "trace.csv")).size(), 2001u);
}

// a stop flag set mid-run (1 s into a 10 s run) retracts, as after a fault, and reports interrupted:
// the supervisor ends in retract with the cause `interrupted`, long before the duration
TEST(Runner, StopFlagMidRunRetractsAndReportsInterrupted) {
  Cell cell(10.0);
  cell.serve();
  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop_flag = &stop;
  CellRunner runner(cell.config, cell.params, std::move(options), cell.links());
  std::thread operator_thread([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    stop.store(true);
  });
  const RunResult r = runner.run();
  operator_thread.join();
  EXPECT_EQ(r.outcome, RunOutcome::interrupted) << r.failure;
  EXPECT_TRUE(r.stopped());
  EXPECT_TRUE(r.stats.interrupted);
  EXPECT_EQ(r.stats.fault, FaultCause::interrupted);
  EXPECT_EQ(r.stats.final_state, SafetyState::retract);
  EXPECT_TRUE(runner.loop().supervisor().retracted());
  EXPECT_GT(r.stats.cycles, 500u);
  EXPECT_LT(r.stats.cycles, 9000u);
  // a stop flag is not a signal
  EXPECT_EQ(r.signal, 0);
}

// a flag set before the hardware answers stops the start-up at once (not after its 20 s timeout),
// with nothing commanded: stopped_at_startup, no cycle run
TEST(Runner, StopFlagDuringStartupStopsAtOnce) {
  Cell cell(2.0, false);
  std::atomic<bool> stop{true};
  RunOptions options;
  options.stop_flag = &stop;
  const auto started = std::chrono::steady_clock::now();
  const RunResult r = run_cell(cell.config, cell.params, std::move(options), cell.links());
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(2));
  EXPECT_EQ(r.outcome, RunOutcome::stopped_at_startup);
  EXPECT_TRUE(r.stopped());
  EXPECT_EQ(r.stats.cycles, 0u);
}

// no hardware: the start-up times out and says what is missing, as a result (no exception, no crash)
TEST(Runner, StartupFailureIsAResultNotACrash) {
  Cell cell(2.0, false);
  cell.config.startup_timeout = 0.3;
  RunOptions options;
  options.trace_path = (cell.dir.path() / "trace.csv").string();
  RunResult r;
  EXPECT_NO_THROW(r = run_cell(cell.config, cell.params, std::move(options), cell.links()));
  EXPECT_EQ(r.outcome, RunOutcome::startup_failed);
  EXPECT_FALSE(r.stopped());
  EXPECT_TRUE(test::has_all(r.failure, {"datagrams arrived"})) << r.failure;
  EXPECT_EQ(r.stats.cycles, 0u);
  // the trace holds its header alone
  EXPECT_EQ(test::lines_of(test::read_text(cell.dir.path() / "trace.csv")).size(), 1u);
}

// a runner touches no signal unless asked: with StopOn::flag SIGINT's disposition stays as it was
TEST(Runner, LeavesSignalsAloneUnlessAsked) {
  Cell cell(2.0, false);
  struct sigaction before {};
  sigaction(SIGINT, nullptr, &before);
  CellRunner runner(cell.config, cell.params, RunOptions{}, cell.links());
  struct sigaction during {};
  sigaction(SIGINT, nullptr, &during);
  EXPECT_EQ(during.sa_handler, before.sa_handler);
}

// StopOn::signals: SIGTERM stops the run and is reported; the handlers are the runner's while it
// lives (a second such runner is refused) and the previous ones again after it
TEST(Runner, SignalOptionCatchesSigtermAndRestoresTheHandler) {
  struct sigaction before {};
  sigaction(SIGTERM, nullptr, &before);
  {
    Cell cell(2.0, false);
    RunOptions options;
    options.stop_on = StopOn::signals;
    CellRunner runner(cell.config, cell.params, std::move(options), cell.links());
    struct sigaction during {};
    sigaction(SIGTERM, nullptr, &during);
    EXPECT_NE(during.sa_handler, before.sa_handler);
    Cell other(2.0, false);
    RunOptions again;
    again.stop_on = StopOn::signals;
    EXPECT_THROW(CellRunner(other.config, other.params, std::move(again), other.links()), std::logic_error);
    // the signal lands before the start-up: it ends at once
    std::raise(SIGTERM);
    const RunResult r = runner.run();
    EXPECT_EQ(r.outcome, RunOutcome::stopped_at_startup);
    EXPECT_EQ(r.signal, SIGTERM);
  }
  struct sigaction after {};
  sigaction(SIGTERM, nullptr, &after);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
}

// a stop flag with StopOn::signals contradicts itself: refused at setup, naming the option
TEST(Runner, StopFlagWithSignalsIsRefused) {
  Cell cell(2.0, false);
  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop_on = StopOn::signals;
  options.stop_flag = &stop;
  try {
    CellRunner runner(cell.config, cell.params, std::move(options), cell.links());
    FAIL() << "a stop flag with stop_on = signals was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(test::has_all(e.what(), {"RunOptions.stop_flag", "stop_on = signals"})) << e.what();
  }
}

// a thread that cannot be pinned is a warning, passed to the callback and returned, never printed
TEST(Runner, UnpinnableWriterIsAWarning) {
  Cell cell(2.0, false);
  cell.config.writer_cpu = 1000;
  cell.config.startup_timeout = 0.05;
  std::vector<std::string> heard;
  RunOptions options;
  options.trace_path = (cell.dir.path() / "trace.csv").string();
  options.on_warning = [&](const std::string& w) { heard.push_back(w); };
  testing::internal::CaptureStderr();
  const RunResult r = run_cell(cell.config, cell.params, std::move(options), cell.links());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_TRUE(test::has_all(heard[0], {"realtime.writer_cpu", "CPU 1000", "continuing unpinned"})) << heard[0];
  EXPECT_EQ(r.warnings, heard);
}

// run() runs its cell once
TEST(Runner, SecondRunIsRefused) {
  Cell cell(2.0, false);
  cell.config.startup_timeout = 0.05;
  CellRunner runner(cell.config, cell.params, RunOptions{}, cell.links());
  EXPECT_EQ(runner.run().outcome, RunOutcome::startup_failed);
  EXPECT_THROW(runner.run(), std::logic_error);
}

}  // namespace
}  // namespace grindforce::runtime
