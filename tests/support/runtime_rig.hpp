#pragma once
// scripted hardware for cycle-level runtime tests: one loopback socket plays sensor and robot, and
// a RuntimeLoop whose links the config's protocols choose talks to it, one cycle at a time
#include <algorithm>
#include <array>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"

namespace grindforce::test {

// lets the kernel deliver what was just sent (loopback delivers at once; this is a margin)
inline void settle() { std::this_thread::sleep_for(std::chrono::microseconds(300)); }

// every datagram waiting at `socket`, after `wait` and the kernel's delivery
inline std::vector<std::vector<std::uint8_t>> waiting(runtime::UdpSocket& socket, std::chrono::milliseconds wait = {}) {
  std::this_thread::sleep_for(wait);
  settle();
  std::vector<std::vector<std::uint8_t>> out;
  std::array<std::uint8_t, 4096> buffer{};
  sockaddr_in from{};
  for (long n; (n = socket.receive(buffer, from)) >= 0;)
    out.emplace_back(buffer.begin(), buffer.begin() + std::min<long>(n, static_cast<long>(buffer.size())));
  return out;
}

//! A `safety.deadline_miss_budget` no test's run can spend: more than the deadlines of the longest
//! run here (10 s at 1 kHz, 10 000). A test process has no real-time priority, and one stall of a
//! loaded 2-core VM of tens of ms misses the default 50 at once; only the supervisor's own tests
//! (tests/core) are about deadlines, and they keep it strict.
inline constexpr int kUnspendableMissBudget = 1'000'000;

//! What a test whose subject is not the loop's timing needs to survive a loaded machine's stalls:
//! the unspendable deadline budget, and a sensor and robot silence of 100 ms and 200 ms before the
//! timeouts (20 ms and 100 ms by default; a stall of 16 ms was seen on an idle machine)
inline void tolerate_stalls(runtime::RuntimeConfig& c) {
  c.safety.deadline_miss_budget = kUnspendableMissBudget;
  c.sensor_timeout_ms = 100.0;
  c.robot_timeout_ms = 200.0;
}

// the config of cycle-level tests: no real-time scheduling (a test process must not ask); the
// timeouts count cycles here and stay the defaults, and a run()'s deadlines cannot fault it
inline runtime::RuntimeConfig cycle_config() {
  runtime::RuntimeConfig c;
  c.realtime = false;
  c.duration = 2.0;
  c.safety.deadline_miss_budget = kUnspendableMissBudget;
  return c;
}

// the hardware's socket, the loop's two ports, and the loop
struct RuntimeRig {
  runtime::RuntimeConfig config;
  sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  runtime::UdpSocket hardware{runtime::Endpoint{"127.0.0.1", 0}};
  std::uint16_t sensor_port{0};
  std::uint16_t robot_port{0};
  std::unique_ptr<runtime::RuntimeLoop> loop;

  // binds the links' sockets and builds the loop; the hardware's socket is both links' remote
  explicit RuntimeRig(runtime::RuntimeConfig c, std::unique_ptr<runtime::PoseReference> pose = nullptr)
      : config(std::move(c)) {
    runtime::UdpSocket sensor(runtime::Endpoint{"127.0.0.1", 0});
    runtime::UdpSocket robot(runtime::Endpoint{"127.0.0.1", 0});
    sensor_port = sensor.local_port();
    robot_port = robot.local_port();
    config.sensor.remote = config.robot.remote = runtime::Endpoint{"127.0.0.1", hardware.local_port()};
    const double x0 = scenario.x_start();
    loop = std::make_unique<runtime::RuntimeLoop>(config, simserver::runtime_params(scenario, config.controller),
                                                  make_sensor_link(config.sensor, std::move(sensor)),
                                                  make_robot_link(config.robot, x0, std::move(robot)), std::move(pose));
  }
  // the loop's sensor address
  sockaddr_in sensor_address() const { return runtime::Endpoint{"127.0.0.1", sensor_port}.to_sockaddr(); }
  // the loop's robot address
  sockaddr_in robot_address() const { return runtime::Endpoint{"127.0.0.1", robot_port}.to_sockaddr(); }
  // one cycle after the kernel has delivered
  void cycle() {
    settle();
    loop->cycle(runtime::monotonic_ns());
  }
  // every datagram waiting at the hardware
  std::vector<std::vector<std::uint8_t>> received() { return waiting(hardware); }
  // a grindforce wrench record
  void send_wrench(std::uint32_t sequence, const std::array<double, 6>& wrench, std::uint32_t status = 0) {
    runtime::WrenchPacket w;
    w.sequence = sequence;
    w.status = status;
    w.wrench = wrench;
    std::array<std::uint8_t, runtime::kWrenchSize> bytes{};
    encode(w, bytes);
    hardware.send_to(bytes, sensor_address());
  }
  // a grindforce wrench record of the pressing force `f`, which pushes the tool back along -z of {S}
  void send_force(std::uint32_t sequence, double f, std::uint32_t status = 0) {
    send_wrench(sequence, {0.0, 0.0, -f, 0.0, 0.0, 0.0}, status);
  }
  // a grindforce state with the sensor at orientation q
  void send_state(std::uint32_t sequence, const Eigen::Quaterniond& q, std::uint32_t status = 0) {
    runtime::RobotStatePacket s;
    s.sequence = sequence;
    s.status = status;
    s.content = runtime::kStatePoseValid;
    s.sensor_orientation = {q.w(), q.x(), q.y(), q.z()};
    std::array<std::uint8_t, runtime::kStateSize> bytes{};
    encode(s, bytes);
    hardware.send_to(bytes, robot_address());
  }
  // a grindforce state without a pose, the robot at `x` along the force axis [m]
  void send_position(std::uint32_t sequence, double x) {
    runtime::RobotStatePacket s;
    s.sequence = sequence;
    s.x_measured = x;
    std::array<std::uint8_t, runtime::kStateSize> bytes{};
    encode(s, bytes);
    hardware.send_to(bytes, robot_address());
  }
  // the grindforce axis commands among `datagrams` [m], in order
  static std::vector<double> commands_in(const std::vector<std::vector<std::uint8_t>>& datagrams) {
    std::vector<double> out;
    for (const auto& d : datagrams) {
      runtime::CommandPacket c;
      if (decode(d, c) == runtime::DecodeResult::ok) out.push_back(c.x_command);
    }
    return out;
  }
};

}  // namespace grindforce::test
