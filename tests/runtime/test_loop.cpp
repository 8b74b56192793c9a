// the runtime loop over loopback UDP: cycle by cycle against a scripted server (faults injected),
// and the whole system against the sim-server in threads
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/sim/simulation.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

// the config of these tests: 1 kHz scenario, no real-time scheduling (a test process must not ask)
RuntimeConfig test_config() {
  RuntimeConfig c;
  c.realtime = false;
  c.duration = 2.0;
  c.sensor_timeout_ms = 20.0;
  c.hold_ms = 50.0;
  c.controller_endpoint = {"127.0.0.1", 0};
  c.server_endpoint = {"127.0.0.1", 0};
  return c;
}

// lets the kernel deliver what was just sent (loopback delivers at once; this is a margin)
void settle() { std::this_thread::sleep_for(std::chrono::microseconds(300)); }

// a scripted server: sends chosen wrench records and junk, one cycle of the loop at a time
struct Bench {
  RuntimeConfig config;
  sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  UdpSocket server{Endpoint{"127.0.0.1", 0}};
  std::uint16_t loop_port{0};
  std::unique_ptr<RuntimeLoop> loop;

  // binds the loop's socket, then hands it to the loop with the server's address
  explicit Bench(const RuntimeConfig& c = test_config()) : config(c) {
    UdpSocket socket(Endpoint{"127.0.0.1", 0});
    loop_port = socket.local_port();
    loop = std::make_unique<RuntimeLoop>(config, scenario, std::move(socket),
                                         Endpoint{"127.0.0.1", server.local_port()}.to_sockaddr());
  }
  // where the loop listens
  sockaddr_in loop_address() const { return Endpoint{"127.0.0.1", loop_port}.to_sockaddr(); }
  // sends one wrench record from the server
  void send(std::uint32_t sequence, double fz, std::uint32_t status = 0) {
    WrenchPacket w;
    w.sequence = sequence;
    w.status = status;
    w.wrench[2] = fz;
    std::array<std::uint8_t, kWrenchSize> b{};
    encode(w, b);
    server.send_to(b, loop_address());
  }
  // one loop cycle after the kernel has delivered
  void cycle() {
    settle();
    loop->cycle(monotonic_ns());
  }
  // a healthy exchange: record `sequence` at 0 N, then a cycle
  void healthy(std::uint32_t sequence) {
    send(sequence, 0.0);
    cycle();
  }
};

// healthy records are all used; the loop answers each cycle with a command the server decodes
TEST(RuntimeLoop, HealthyExchange) {
  Bench b;
  for (std::uint32_t k = 0; k < 30; ++k) b.healthy(k);
  EXPECT_EQ(b.loop->stats().packets_received, 30u);
  EXPECT_EQ(b.loop->stats().packets_lost, 0u);
  EXPECT_EQ(b.loop->stats().stale_cycles, 0u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  settle();
  std::array<std::uint8_t, 256> buffer{};
  sockaddr_in from{};
  int commands = 0;
  std::uint32_t expected = 0;
  for (long n; (n = b.server.receive(buffer, from)) >= 0;) {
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
  Bench b;
  for (std::uint32_t k = 0; k < 10; ++k) b.healthy(k);
  for (int k = 0; k < 20; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 30u);
  for (int k = 0; k < 50; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::retract);
  // data coming back does not clear the latch
  for (std::uint32_t k = 10; k < 20; ++k) b.healthy(k);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
}

// the robot stops answering (the displacement limits opened: the open loop drifts): with states every cycle nothing happens; 100 cycles without one are
// tolerated (robot_timeout_ms), the 101st latches robot_timeout in hold
TEST(RuntimeLoop, RobotStopsAnswering) {
  RuntimeConfig c = test_config();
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
    b.server.send_to(state, b.loop_address());
    b.send(k, 1.0);
    b.loop->cycle(monotonic_ns());
  }
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  for (std::uint32_t k = 150; k < 250; ++k) {
    b.send(k, 1.0);
    b.loop->cycle(monotonic_ns());
  }
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  b.send(250, 1.0);
  b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::robot_timeout);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 250u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
}

// a force spike above the 50 N limit retracts on the cycle it arrives
TEST(RuntimeLoop, ForceSpikeRetracts) {
  Bench b;
  for (std::uint32_t k = 0; k < 5; ++k) b.healthy(k);
  b.send(5, 120.0);
  b.cycle();
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::force_limit);
  EXPECT_EQ(b.loop->supervisor().fault_cycle(), 5u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::retract);
}

// a nonzero sensor status retracts on its cycle
TEST(RuntimeLoop, SensorStatusRetracts) {
  Bench b;
  b.healthy(0);
  b.send(1, 1.0, 7);
  b.cycle();
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_status);
}

// lost, reordered and duplicated records are counted; the newest record wins
TEST(RuntimeLoop, LostReorderedDuplicated) {
  Bench b;
  for (std::uint32_t k = 0; k < 3; ++k) b.healthy(k);
  b.healthy(5);  // 3 and 4 lost
  b.healthy(4);  // late (reordered)
  b.healthy(5);  // late (duplicate)
  const RunStats& s = b.loop->stats();
  EXPECT_EQ(s.packets_lost, 2u);
  EXPECT_EQ(s.packets_late, 2u);
  EXPECT_EQ(s.packets_received, 4u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  // a gap beyond the tolerance of 10 holds, then retracts
  b.healthy(17);
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sequence_gap);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::hold);
}

// garbage from the server is malformed, anything from another source foreign; neither is used,
// and a NaN on the wire is malformed (then the silence it leaves faults the loop)
TEST(RuntimeLoop, GarbageAndForeignAreDropped) {
  Bench b;
  b.healthy(0);
  const std::array<std::uint8_t, 5> junk{1, 2, 3, 4, 5};
  b.server.send_to(junk, b.loop_address());
  std::array<std::uint8_t, 300> big{};
  b.server.send_to(big, b.loop_address());
  UdpSocket stranger(Endpoint{"127.0.0.1", 0});
  WrenchPacket w;
  w.sequence = 1;
  w.wrench[2] = 150.0;
  std::array<std::uint8_t, kWrenchSize> bytes{};
  encode(w, bytes);
  stranger.send_to(bytes, b.loop_address());
  b.cycle();
  EXPECT_EQ(b.loop->stats().packets_malformed, 2u);
  EXPECT_EQ(b.loop->stats().packets_foreign, 1u);
  EXPECT_EQ(b.loop->supervisor().state(), SafetyState::active);
  // a NaN force
  w.wrench[2] = std::numeric_limits<double>::quiet_NaN();
  encode(w, bytes);
  b.server.send_to(bytes, b.loop_address());
  b.cycle();
  EXPECT_EQ(b.loop->stats().packets_malformed, 3u);
  for (int k = 0; k < 25; ++k) b.loop->cycle(monotonic_ns());
  EXPECT_EQ(b.loop->supervisor().cause(), FaultCause::sensor_timeout);
}

// the log holds every cycle up to and past the fault, with its cause
TEST(RuntimeLoop, LogHoldsEveryCycle) {
  test::TempDir dir("gf-loop-");
  const auto path = (dir.path() / "trace.csv").string();
  {
    Bench b;
    TraceWriter writer(path);
    b.loop->set_writer(&writer);
    for (std::uint32_t k = 0; k < 40; ++k) b.healthy(k);
    b.send(40, 99.0);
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

// the whole system on loopback: 2 s of paper-6.1-flat with DPAVIC against the sim-server in a
// thread. The force must reach 5 N: the mean measured force over the last 0.5 s within 0.3 N of
// 5 N and of the offline simulation's (the offline run has settled into +-0.2 N after 0.68 s; the
// network adds about one cycle of delay, and a loaded machine may skip or double cycles)
TEST(RuntimeLoop, LoopbackReachesDesiredForce) {
  RuntimeConfig c = test_config();
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  UdpSocket loop_socket(Endpoint{"127.0.0.1", 0});
  UdpSocket server_socket(Endpoint{"127.0.0.1", 0});
  const sockaddr_in loop_address = Endpoint{"127.0.0.1", loop_socket.local_port()}.to_sockaddr();
  const sockaddr_in server_address = Endpoint{"127.0.0.1", server_socket.local_port()}.to_sockaddr();
  c.startup_timeout = 20.0;
  c.server_idle_timeout = 0.5;
  c.server_max_duration = 60.0;
  SimServer server(c, scenario, std::move(server_socket), loop_address);
  RuntimeLoop loop(c, scenario, std::move(loop_socket), server_address);
  std::atomic<bool> stop{false};
  std::thread plant([&] { server.run(&stop); });
  ASSERT_TRUE(loop.wait_for_sensor());
  const RunStats s = loop.run();
  stop.store(true);
  plant.join();
  // the offline run of the same scenario, same window
  sim::Simulation offline(scenario, *scenario.find_controller("dpavic"));
  sim::Trace trace;
  offline.run(trace);
  double offline_mean = 0.0;
  for (std::size_t k = 1500; k < 2000; ++k) offline_mean += trace.f_measured[k] / 500.0;
  EXPECT_EQ(s.fault, FaultCause::none) << stats_text(s);
  EXPECT_EQ(s.contact_losses, 0u);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.3) << stats_text(s);
  EXPECT_NEAR(s.f_measured_final_mean, offline_mean, 0.3) << stats_text(s);
  EXPECT_GT(s.packets_received, 1000u);
  EXPECT_GT(s.latency.count, 1000u);
  EXPECT_EQ(s.packets_malformed + s.packets_foreign, 0u);
  EXPECT_EQ(s.period.count + 1, s.cycles);
  EXPECT_GT(server.commands(), 1000u);
  std::printf("%s", stats_text(s).c_str());
}

}  // namespace
}  // namespace grindforce::runtime
