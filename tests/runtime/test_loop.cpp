// the runtime loop over loopback UDP, cycle by cycle against a scripted server (faults injected)
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

using Bench = test::RuntimeRig;

// a healthy exchange: record `sequence` at 0 N, then a cycle
void healthy(Bench& b, std::uint32_t sequence) {
  b.send_force(sequence, 0.0);
  b.cycle();
}

// healthy records are all used; the loop answers each cycle with a command the server decodes
TEST(RuntimeLoop, HealthyExchange) {
  Bench b(test::cycle_config());
  for (std::uint32_t k = 0; k < 30; ++k) healthy(b, k);
  EXPECT_EQ(b.loop->stats().sensor_packets.received, 30u);
  EXPECT_EQ(b.loop->stats().sensor_packets.lost, 0u);
  EXPECT_EQ(b.loop->stats().stale_cycles, 0u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  test::settle();
  std::array<std::uint8_t, 256> buffer{};
  sockaddr_in from{};
  int commands = 0;
  std::uint32_t expected = 0;
  for (long n; (n = b.hardware.receive(buffer, from)) >= 0;) {
    CommandPacket c;
    ASSERT_EQ(decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), c), DecodeResult::ok);
    EXPECT_EQ(c.sequence, expected++);
    EXPECT_TRUE(std::isfinite(c.x_command));
    ++commands;
  }
  EXPECT_EQ(commands, 30);
}

// the sensor stops: 20 silent cycles are tolerated, the 21st latches sensor_timeout in hold,
// 50 cycles later (hold_ms) the command retracts
TEST(RuntimeLoop, SensorStopsHoldThenRetract) {
  Bench b(test::cycle_config());
  for (std::uint32_t k = 0; k < 10; ++k) healthy(b, k);
  for (int k = 0; k < 20; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 30u);
  for (int k = 0; k < 50; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::retract);
  // data coming back does not clear the latch
  for (std::uint32_t k = 10; k < 20; ++k) healthy(b, k);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
}

// the robot stops answering (the displacement limits opened: the open loop drifts): with states every
// cycle nothing happens; 100 cycles without one are tolerated (robot_timeout_ms), the 101st latches
// robot_timeout in hold
TEST(RuntimeLoop, RobotStopsAnswering) {
  RuntimeConfig c = test::cycle_config();
  c.safety.displacement_limit = 1e3;
  c.safety.displacement_rate_limit = 1e3;
  c.safety.command_rate_limit = 1e3;
  Bench b(c);
  std::array<std::uint8_t, kStateSize> state{};
  for (std::uint32_t k = 0; k < 150; ++k) {
    RobotStatePacket s;
    s.sequence = k;
    s.command_timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
    encode(s, state);
    b.hardware.send_to(state, b.robot_address());
    b.send_force(k, 1.0);
    b.loop->cycle(monotonic_ns());
  }
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  for (std::uint32_t k = 150; k < 250; ++k) {
    b.send_force(k, 1.0);
    b.loop->cycle(monotonic_ns());
  }
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  b.send_force(250, 1.0);
  b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::robot_timeout);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 250u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
}

// a force spike above the 50 N limit retracts on the cycle it arrives
TEST(RuntimeLoop, ForceSpikeRetracts) {
  Bench b(test::cycle_config());
  for (std::uint32_t k = 0; k < 5; ++k) healthy(b, k);
  b.send_force(5, 120.0);
  b.cycle();
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::force_limit);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 5u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::retract);
}

// a nonzero sensor status retracts on its cycle
TEST(RuntimeLoop, SensorStatusRetracts) {
  Bench b(test::cycle_config());
  healthy(b, 0);
  b.send_force(1, 1.0, 7);
  b.cycle();
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_status);
}

// lost, reordered and duplicated records are counted; the newest record wins
TEST(RuntimeLoop, LostReorderedDuplicated) {
  Bench b(test::cycle_config());
  for (std::uint32_t k = 0; k < 3; ++k) healthy(b, k);
  healthy(b, 5);  // 3 and 4 lost
  healthy(b, 4);  // late (reordered)
  healthy(b, 5);  // late (duplicate)
  const LinkCounters& s = b.loop->stats().sensor_packets;
  EXPECT_EQ(s.lost, 2u);
  EXPECT_EQ(s.late, 2u);
  EXPECT_EQ(s.received, 4u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  // a gap beyond the tolerance of 10 holds, then retracts
  healthy(b, 17);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sequence_gap);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
}

// garbage from the server is malformed; anything from another source never reaches the loop (the
// socket is connected to the sensor: the kernel drops it); a NaN on the wire is malformed (then the
// silence it leaves faults the loop)
TEST(RuntimeLoop, GarbageAndForeignAreDropped) {
  Bench b(test::cycle_config());
  healthy(b, 0);
  const std::array<std::uint8_t, 5> junk{1, 2, 3, 4, 5};
  b.hardware.send_to(junk, b.sensor_address());
  std::array<std::uint8_t, 300> big{};
  b.hardware.send_to(big, b.sensor_address());
  UdpSocket stranger(Endpoint{"127.0.0.1", 0});
  WrenchPacket w;
  w.sequence = 1;
  w.wrench[2] = 150.0;
  std::array<std::uint8_t, kWrenchSize> bytes{};
  encode(w, bytes);
  stranger.send_to(bytes, b.sensor_address());
  b.cycle();
  EXPECT_EQ(b.loop->stats().sensor_packets.malformed, 2u);
  EXPECT_EQ(b.loop->stats().sensor_packets.foreign, 0u);
  EXPECT_EQ(b.loop->stats().sensor_packets.received, 1u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  // a NaN force
  w.wrench[2] = std::numeric_limits<double>::quiet_NaN();
  encode(w, bytes);
  b.hardware.send_to(bytes, b.sensor_address());
  b.cycle();
  EXPECT_EQ(b.loop->stats().sensor_packets.malformed, 3u);
  for (int k = 0; k < 25; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
}

// a foreign flood (more datagrams than a poll takes) is dropped by the kernel before it takes room
// in the socket: the sensor's record behind it is used in the same cycle
TEST(RuntimeLoop, ForeignFloodNeverReachesTheLoop) {
  Bench b(test::cycle_config());
  healthy(b, 0);
  UdpSocket stranger(Endpoint{"127.0.0.1", 0});
  WrenchPacket w;
  std::array<std::uint8_t, kWrenchSize> bytes{};
  for (std::uint32_t k = 0; k < 3 * kMaxDatagramsPerPoll; ++k) {
    w.sequence = 100 + k;
    encode(w, bytes);
    stranger.send_to(bytes, b.sensor_address());
  }
  b.send_force(1, 2.0);
  b.cycle();
  EXPECT_EQ(b.loop->stats().stale_cycles, 0u);
  EXPECT_EQ(b.loop->stats().sensor_packets.received, 2u);
  EXPECT_DOUBLE_EQ(b.loop->f_measured(), 2.0);
  EXPECT_EQ(b.loop->stats().sensor_packets.foreign, 0u);
}

// every record of a cycle is checked, not only the newest: a 120 N record followed in the same
// cycle by a normal one retracts; so does an error status behind a good record; a sensor at 4 kHz
// with its spike in the second of four records too
TEST(RuntimeLoop, SameCycleSpikeFaults) {
  {
    Bench b(test::cycle_config());
    for (std::uint32_t k = 0; k < 5; ++k) healthy(b, k);
    b.send_force(5, 120.0);
    b.send_force(6, 1.0);
    b.cycle();
    EXPECT_DOUBLE_EQ(b.loop->f_measured(), 1.0);  // the controller used the newest
    EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::force_limit);
    EXPECT_EQ(b.loop->supervisor().fault_cycle(), 5u);
    EXPECT_EQ(b.loop->supervisor().state(), SafetyState::retract);
  }
  {
    Bench b(test::cycle_config());
    healthy(b, 0);
    b.send_force(1, 1.0, 3);
    b.send_force(2, 1.0);
    b.cycle();
    EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_status);
  }
  {
    Bench b(test::cycle_config());
    std::uint32_t sequence = 0;
    for (int cycle = 0; cycle < 5; ++cycle) {
      for (int k = 0; k < 4; ++k) b.send_force(sequence++, cycle == 4 && k == 1 ? -80.0 : 3.0);
      b.cycle();
    }
    EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::force_limit);
    EXPECT_EQ(b.loop->supervisor().fault_cycle(), 4u);
  }
}

// an operator's stop during the run: the loop retracts (rate-limited) by retract_distance, then
// ends early, interrupted, in retract
TEST(RuntimeLoop, StopRetractsThenEnds) {
  RuntimeConfig c = test::cycle_config();
  c.duration = 3.0;
  Bench b(c);
  healthy(b, 0);
  const double before = b.loop->supervisor().command();
  std::atomic<bool> stop{true};
  const RunStats s = b.loop->run(&stop);
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.fault, FaultCause::interrupted);
  EXPECT_EQ(s.final_state, SafetyState::retract);
  EXPECT_TRUE(b.loop->supervisor().retracted());
  EXPECT_NEAR(b.loop->supervisor().command(), before - c.safety.retract_distance, 1e-12);
  // 10 mm at 20 mm/s: about 500 cycles, well short of the 3000 the duration asks
  EXPECT_GE(s.cycles, 500u);
  EXPECT_LT(s.cycles, 2000u);
}

// a stop while waiting for the hardware ends the wait at once, whatever the startup timeout
TEST(RuntimeLoop, StopDuringStartupEndsTheWait) {
  RuntimeConfig c = test::cycle_config();
  c.startup_timeout = 30.0;
  Bench b(c);
  std::atomic<bool> stop{true};
  const std::int64_t start = monotonic_ns();
  EXPECT_EQ(b.loop->wait_for_hardware(&stop), "interrupted while waiting for the hardware");
  EXPECT_LT(monotonic_ns() - start, 10'000'000'000);
}

// the end-of-run figures count valid samples only: 0.6 s of 5 N, then one 20 N record with an error
// status (the supervisor retracts) and silence; the final mean is 5 N over the valid samples of the
// last 0.5 s (the error record and the stale cycles after it are not samples), and the last valid
// sample's age is the silence's length (about 0.4 s)
TEST(RuntimeLoop, FinalMeanAndAgeAreOfValidSamples) {
  RuntimeConfig c = test::cycle_config();
  c.duration = 1.0;
  c.startup_timeout = 5.0;
  test::tolerate_stalls(c);           // the hardware is a thread: a stall of it is no sensor_timeout here
  c.safety.displacement_limit = 1.0;  // a constant 5 N is no plant: the controller's dx is not the point
  c.safety.displacement_rate_limit = 10.0;
  Bench b(c);
  std::atomic<bool> done{false};
  std::thread hardware([&] {
    const std::int64_t start = monotonic_ns();
    std::uint32_t k = 0;
    for (; monotonic_ns() - start < 600'000'000 && !done.load(); ++k) {
      b.send_force(k, 5.0);
      b.send_position(k, b.loop->x_reference());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    b.send_force(k, 20.0, 1);
    for (; !done.load(); ++k) {
      b.send_position(k, b.loop->x_reference());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const std::string missing = b.loop->wait_for_hardware();
  const RunStats s = missing.empty() ? b.loop->run() : RunStats{};
  done.store(true);
  hardware.join();
  ASSERT_EQ(missing, "");
  EXPECT_EQ(s.fault, FaultCause::sensor_status);
  EXPECT_DOUBLE_EQ(s.f_measured_final_mean, 5.0);
  EXPECT_GT(s.f_measured_final_samples, 0u);
  EXPECT_LT(s.f_measured_final_samples, 500u);
  EXPECT_GT(s.sensor_sample_age_ns, 200'000'000);
  EXPECT_LT(s.sensor_sample_age_ns, 1'000'000'000);
}

// the log holds every cycle up to and past the fault, with its cause
TEST(RuntimeLoop, LogHoldsEveryCycle) {
  test::TempDir dir("gf-loop-");
  const auto path = (dir.path() / "trace.csv").string();
  {
    Bench b(test::cycle_config());
    TraceWriter writer(path);
    b.loop->set_writer(&writer);
    for (std::uint32_t k = 0; k < 40; ++k) healthy(b, k);
    b.send_force(40, 99.0);
    b.cycle();
    b.loop->cycle(monotonic_ns());
    writer.close();
    EXPECT_EQ(writer.overflows(), 0u);
  }
  const auto lines = test::lines_of(test::read_text(path));
  ASSERT_EQ(lines.size(), 43u);
  EXPECT_EQ(lines[0].rfind("cycle,t,f_desired", 0), 0u);
  EXPECT_NE(lines[40].find(",active,none"), std::string::npos) << lines[40];
  EXPECT_EQ(lines[41].rfind("40,", 0), 0u);
  EXPECT_NE(lines[41].find(",retract,force_limit"), std::string::npos) << lines[41];
}

// the scripted robot of the start-up tests: every millisecond a wrench of `force` and the robot's
// state at `x` (moved by nothing), collecting every datagram the loop sends it, until `done`
struct StartupRobot {
  Bench& bench;
  double x;
  double force;
  std::atomic<bool> done{false};
  std::vector<std::vector<std::uint8_t>> sent;
  std::thread thread;
  StartupRobot(Bench& b, double x_robot, double f) : bench(b), x(x_robot), force(f) {
    thread = std::thread([this] {
      for (std::uint32_t k = 0; !done.load(); ++k) {
        bench.send_force(k, force);
        bench.send_position(k, x);
        for (auto& d : test::waiting(bench.hardware, std::chrono::milliseconds(1))) sent.push_back(std::move(d));
      }
    });
  }
  // stops the robot and returns the axis commands it received
  std::vector<double> stop() {
    done.store(true);
    thread.join();
    for (auto& d : bench.received()) sent.push_back(std::move(d));
    return Bench::commands_in(sent);
  }
};

// x_start: 0.5 once reached 1074 N; now the robot is moved to the start only from where it
// reports, never faster than the retract speed: 10 mm behind the start takes at least 0.5 s at
// 20 mm/s, each command within 20 um of the last, the first at the robot's own position
TEST(RuntimeLoop, StartupMoveIsRateLimitedFromTheReportedPosition) {
  RuntimeConfig c = test::cycle_config();
  c.startup_timeout = 10.0;
  Bench b(c);
  const double x_start = b.loop->x_reference();
  StartupRobot robot(b, x_start - 0.01, 0.0);
  const std::int64_t began = monotonic_ns();
  const std::string missing = b.loop->wait_for_hardware();
  const double took_s = static_cast<double>(monotonic_ns() - began) * 1e-9;
  const std::vector<double> commands = robot.stop();
  ASSERT_EQ(missing, "");
  ASSERT_GE(commands.size(), 500u);
  EXPECT_NEAR(commands.front(), x_start - 0.01, 2e-5);
  EXPECT_EQ(commands.back(), x_start);
  double largest = 0.0;
  for (std::size_t i = 1; i < commands.size(); ++i) largest = std::max(largest, std::abs(commands[i] - commands[i - 1]));
  EXPECT_LE(largest, c.safety.retract_speed * 1e-3 + 1e-12);
  EXPECT_GE(took_s, 0.5);
}

// a robot reporting farther from the start than start_move_limit is not moved: refused, naming
// both positions and the limit, and no command was sent
TEST(RuntimeLoop, StartupFarFromTheStartIsRefusedWithoutACommand) {
  RuntimeConfig c = test::cycle_config();
  c.startup_timeout = 5.0;
  Bench b(c);
  StartupRobot robot(b, b.loop->x_reference() - 0.05, 0.0);
  const std::string missing = b.loop->wait_for_hardware();
  const std::vector<double> commands = robot.stop();
  EXPECT_TRUE(
      test::has_all(missing, {"the robot reports x = ", "safety.start_move_limit = 0.02", "nothing was commanded"}))
      << missing;
  EXPECT_TRUE(commands.empty()) << commands.size();
}

// a force above the limit during the start-up move stops it there
TEST(RuntimeLoop, StartupMoveStopsOnForceAboveTheLimit) {
  RuntimeConfig c = test::cycle_config();
  c.startup_timeout = 5.0;
  Bench b(c);
  StartupRobot robot(b, b.loop->x_reference() - 0.005, 60.0);
  const std::string missing = b.loop->wait_for_hardware();
  const std::vector<double> commands = robot.stop();
  EXPECT_TRUE(test::has_all(missing, {"a force of 60 N during the start-up move", "safety.force_limit = 50 N"}))
      << missing;
  for (double x : commands) EXPECT_LE(x, b.loop->x_reference() - 0.005 + 1e-3);
}

// a loop period a general-purpose kernel cannot hold, asked for by a scenario rather than a
// config, is refused where the loop is built
TEST(RuntimeLoop, ScenarioPeriodBelowWhatTheLoopHoldsIsRefused) {
  RuntimeConfig c = test::cycle_config();
  RuntimeParams p = simserver::runtime_params(sim::load_scenario("paper-6.1-flat"), "dpavic");
  p.law.ts = 1e-5;
  try {
    RuntimeLoop loop(c, p, make_sensor_link(c.sensor, UdpSocket(Endpoint{"127.0.0.1", 0})),
                     make_robot_link(c.robot, p.x_start, UdpSocket(Endpoint{"127.0.0.1", 0})));
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(test::has_all(e.what(), {"sample_time", "1e-05", "0.00025"})) << e.what();
  }
}

// the trace records where the robot said it was (x_measured, after x_command), so a run can be
// fitted afterwards: each cycle's value is the newest report's
TEST(RuntimeLoop, TraceRecordsTheMeasuredPosition) {
  test::TempDir dir("gf-loop-");
  const auto path = (dir.path() / "trace.csv").string();
  {
    Bench b(test::cycle_config());
    TraceWriter writer(path);
    b.loop->set_writer(&writer);
    for (std::uint32_t k = 0; k < 20; ++k) {
      b.send_position(k, -0.003 + 1e-5 * k);
      healthy(b, k);
    }
    writer.close();
  }
  const auto lines = test::lines_of(test::read_text(path));
  ASSERT_EQ(lines.size(), 21u);
  EXPECT_EQ(lines[0].rfind("cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,x_measured,dx,", 0),
            0u);
  for (std::size_t k = 0; k < 20; ++k) {
    // the ninth field
    std::size_t at = 0;
    for (int comma = 0; comma < 8; ++comma) at = lines[k + 1].find(',', at) + 1;
    EXPECT_NEAR(std::strtod(lines[k + 1].c_str() + at, nullptr), -0.003 + 1e-5 * static_cast<double>(k), 1e-12)
        << lines[k + 1];
  }
}

// yesterday's zero drifts: with sensor.tare_ms the start measures the sensor's bias in free space
// (0.3 N here) and every reading after has it removed, so the run starts from 0 N; a tare reading
// more than contact_force (the tool on the part) is refused, nothing tared. The tare lasts 300 ms:
// the hardware thread sends a record about every 1.3 ms, and a loaded machine's stalls of it left
// 23 records in 100 ms
TEST(RuntimeLoop, TareAtTheStartRemovesTheBias) {
  RuntimeConfig c = test::cycle_config();
  c.startup_timeout = 5.0;
  c.sensor.tare_ms = 300.0;
  Bench b(c);
  StartupRobot robot(b, b.loop->x_reference(), 0.3);
  const std::string missing = b.loop->wait_for_hardware();
  ASSERT_EQ(missing, "");
  EXPECT_NEAR(b.loop->stats().tare_bias, 0.3, 1e-12);
  EXPECT_GT(b.loop->stats().tare_samples, 50u);
  b.loop->cycle(monotonic_ns());
  robot.stop();
  EXPECT_NEAR(b.loop->f_measured(), 0.0, 1e-12);
  Bench touching(c);
  StartupRobot pressed(touching, touching.loop->x_reference(), 2.0);
  const std::string refused = touching.loop->wait_for_hardware();
  pressed.stop();
  EXPECT_TRUE(test::has_all(refused, {"the tare at x_start", "2.000 N on average", "safety.contact_force = 0.5 N",
                                      "nothing was tared"}))
      << refused;
}

// a corrupted sequence field once pushed the link's sequence millions ahead: every good record
// after it was late, the run blind; a jump ahead of more than kMaxSequenceJump is malformed now
// and the records after it are used
TEST(RuntimeLoop, CorruptedSequenceJumpIsMalformedNotBlinding) {
  Bench b(test::cycle_config());
  for (std::uint32_t k = 0; k < 10; ++k) healthy(b, k);
  b.send_force(10 + 5'000'000, 0.0);
  b.cycle();
  for (std::uint32_t k = 11; k < 20; ++k) healthy(b, k);
  const LinkCounters& c = b.loop->stats().sensor_packets;
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.received, 19u);
  EXPECT_EQ(c.late, 0u);
  EXPECT_EQ(c.lost, 1u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
}

// a scripted source: 1 mm behind the reference from cycle 5, phase 1 from then, done at cycle 20
struct ScriptedMotion final : MotionSource {
  double x_reference{0.0};
  int k{0};
  double last_force{0.0};
  MotionCommand step(double, double f_measured, double) noexcept override {
    last_force = f_measured;
    const int now = k++;
    return {now >= 5 ? x_reference - 0.001 : x_reference, static_cast<std::uint8_t>(now >= 5 ? 1 : 0), now >= 20};
  }
};

// a motion source replaces the force law: its command goes through the supervisor's rate limit
// (1 mm at 0.1 m/s takes 10 cycles; the step of its offset, 1 m/s, is allowed here), its phase is
// logged by name, and it ends the run when done
TEST(RuntimeLoop, MotionSourceReplacesTheLawThroughTheSupervisor) {
  test::TempDir dir("gf-loop-");
  const auto path = (dir.path() / "trace.csv").string();
  RuntimeConfig c = test::cycle_config();
  c.safety.displacement_rate_limit = 10.0;
  Bench b(c);
  ScriptedMotion motion;
  motion.x_reference = b.loop->x_reference();
  b.loop->set_motion_source(&motion);
  std::vector<double> commands;
  {
    TraceWriter writer(path, {"still", "back"});
    b.loop->set_writer(&writer);
    for (std::uint32_t k = 0; k < 21; ++k) {
      b.send_force(k, 0.25);
      b.cycle();
      commands.push_back(b.loop->x_command());
    }
    writer.close();
  }
  EXPECT_TRUE(b.loop->source_done());
  EXPECT_EQ(motion.last_force, 0.25);
  EXPECT_EQ(commands[4], motion.x_reference);
  EXPECT_NEAR(commands[5], motion.x_reference - 1e-4, 1e-12);
  EXPECT_NEAR(commands[14], motion.x_reference - 1e-3, 1e-12);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  const auto lines = test::lines_of(test::read_text(path));
  ASSERT_EQ(lines.size(), 22u);
  EXPECT_NE(lines[0].find(",state,fault,phase"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(",active,none,still"), std::string::npos) << lines[1];
  EXPECT_NE(lines[21].find(",active,none,back"), std::string::npos) << lines[21];
}

}  // namespace
}  // namespace grindforce::runtime
