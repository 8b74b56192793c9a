// Example 5: run a cell from your own program, as `grindforce run` does.
//
// runtime::run_cell owns the loop: its thread (pinned and SCHED_FIFO when the config asks and the
// system permits), the wait for the hardware, the stop and its retract, and the trace. Here the
// hardware is the sim-server's, in the same process on loopback ports the kernel picks; a real cell
// passes no links (the config's endpoints are bound) and no simulator is linked. Exits 0 when the
// run completed without a fault and the force settled within 0.1 N of f_d.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "grindforce/runtime/runner.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"

int main() {
  using namespace grindforce;
  try {
    // the cell: paper-6.1-flat's DPAVIC for 2 s; no real-time rights are assumed, so the silences the
    // supervisor allows, and the deadlines it lets be missed (more than the run's 2000: a real cell
    // keeps the default 50), leave room for a loaded machine's stalls
    const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
    runtime::RuntimeConfig config;
    config.duration = 2.0;
    config.realtime = false;
    config.sensor_timeout_ms = 100.0;
    config.robot_timeout_ms = 200.0;
    config.safety.deadline_miss_budget = 1'000'000;
    const runtime::RuntimeParams params = simserver::runtime_params(scenario, config.controller);
    // four loopback sockets on ports the kernel picks: the controller's two, the hardware's two
    runtime::UdpSocket sensor({"127.0.0.1", 0}), robot({"127.0.0.1", 0});
    runtime::UdpSocket sim_sensor({"127.0.0.1", 0}), sim_robot({"127.0.0.1", 0});
    config.sensor.local = {"127.0.0.1", sensor.local_port()};
    config.robot.local = {"127.0.0.1", robot.local_port()};
    config.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
    config.robot.remote = {"127.0.0.1", sim_robot.local_port()};
    // the simulated sensor and robot in a thread of their own
    simserver::SimServer server(config, scenario, simserver::make_sim_plant(scenario), std::move(sim_sensor),
                                std::move(sim_robot));
    std::atomic<bool> server_stop{false};
    std::thread hardware([&] { server.run(&server_stop); });
    // the run, in one call; Ctrl-C retracts (the handler is installed only because it is asked for)
    runtime::RunOptions options;
    options.stop_on = runtime::StopOn::signals;
    options.on_warning = [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); };
    runtime::CellLinks links;
    links.sensor = runtime::make_sensor_link(config.sensor, std::move(sensor));
    links.robot = runtime::make_robot_link(config.robot, params.x_start, std::move(robot));
    const runtime::RunResult result = runtime::run_cell(config, params, std::move(options), std::move(links));
    server_stop.store(true);
    hardware.join();
    // what happened
    if (result.outcome == runtime::RunOutcome::startup_failed) {
      std::printf("the start-up failed: %s\n", result.failure.c_str());
      return 1;
    }
    std::printf("%s: %s", std::string(runtime::to_string(result.outcome)).c_str(),
                runtime::stats_text(result.stats).c_str());
    const double error = std::abs(result.stats.f_measured_final_mean - params.force.desired);
    std::printf("final force %.3f N, f_d %.3f N\n", result.stats.f_measured_final_mean, params.force.desired);
    const bool settled = result.outcome == runtime::RunOutcome::completed && result.stats.fault == FaultCause::none &&
                         error <= 0.1;
    return settled ? 0 : 1;
  } catch (const std::exception& e) {
    std::printf("%s\n", e.what());
    return 1;
  }
}
