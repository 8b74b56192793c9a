// the whole system on loopback: the runtime against the sim-server in a thread, over each
// protocol pair, compared with the offline simulation of the same scenario
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/io/calibration_io.hpp"
#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/peer.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

// one run's cycles as the trace writer logged them
struct RunTrace {
  std::vector<double> f_measured;  // [N]
  std::vector<double> f_contact;   // [N]
};

// the columns of the runtime's trace.csv that these tests compare (an empty f_contact, which a
// robot that does not know it leaves, is NaN)
RunTrace read_trace(const std::filesystem::path& path) {
  RunTrace r;
  const auto lines = test::lines_of(test::read_text(path));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    // cycle,t,f_desired,f_reference,f_measured,f_contact,...
    std::size_t at = 0;
    for (int comma = 0; comma < 4; ++comma) at = lines[i].find(',', at) + 1;
    const std::size_t next = lines[i].find(',', at);
    r.f_measured.push_back(std::strtod(lines[i].c_str() + at, nullptr));
    r.f_contact.push_back(lines[i][next + 1] == ',' ? NAN : std::strtod(lines[i].c_str() + next + 1, nullptr));
  }
  return r;
}

// the runtime and the sim-server on fresh loopback ports, the server in a thread
struct System {
  RuntimeConfig config;
  sim::Scenario scenario;
  std::unique_ptr<simserver::SimServer> server;
  std::unique_ptr<RuntimeLoop> loop;
  test::TempDir dir{"gf-system-"};

  // binds the four sockets, then builds both ends from `c` and the scenario
  System(RuntimeConfig c, sim::Scenario s) : config(std::move(c)), scenario(std::move(s)) {
    config.realtime = false;
    config.startup_timeout = 20.0;
    // a test process has no real-time scheduling: a stall of the VM of tens of ms (16 ms seen
    // here) must not end a tracking test, by a timeout or by missed deadlines; the timeouts
    // themselves are tested cycle by cycle, the deadline budget in the supervisor's tests
    test::tolerate_stalls(config);
    config.server.idle_timeout = 0.5;
    config.server.max_duration = 120.0;
    UdpSocket sensor(Endpoint{"127.0.0.1", 0}), robot(Endpoint{"127.0.0.1", 0});
    UdpSocket sim_sensor(Endpoint{"127.0.0.1", 0}), sim_robot(Endpoint{"127.0.0.1", 0});
    config.sensor.local = {"127.0.0.1", sensor.local_port()};
    config.robot.local = {"127.0.0.1", robot.local_port()};
    config.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
    config.robot.remote = {"127.0.0.1", sim_robot.local_port()};
    server = std::make_unique<simserver::SimServer>(config, scenario,
                                                    simserver::make_sim_plant(scenario, config.server.calibration_out),
                                                    std::move(sim_sensor), std::move(sim_robot));
    std::unique_ptr<PoseReference> pose;
    if (config.robot.command == CommandMode::pose) pose = simserver::make_pose_reference(scenario);
    loop = std::make_unique<RuntimeLoop>(config, simserver::runtime_params(scenario, config.controller),
                                         make_sensor_link(config.sensor, std::move(sensor)),
                                         make_robot_link(config.robot, scenario.x_start(), std::move(robot)),
                                         std::move(pose));
  }
  // runs the whole duration with the log in the temporary directory
  RunStats run() {
    TraceWriter writer((dir.path() / "trace.csv").string());
    loop->set_writer(&writer);
    std::atomic<bool> stop{false};
    std::thread plant([&] { server->run(&stop); });
    const std::string missing = loop->wait_for_hardware();
    RunStats s;
    const auto start = std::chrono::steady_clock::now();
    if (missing.empty()) s = loop->run();
    run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stop.store(true);
    plant.join();
    writer.close();
    loop->set_writer(nullptr);
    EXPECT_EQ(missing, "");
    std::printf("%s", stats_text(s).c_str());
    return s;
  }
  double run_seconds{0.0};  //!< the last run's wall time [s] (longer than its duration when cycles stalled)
  // the run's log
  RunTrace trace() const { return read_trace(dir.path() / "trace.csv"); }
};

// the offline simulation of one controller
sim::Trace offline(const sim::Scenario& s, const std::string& controller) {
  sim::Simulation sim(s, *s.find_controller(controller));
  sim::Trace t;
  sim.run(t);
  return t;
}

// the lag [samples] in 0..max_lag that best aligns `run` with `reference` (least RMS difference),
// and that RMS [N]
std::pair<std::size_t, double> best_lag(const std::vector<double>& run, const std::vector<double>& reference,
                                        std::size_t max_lag) {
  std::pair<std::size_t, double> best{0, INFINITY};
  for (std::size_t lag = 0; lag <= max_lag; ++lag) {
    double sum = 0.0;
    const std::size_t n = std::min(run.size() - lag, reference.size());
    for (std::size_t k = 0; k < n; ++k) sum += std::pow(run[k + lag] - reference[k], 2);
    const double rms = std::sqrt(sum / static_cast<double>(n));
    if (rms < best.second) best = {lag, rms};
  }
  return best;
}

// 10 s of paper-6.1-flat with DPAVIC against the sim-server reproduces the offline force trace.
// The network puts the loops' two cycles between a sample and the command it causes (the wrench
// waits up to a cycle for the controller's poll, the command up to a cycle for the server's), so
// the run's contact force is the offline one delayed by that lag; this compares them aligned by
// the best lag in 0..5 samples: the lag is 0..3 samples (the two loops' relative phase; measured 0
// and 1 on this machine); after the
// first contact (t > 0.3 s) the aligned traces differ by 0.02 N RMS at most, and each sample, taken
// at the run's lag +-1 (a sample's lag varies with the phase drift and a late cycle: the transient's
// steepest slope, ~30 N/s at 1 kHz, is 0.03 N per sample of lag), by at most 0.5 N (a late cycle's
// held command, see below; idle runs here stay under 0.1 N); the steady mean (last 3 s) within 0.01 N.
TEST(System, TenSecondsMatchOfflineTrace) {
  RuntimeConfig c;
  c.duration = 10.0;
  System sys(c, sim::load_scenario("paper-6.1-flat"));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_EQ(s.cycles, 10000u);
  const RunTrace run = sys.trace();
  ASSERT_EQ(run.f_contact.size(), 10000u);
  const sim::Trace ref = offline(sys.scenario, "dpavic");
  const auto [lag, rms] = best_lag(run.f_contact, ref.f_contact, 5);
  EXPECT_LE(lag, 3u);
  double worst = 0.0, sum_sq = 0.0, run_mean = 0.0, ref_mean = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 300; k + lag + 1 < run.f_contact.size(); ++k) {
    const double d = run.f_contact[k + lag] - ref.f_contact[k];
    // a sample's own lag may differ from the run's by one (phase drift, a late cycle)
    double nearest = std::abs(d);
    for (const std::size_t l : {lag - std::min<std::size_t>(lag, 1), lag + 1})
      nearest = std::min(nearest, std::abs(run.f_contact[k + l] - ref.f_contact[k]));
    worst = std::max(worst, nearest);
    sum_sq += d * d;
    ++n;
  }
  for (std::size_t k = 7000; k < 10000 - lag; ++k) {
    run_mean += run.f_contact[k + lag];
    ref_mean += ref.f_contact[k];
  }
  const double steady = static_cast<double>(3000 - lag);
  std::printf("lag %zu samples, worst %.4f N, RMS %.4f N, steady means %.4f / %.4f N\n", lag, worst,
              std::sqrt(sum_sq / static_cast<double>(n)), run_mean / steady, ref_mean / steady);
  // a cycle late by milliseconds (no real-time priority on a shared 2-core VM: periods up to 6 ms
  // were seen) holds a command and really moves the plant off the offline path for a moment, so a
  // single sample may differ by more than a lag explains; the RMS bound below holds the whole trace
  EXPECT_LE(worst, 0.5);
  EXPECT_LE(std::sqrt(sum_sq / static_cast<double>(n)), 0.02);
  EXPECT_NEAR(run_mean / steady, ref_mean / steady, 0.01);
  EXPECT_LT(rms, 0.05);
}

// the real hardware protocols end to end: ATI RDT for the sensor, KUKA RSI (4 ms) for the robot;
// the force reaches 5 N and every robot message of the run is answered in time
TEST(System, AtiRdtAndKukaRsiReachDesiredForce) {
  RuntimeConfig c;
  c.duration = 3.0;
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.robot.protocol = RobotProtocol::kuka_rsi;
  // the fitted 2.4 mm approach reaches |d dx/dt| = 0.068 m/s offline; a cycle a loaded machine runs
  // late doubles one sample's step, so the limit leaves that margin (this test is about the protocols)
  c.safety.displacement_rate_limit = 0.2;
  System sys(c, sim::load_scenario("paper-6.1-flat"));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none) << stats_text(s);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.1) << stats_text(s);
  // a message every 4 ms of the run's 3 s, and of whatever longer a loaded machine's stalled cycles
  // made its wall time
  const double received = static_cast<double>(s.robot_packets.received);
  EXPECT_GE(received, 750.0 - 30.0);
  EXPECT_LE(received, sys.run_seconds / 0.004 + 30.0) << sys.run_seconds << " s";
  EXPECT_EQ(s.sensor_packets.malformed + s.robot_packets.malformed, 0u);
  // late answers at start-up, and the odd one when a loaded machine delays a cycle: at most 1 % of the
  // robot's messages, and those that came during stalls beyond the 3 s (it stops after 10 late in a
  // row, checked below)
  const std::uint64_t beyond = s.robot_packets.received > 750 ? s.robot_packets.received - 750 : 0;
  EXPECT_LE(kuka_rsi_diagnostics(sys.server->robot()).late, s.robot_packets.received / 100 + beyond);
  EXPECT_FALSE(kuka_rsi_diagnostics(sys.server->robot()).stopped);
  const RunTrace run = sys.trace();
  ASSERT_EQ(run.f_measured.size(), 3000u);
  EXPECT_TRUE(std::isnan(run.f_contact.back()));  // RSI does not report the contact force
  // the controller gone, the robot counts its messages late and stops after 10 in a row: within
  // 11 of its 4 ms ticks (fewer when its last messages went unanswered already), not before one
  const std::uint64_t late = kuka_rsi_diagnostics(sys.server->robot()).late;
  int cycles = 0;
  while (!kuka_rsi_diagnostics(sys.server->robot()).stopped && cycles < 100) {
    sys.server->cycle(monotonic_ns());
    ++cycles;
  }
  EXPECT_TRUE(kuka_rsi_diagnostics(sys.server->robot()).stopped);
  EXPECT_LE(cycles, 44);  // the first tick within 4 cycles, then 10 more
  EXPECT_GE(kuka_rsi_diagnostics(sys.server->robot()).late - late, 1u);
  EXPECT_LE(kuka_rsi_diagnostics(sys.server->robot()).late - late, 10u);
  // stopped, it sends no more and applies no answer
  const std::uint64_t applied = sys.server->commands();
  for (int k = 0; k < 20; ++k) sys.server->cycle(monotonic_ns());
  EXPECT_EQ(sys.server->commands(), applied);
}

// the tool's weight in the loop: paper-6.3-curvature with the 8.542 N tool tilting along the arc;
// the runtime compensates with a calibration identified from 10 noisy synthetic poses, the contact
// force holds 5 N within 0.1 N on average over the last second; without it the weight pulls the
// force 1 N or more away
TEST(System, GravityCompensationInTheLoop) {
  sim::Scenario s = sim::load_scenario("paper-6.3-curvature");
  s.sensor.gravity.enabled = true;
  s.duration = 4.0;
  test::TempDir dir("gf-system-calib-");
  RandomEngine rng(3);
  const auto poses = synthesize_poses(GravityParams::paper(), suggest_poses(10, 60.0), 0.05, 0.002, rng);
  test::write_bytes(dir.path() / "calib.yaml", io::calibration_yaml(identify_gravity(poses)));
  const auto last_second_error = [&](const std::string& calibration) {
    RuntimeConfig c;
    c.duration = 4.0;
    c.calibration = calibration;
    // the fitted 8.1 mm approach reaches |d dx/dt| = 0.074 m/s offline, and a cycle a loaded machine
    // runs late doubles one sample's step: the limit leaves that margin (this test is about the weight)
    c.safety.displacement_rate_limit = 0.2;
    System sys(c, s);
    const RunStats stats = sys.run();
    const RunTrace run = sys.trace();
    double sum = 0.0;
    for (std::size_t k = run.f_contact.size() - 1000; k < run.f_contact.size(); ++k) sum += run.f_contact[k];
    return std::pair{stats.fault, sum / 1000.0 - 5.0};
  };
  const auto [fault, error] = last_second_error((dir.path() / "calib.yaml").string());
  std::printf("compensated: mean contact force error over the last second %.4f N\n", error);
  EXPECT_EQ(fault, FaultCause::none);
  EXPECT_LT(std::abs(error), 0.1);
  // uncompensated, the weight drives the controller into a control fault or far off the force
  const auto [raw_fault, raw_error] = last_second_error("");
  const bool control_fault = raw_fault == FaultCause::displacement_rate_limit ||
                             raw_fault == FaultCause::displacement_limit || raw_fault == FaultCause::force_limit;
  EXPECT_TRUE(control_fault || (raw_fault == FaultCause::none && std::abs(raw_error) > 1.0))
      << to_string(raw_fault) << " " << raw_error;
}

// the Panda arm in MuJoCo behind the sim-server, commanded by full TCP poses on the path, the
// tool's weight removed with the calibration the sim-server ran on the arm (written at start-up,
// read by the runtime): 3 s of panda-6.1-flat with DPAVIC reach 5 N, the true contact force over
// the last 0.5 s within 0.1 N of it on average; the rate limits are the arm config's (the
// approach peaks at 0.08 m/s offline)
TEST(System, PandaBehindTheSimServerWithPosesAndCompensation) {
  if (!sim::panda_available()) GTEST_SKIP() << "built without MuJoCo";
  test::TempDir dir("gf-system-panda-");
  RuntimeConfig c;
  c.duration = 3.0;
  c.robot.command = CommandMode::pose;
  c.server.calibration_out = (dir.path() / "calib.yaml").string();
  c.calibration = c.server.calibration_out;
  c.safety.displacement_rate_limit = 0.2;
  c.safety.command_rate_limit = 0.2;
  System sys(c, sim::load_scenario("panda-6.1-flat"));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none) << stats_text(s);
  const RunTrace run = sys.trace();
  ASSERT_EQ(run.f_contact.size(), 3000u);
  double mean = 0.0;
  for (std::size_t k = 2500; k < 3000; ++k) mean += run.f_contact[k] / 500.0;
  std::printf("panda over UDP: mean contact force over the last 0.5 s %.4f N\n", mean);
  EXPECT_NEAR(mean, 5.0, 0.1);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.1);
}

}  // namespace
}  // namespace grindforce::runtime
