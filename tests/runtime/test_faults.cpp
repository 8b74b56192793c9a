// network faults: the seeded fault proxy on its own, then the runtime against the sim-server with
// the proxy between them on both links, in threads on ephemeral loopback ports, one fault kind at a
// time: what the runtime tolerates (its counters match what the proxy injected) and what it faults on
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <thread>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/simserver/fault_proxy.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

// every allocation of the program, counted (this test program replaces operator new for it)
namespace {
std::atomic<std::uint64_t> g_allocations{0};

// counts one allocation and makes it
void* counted_alloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(size);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace grindforce::simserver {
namespace {

using runtime::CommandMode;
using runtime::Endpoint;
using runtime::RobotProtocol;
using runtime::RunStats;
using runtime::RuntimeConfig;
using runtime::SensorProtocol;
using runtime::UdpSocket;

// what the kernel and the run's two ends may add to a count: datagrams in flight when the run's
// counters start and stop (a record lost last is counted by the runtime only when the next comes)
constexpr double kSlack = 3.0;

// one direction's counts over the run: the end's minus the start's
FaultCounts operator-(const FaultCounts& a, const FaultCounts& b) {
  FaultCounts d;
  d.received = a.received - b.received;
  d.forwarded = a.forwarded - b.forwarded;
  d.lost = a.lost - b.lost;
  d.bursts = a.bursts - b.bursts;
  d.burst_lost = a.burst_lost - b.burst_lost;
  d.delayed = a.delayed - b.delayed;
  d.duplicated = a.duplicated - b.duplicated;
  d.reordered = a.reordered - b.reordered;
  d.reorder_expired = a.reorder_expired - b.reorder_expired;
  d.truncated = a.truncated - b.truncated;
  d.corrupted = a.corrupted - b.corrupted;
  d.foreign = a.foreign - b.foreign;
  d.unroutable = a.unroutable - b.unroutable;
  d.ring_full = a.ring_full - b.ring_full;
  d.send_failed = a.send_failed - b.send_failed;
  return d;
}

// the runtime, the proxy and the sim-server on fresh loopback ports; the proxy and the server in threads
struct ProxiedSystem {
  RuntimeConfig run_config;
  RuntimeConfig server_config;
  sim::Scenario scenario;
  std::unique_ptr<FaultProxy> proxy;
  std::unique_ptr<SimServer> server;
  std::unique_ptr<runtime::RuntimeLoop> loop;
  test::TempDir dir{"gf-faults-"};
  std::array<FaultCounts, kDirections> injected{};
  //! the proxy's counts since it was built, read once its thread has ended (none mid-datagram)
  std::array<FaultCounts, kDirections> totals{};

  // binds the run's and the server's sockets, puts the proxy between them with `faults`, then
  // builds both ends (a kuka-rsi robot's port is left for the proxy to learn, as a KR C4's)
  ProxiedSystem(RuntimeConfig c, FaultProxyConfig faults, sim::Scenario s = sim::load_scenario("paper-6.1-flat"))
      : run_config(std::move(c)), scenario(std::move(s)) {
    run_config.realtime = false;
    run_config.startup_timeout = 20.0;
    run_config.server.idle_timeout = 0.5;
    run_config.server.max_duration = 60.0;
    UdpSocket sensor(Endpoint{"127.0.0.1", 0}), robot(Endpoint{"127.0.0.1", 0});
    UdpSocket sim_sensor(Endpoint{"127.0.0.1", 0}), sim_robot(Endpoint{"127.0.0.1", 0});
    const bool rsi = run_config.robot.protocol == RobotProtocol::kuka_rsi;
    faults.sensor.controller = {"127.0.0.1", sensor.local_port()};
    faults.sensor.hardware = {"127.0.0.1", sim_sensor.local_port()};
    faults.robot.controller = {"127.0.0.1", robot.local_port()};
    faults.robot.hardware = {"127.0.0.1", rsi ? std::uint16_t{0} : sim_robot.local_port()};
    proxy = std::make_unique<FaultProxy>(faults);
    // run talks to the proxy's controller side, the server to its hardware side
    server_config = run_config;
    run_config.sensor.local = {"127.0.0.1", sensor.local_port()};
    run_config.robot.local = {"127.0.0.1", robot.local_port()};
    run_config.sensor.remote = {"127.0.0.1", proxy->controller_port(false)};
    run_config.robot.remote = {"127.0.0.1", proxy->controller_port(true)};
    server_config.sensor.local = {"127.0.0.1", proxy->hardware_port(false)};
    server_config.robot.local = {"127.0.0.1", proxy->hardware_port(true)};
    server_config.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
    server_config.robot.remote = {"127.0.0.1", sim_robot.local_port()};
    server = std::make_unique<SimServer>(server_config, scenario, make_sim_plant(scenario), std::move(sim_sensor),
                                         std::move(sim_robot));
    loop = std::make_unique<runtime::RuntimeLoop>(run_config, runtime_params(scenario, run_config.controller),
                                                  runtime::make_sensor_link(run_config.sensor, std::move(sensor)),
                                                  runtime::make_robot_link(run_config.robot, scenario.x_start(),
                                                                           std::move(robot)));
  }
  // runs the whole duration; `injected` holds what the proxy did between the run's start and end
  RunStats run() {
    runtime::TraceWriter writer((dir.path() / "trace.csv").string());
    loop->set_writer(&writer);
    std::atomic<bool> stop{false};
    std::thread plant([&] { server->run(&stop); });
    std::thread forward([&] { proxy->run(&stop); });
    const std::string missing = loop->wait_for_hardware();
    std::array<FaultCounts, kDirections> start{};
    for (std::size_t d = 0; d < kDirections; ++d) start[d] = proxy->counts(static_cast<Direction>(d));
    RunStats s;
    if (missing.empty()) s = loop->run();
    for (std::size_t d = 0; d < kDirections; ++d) injected[d] = proxy->counts(static_cast<Direction>(d)) - start[d];
    stop.store(true);
    plant.join();
    forward.join();
    for (std::size_t d = 0; d < kDirections; ++d) totals[d] = proxy->counts(static_cast<Direction>(d));
    writer.close();
    loop->set_writer(nullptr);
    EXPECT_EQ(missing, "");
    std::printf("%s", runtime::stats_text(s).c_str());
    return s;
  }
  // what the proxy did on one direction during the run
  const FaultCounts& at(Direction d) const { return injected[static_cast<std::size_t>(d)]; }
  // the trace's x_command column [m]
  std::vector<double> commands() const {
    std::vector<double> x;
    const auto lines = test::lines_of(test::read_text(dir.path() / "trace.csv"));
    for (std::size_t i = 1; i < lines.size(); ++i) {
      // cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,...
      std::size_t at = 0;
      for (int comma = 0; comma < 7; ++comma) at = lines[i].find(',', at) + 1;
      x.push_back(std::strtod(lines[i].c_str() + at, nullptr));
    }
    return x;
  }
};

// a run of `seconds` at the tests' timeouts: a test process has no real-time priority, so a VM
// stall of tens of ms must not end a run, by a timeout or by missed deadlines (the timeouts
// themselves are what the fault tests set; no network fault here is about deadlines)
RuntimeConfig run_of(double seconds) {
  RuntimeConfig c;
  c.duration = seconds;
  c.sensor_timeout_ms = 100.0;
  c.robot_timeout_ms = 200.0;
  c.safety.deadline_miss_budget = test::kUnspendableMissBudget;
  return c;
}

// the fault rates `r` on the direction `d`, none elsewhere
FaultProxyConfig faults_on(Direction d, const FaultRates& r, std::uint64_t seed = 7) {
  FaultProxyConfig f;
  f.seed = seed;
  FaultRates* target[] = {&f.sensor.to_controller, &f.sensor.to_hardware, &f.robot.to_controller, &f.robot.to_hardware};
  *target[static_cast<std::size_t>(d)] = r;
  return f;
}

// `actual` within kSlack of `expected`
void expect_count(std::uint64_t actual, std::uint64_t expected, const char* what) {
  EXPECT_NEAR(static_cast<double>(actual), static_cast<double>(expected), kSlack) << what;
}

TEST(FaultInjector, SameSeedSameFaultsAnotherSeedOthers) {
  FaultRates r;
  r.loss = 0.1;
  r.delay = 0.1;
  r.jitter_ms = 1.0;
  r.duplicate = 0.1;
  r.reorder = 0.1;
  r.truncate = 0.1;
  r.corrupt = 0.1;
  FaultInjector a(r, 42), b(r, 42), c(r, 43);
  int differ = 0;
  for (int i = 0; i < 10000; ++i) {
    const FaultAction x = a.next(72, std::int64_t{i} * 1'000'000), y = b.next(72, std::int64_t{i} * 1'000'000),
                      z = c.next(72, std::int64_t{i} * 1'000'000);
    ASSERT_EQ(x.lost, y.lost);
    ASSERT_EQ(x.delay_ns, y.delay_ns);
    ASSERT_EQ(x.duplicate, y.duplicate);
    ASSERT_EQ(x.reorder, y.reorder);
    ASSERT_EQ(x.size, y.size);
    ASSERT_EQ(x.corrupt_at, y.corrupt_at);
    ASSERT_EQ(x.corrupt_xor, y.corrupt_xor);
    differ += x.lost != z.lost || x.delay_ns != z.delay_ns || x.size != z.size;
  }
  EXPECT_GT(differ, 1000);
}

// each rate is kept within 4 sigma over 100 000 datagrams, and every drawn value in its range
TEST(FaultInjector, RatesAndRangesAreKept) {
  FaultRates r;
  r.loss = 0.05;
  r.delay = 0.02;
  r.delay_ms = 2.0;
  r.jitter_ms = 0.5;
  r.duplicate = 0.01;
  r.reorder = 0.01;
  r.truncate = 0.03;
  r.corrupt = 0.04;
  r.corrupt_first = 8;
  r.corrupt_last = 15;
  FaultInjector inj(r, 1);
  const int n = 100000;
  int lost = 0, delayed = 0, dup = 0, reorder = 0, trunc = 0, corrupt = 0;
  for (int i = 0; i < n; ++i) {
    const FaultAction a = inj.next(72, 0);
    lost += a.lost;
    if (a.lost) continue;
    if (a.delay_ns > 0) {
      ++delayed;
      EXPECT_GE(a.delay_ns, 1'500'000);
      EXPECT_LE(a.delay_ns, 2'500'000);
    }
    dup += a.duplicate;
    reorder += a.reorder;
    if (a.truncated) {
      ++trunc;
      EXPECT_LT(a.size, 72u);
    }
    if (a.corrupted) {
      ++corrupt;
      EXPECT_GE(a.corrupt_at, 8u);
      EXPECT_LE(a.corrupt_at, 15u);
      EXPECT_NE(a.corrupt_xor, 0);
    }
  }
  const auto near = [&](int count, double p, double of) {
    const double mean = p * of;
    EXPECT_NEAR(count, mean, 4.0 * std::sqrt(mean * (1.0 - p)) + 1.0) << p;
  };
  near(lost, 0.05, n);
  const double kept = n - lost;
  near(delayed, 0.02, kept);
  near(dup, 0.01, kept);
  near(reorder, 0.01 * 0.98, kept);
  near(trunc, 0.03, kept);
  near(corrupt, 0.04 * (1.0 - 0.03 * 8.0 / 72.0), kept);
}

// bursts drop exactly burst_length datagrams in a row: random ones, and periodic ones on the clock
TEST(FaultInjector, BurstsDropTheirLength) {
  FaultRates r;
  r.burst_every = 0.1;
  r.burst_length = 7;
  FaultInjector inj(r, 3);
  int dropped = 0, bursts = 0, run = 0, longest = 0;
  for (int i = 0; i < 1000; ++i) {
    const FaultAction a = inj.next(36, std::int64_t{i} * 1'000'000);
    bursts += a.burst_started;
    dropped += a.burst;
    run = a.burst ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  EXPECT_EQ(bursts, 9);  // at 0.1 s, 0.2 s, ... 0.9 s after the first datagram
  EXPECT_EQ(dropped, 63);
  EXPECT_EQ(longest, 7);
}

TEST(FaultProxyConfig, ReadsStrictlyNamingTheKey) {
  const std::string links =
      "sensor: {controller: 127.0.0.1:49200, controller_side: 127.0.0.1:49210, hardware_side: 127.0.0.1:49211, "
      "hardware: 127.0.0.1:49201}\n"
      "robot: {controller: 127.0.0.1:49202, controller_side: 127.0.0.1:49212, hardware_side: 127.0.0.1:49213, "
      "hardware: 127.0.0.1:0, to_hardware: {loss: 0.2}}\n";
  const FaultProxyConfig c =
      parse_fault_proxy_config("seed: 9\nfaults: {loss: 0.005, delay: 0.01, delay_ms: 2}\n" + links, "p.yaml");
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.sensor.to_controller.loss, 0.005);
  EXPECT_EQ(c.robot.to_controller.delay, 0.01);
  EXPECT_EQ(c.robot.to_hardware.loss, 0.2);    // the direction's own
  EXPECT_EQ(c.robot.to_hardware.delay, 0.01);  // the default under it
  EXPECT_EQ(c.robot.hardware.port, 0);
  const auto refusal = [&](const std::string& yaml) {
    try {
      parse_fault_proxy_config(yaml, "p.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal("faults: {loss: 1.5}\n" + links),
            "p.yaml:1: key 'faults.loss': faults.loss = 1.5 is out of range: must satisfy 0 <= loss <= 1 (a "
            "probability per datagram)");
  EXPECT_EQ(refusal("faults: {los: 0.1}\n" + links),
            "p.yaml:1: key 'faults.los': unknown key; did you mean 'faults.loss'?");
  EXPECT_EQ(refusal("seed: 1\nseed: 2\n" + links), "p.yaml:2: key 'seed': given twice (first on line 1)");
  EXPECT_EQ(refusal("faults: {burst_length: 0}\n" + links),
            "p.yaml:1: key 'faults.burst_length': faults.burst_length = 0 is out of range: must satisfy 1 <= "
            "burst_length <= 1000000");
  EXPECT_EQ(refusal("faults: {corrupt_first: 9, corrupt_last: 3}\n" + links),
            "p.yaml:1: key 'faults.corrupt_last': 3 is before corrupt_first (9)");
  EXPECT_NE(refusal("sensor: {controller: 1.2.3:4}\n").find("key 'sensor.controller'"), std::string::npos);
  EXPECT_EQ(refusal(links.substr(0, links.find("robot"))), "p.yaml: key 'robot': missing (the link's four endpoints)");
}

// the forwarding loop allocates nothing per datagram: 2000 datagrams through the sensor link with
// every fault kind on (delays and holds in the ring), counted around each poll
TEST(FaultProxy, ForwardsWithoutAllocating) {
  UdpSocket controller(Endpoint{"127.0.0.1", 0}), hardware(Endpoint{"127.0.0.1", 0});
  FaultProxyConfig f;
  f.sensor.controller = {"127.0.0.1", controller.local_port()};
  f.sensor.hardware = {"127.0.0.1", hardware.local_port()};
  f.sensor.to_controller.loss = 0.05;
  f.sensor.to_controller.burst_probability = 0.01;
  f.sensor.to_controller.burst_length = 3;
  f.sensor.to_controller.delay = 0.1;
  f.sensor.to_controller.jitter_ms = 1.0;
  f.sensor.to_controller.duplicate = 0.05;
  f.sensor.to_controller.reorder = 0.05;
  f.sensor.to_controller.truncate = 0.05;
  f.sensor.to_controller.corrupt = 0.05;
  f.event_capacity = 16;  // a full log counts, and allocates nothing either
  FaultProxy proxy(f);
  const sockaddr_in to = Endpoint{"127.0.0.1", proxy.hardware_port(false)}.to_sockaddr();
  std::array<std::uint8_t, 72> record{};
  std::array<std::uint8_t, 256> in{};
  sockaddr_in from{};
  std::uint64_t allocations = 0, received = 0;
  for (int i = 0; i < 2000; ++i) {
    record[0] = static_cast<std::uint8_t>(i);
    ASSERT_TRUE(hardware.send_to(record, to));
    const std::uint64_t before = g_allocations.load();
    proxy.poll(0);
    allocations += g_allocations.load() - before;
    while (controller.receive(in, from) >= 0) ++received;
  }
  // what is still held comes out within its delay
  for (int i = 0; i < 50; ++i) {
    const std::uint64_t before = g_allocations.load();
    proxy.poll(1'000'000);
    allocations += g_allocations.load() - before;
    while (controller.receive(in, from) >= 0) ++received;
  }
  EXPECT_EQ(allocations, 0u);
  const FaultCounts c = proxy.counts(Direction::sensor_to_controller);
  EXPECT_EQ(c.received, 2000u);
  EXPECT_GT(c.delayed, 100u);
  EXPECT_GT(c.reordered + c.reorder_expired, 50u);
  EXPECT_EQ(received, c.forwarded);
  EXPECT_EQ(c.forwarded, c.received - c.lost - c.burst_lost + c.duplicated);
  EXPECT_GT(proxy.events_dropped(), 0u);
}

// no fault configured: every datagram forwarded as it came, the run clean
TEST(Faults, TransparentProxyChangesNothing) {
  ProxiedSystem sys(run_of(2.0), FaultProxyConfig{});
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_EQ(s.cycles, 2000u);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.2);
  EXPECT_EQ(s.sensor_packets.malformed + s.robot_packets.malformed, 0u);
  EXPECT_LE(s.sensor_packets.lost + s.sensor_packets.late, 2u);
  // (counted once the proxy stopped: `injected` is read while it runs, possibly between a
  // datagram's receipt and its sending)
  std::uint64_t received = 0;
  for (std::size_t d = 0; d < kDirections; ++d) {
    EXPECT_EQ(sys.totals[d].forwarded, sys.totals[d].received) << to_string(static_cast<Direction>(d));
    received += sys.totals[d].received;
  }
  EXPECT_GT(received, 4000u);
}

// 5 % random loss of the sensor's records and of the robot's states and commands: tolerated, the
// runtime's lost counts are the proxy's, the server applied every command that reached it
TEST(Faults, RandomLossIsCountedAsLost) {
  FaultRates r;
  r.loss = 0.05;
  FaultProxyConfig f = faults_on(Direction::sensor_to_controller, r);
  f.robot.to_controller = r;
  f.robot.to_hardware = r;
  ProxiedSystem sys(run_of(3.0), f);
  const std::uint64_t commands_before = sys.server->commands();
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.2);
  EXPECT_GT(sys.at(Direction::sensor_to_controller).lost, 90u);
  expect_count(s.sensor_packets.lost, sys.at(Direction::sensor_to_controller).lost, "sensor lost");
  expect_count(s.robot_packets.lost, sys.at(Direction::robot_to_controller).lost, "robot lost");
  EXPECT_GT(sys.at(Direction::robot_to_hardware).lost, 90u);
  EXPECT_LE(sys.server->commands() - commands_before, sys.at(Direction::robot_to_hardware).forwarded + 60);
}

// bursts of 8 lost records every 0.5 s, within safety.max_sequence_gap (10): tolerated
TEST(Faults, BurstWithinTheGapBudgetIsTolerated) {
  FaultRates r;
  r.burst_every = 0.5;
  r.burst_length = 8;
  ProxiedSystem sys(run_of(3.0), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_GE(sys.at(Direction::sensor_to_controller).bursts, 5u);
  // every burst the runtime saw end is counted whole; one the run's start or end cuts is counted only
  // in part (a lost record is counted when the next one comes), so up to one burst fewer
  const double injected = static_cast<double>(sys.at(Direction::sensor_to_controller).burst_lost);
  const double counted = static_cast<double>(s.sensor_packets.lost);
  EXPECT_LE(counted, injected + kSlack);
  EXPECT_GE(counted, injected - r.burst_length - kSlack);
}

// a burst of 15 lost records, beyond max_sequence_gap (10) but shorter than sensor_timeout_ms: sequence_gap
TEST(Faults, BurstBeyondMaxSequenceGapFaultsSequenceGap) {
  FaultRates r;
  r.burst_every = 0.5;
  r.burst_length = 15;
  ProxiedSystem sys(run_of(1.5), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::sequence_gap) << to_string(s.fault);
  EXPECT_GE(sys.at(Direction::sensor_to_controller).bursts, 1u);
}

// 150 ms without a record, beyond sensor_timeout_ms (100 here): sensor_timeout, before the gap is seen
TEST(Faults, SilenceBeyondSensorTimeoutFaultsSensorTimeout) {
  FaultRates r;
  r.burst_every = 0.5;
  r.burst_length = 150;
  ProxiedSystem sys(run_of(1.5), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::sensor_timeout) << to_string(s.fault);
}

// the robot's states lost for longer than robot_timeout_ms (200 here): robot_timeout
TEST(Faults, RobotSilenceBeyondRobotTimeoutFaultsRobotTimeout) {
  FaultRates r;
  r.burst_every = 0.5;
  r.burst_length = 300;
  ProxiedSystem sys(run_of(1.5), faults_on(Direction::robot_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::robot_timeout) << to_string(s.fault);
}

// 5 % of the sensor's records 2 ms late (+-0.5 ms): the next record overtakes each, so each is late
// (not used) and leaves a gap of one (lost); tolerated
TEST(Faults, DelayedRecordsAreLateAndTolerated) {
  FaultRates r;
  r.delay = 0.05;
  r.delay_ms = 2.0;
  r.jitter_ms = 0.5;
  ProxiedSystem sys(run_of(3.0), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  const FaultCounts& in = sys.at(Direction::sensor_to_controller);
  EXPECT_GT(in.delayed, 90u);
  // two delayed records in a row: the second is not behind a newer one when it comes, so late <= delayed
  EXPECT_LE(static_cast<double>(s.sensor_packets.late), static_cast<double>(in.delayed) + kSlack);
  EXPECT_GE(static_cast<double>(s.sensor_packets.late), 0.9 * static_cast<double>(in.delayed) - kSlack);
  expect_count(s.sensor_packets.lost, s.sensor_packets.late, "a gap for each late record");
}

// every record held 15 +- 15 ms: records overtake each other by more than max_sequence_gap (10): sequence_gap
TEST(Faults, JitterBeyondTheGapBudgetFaultsSequenceGap) {
  FaultRates r;
  r.delay = 1.0;
  r.delay_ms = 15.0;
  r.jitter_ms = 15.0;
  ProxiedSystem sys(run_of(1.5), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::sequence_gap) << to_string(s.fault);
}

// 5 % of the records and states sent twice: the copies are late, never used twice; tolerated
TEST(Faults, DuplicatesAreLateNeverUsedTwice) {
  FaultRates r;
  r.duplicate = 0.05;
  FaultProxyConfig f = faults_on(Direction::sensor_to_controller, r);
  f.robot.to_controller = r;
  ProxiedSystem sys(run_of(3.0), f);
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_GT(sys.at(Direction::sensor_to_controller).duplicated, 90u);
  expect_count(s.sensor_packets.late, sys.at(Direction::sensor_to_controller).duplicated, "sensor late");
  expect_count(s.robot_packets.late, sys.at(Direction::robot_to_controller).duplicated, "robot late");
  EXPECT_LE(s.sensor_packets.lost, 2u);
}

// 5 % of the records swapped with the next: each swapped one is late and leaves a gap of one; tolerated
TEST(Faults, ReorderedRecordsAreLateAndLost) {
  FaultRates r;
  r.reorder = 0.05;
  ProxiedSystem sys(run_of(3.0), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  const FaultCounts& in = sys.at(Direction::sensor_to_controller);
  EXPECT_GT(in.reordered, 90u);
  EXPECT_EQ(in.reorder_expired, 0u);
  expect_count(s.sensor_packets.late, in.reordered, "sensor late");
  expect_count(s.sensor_packets.lost, in.reordered, "sensor lost");
}

// 5 % of the records and states cut short: malformed (wrong size), a gap of one each; tolerated
TEST(Faults, TruncatedDatagramsAreMalformed) {
  FaultRates r;
  r.truncate = 0.05;
  FaultProxyConfig f = faults_on(Direction::sensor_to_controller, r);
  f.robot.to_controller = r;
  ProxiedSystem sys(run_of(3.0), f);
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_GT(sys.at(Direction::sensor_to_controller).truncated, 90u);
  expect_count(s.sensor_packets.malformed, sys.at(Direction::sensor_to_controller).truncated, "sensor malformed");
  expect_count(s.robot_packets.malformed, sys.at(Direction::robot_to_controller).truncated, "robot malformed");
  expect_count(s.sensor_packets.lost, sys.at(Direction::sensor_to_controller).truncated, "sensor lost");
}

// a corrupted byte in the header (magic, version, flags: bytes 0..7): malformed; tolerated
TEST(Faults, CorruptedHeaderBytesAreMalformed) {
  FaultRates r;
  r.corrupt = 0.05;
  r.corrupt_first = 0;
  r.corrupt_last = 7;
  ProxiedSystem sys(run_of(3.0), faults_on(Direction::sensor_to_controller, r));
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_GT(sys.at(Direction::sensor_to_controller).corrupted, 90u);
  expect_count(s.sensor_packets.malformed, sys.at(Direction::sensor_to_controller).corrupted, "sensor malformed");
}

// a corrupted byte anywhere in the wrench record: the v1 record has no checksum, so a byte of the
// sequence, status or a float is taken as sent; the run may fault (force_limit, sensor_status, a
// displacement limit, sequence_gap, a timeout after a sequence pushed far ahead), but no NaN or infinity
// reaches a command
TEST(Faults, CorruptedPayloadNeverSendsANonFiniteCommand) {
  FaultRates r;
  r.corrupt = 0.02;
  ProxiedSystem sys(run_of(3.0), faults_on(Direction::sensor_to_controller, r, 11));
  const RunStats s = sys.run();
  std::printf("corrupted payload: fault %s after %llu corrupted records, %llu malformed\n",
              std::string(to_string(s.fault)).c_str(),
              static_cast<unsigned long long>(sys.at(Direction::sensor_to_controller).corrupted),
              static_cast<unsigned long long>(s.sensor_packets.malformed));
  EXPECT_GT(sys.at(Direction::sensor_to_controller).corrupted, 20u);
  EXPECT_GT(s.sensor_packets.malformed, 0u);
  const std::vector<double> x = sys.commands();
  ASSERT_FALSE(x.empty());
  for (const double v : x) ASSERT_TRUE(std::isfinite(v));
  const bool tolerated_or_safe = s.fault == FaultCause::none || s.fault == FaultCause::force_limit ||
                                 s.fault == FaultCause::sensor_status || s.fault == FaultCause::sequence_gap ||
                                 s.fault == FaultCause::sensor_timeout || s.fault == FaultCause::displacement_limit ||
                                 s.fault == FaultCause::displacement_rate_limit;
  EXPECT_TRUE(tolerated_or_safe) << to_string(s.fault);
}

// the hardware protocols through the proxy, 2 % loss on all four directions: ATI RDT (the start
// request goes through it) and KUKA RSI (the robot's port learned from its first message): tolerated,
// the sensor's lost records are the proxy's
TEST(Faults, AtiRdtAndKukaRsiThroughTheProxyTolerateLoss) {
  RuntimeConfig c = run_of(3.0);
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.robot.protocol = RobotProtocol::kuka_rsi;
  c.safety.displacement_rate_limit = 0.2;
  FaultProxyConfig f;
  FaultRates r;
  r.loss = 0.02;
  f.sensor.to_controller = f.sensor.to_hardware = f.robot.to_controller = f.robot.to_hardware = r;
  ProxiedSystem sys(c, f);
  const RunStats s = sys.run();
  EXPECT_EQ(s.fault, FaultCause::none) << runtime::stats_text(s);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.2);
  EXPECT_GT(sys.at(Direction::sensor_to_controller).lost, 20u);
  expect_count(s.sensor_packets.lost, sys.at(Direction::sensor_to_controller).lost, "sensor lost");
  EXPECT_EQ(s.sensor_packets.malformed + s.robot_packets.malformed, 0u);
  EXPECT_GT(sys.at(Direction::robot_to_hardware).forwarded, 600u);
  EXPECT_EQ(sys.at(Direction::robot_to_controller).unroutable, 0u);
}

}  // namespace
}  // namespace grindforce::simserver
