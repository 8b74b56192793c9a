// Real-time rules: the per-sample code allocates nothing. Global operator new is replaced here to
// count every heap allocation made while `counting` is set.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <string>
#include <thread>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/io/calibration_io.hpp"
#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/runtime/protocols/grindforce/link.hpp"
#include "grindforce/runtime/protocols/grindforce/peer.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/trace_writer.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "support/rsi_messages.hpp"

#ifdef GRINDFORCE_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "grindforce/sim/panda_plant.hpp"
#endif

namespace {
std::atomic<long> allocations{0};
std::atomic<bool> counting{false};
std::atomic<std::size_t> allocated_bytes{0};

void* counted_alloc(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    allocated_bytes.fetch_add(size, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

// counts the allocations made by `body`
template <class F>
long allocations_in(F&& body) {
  allocations = 0;
  allocated_bytes = 0;
  counting = true;
  body();
  counting = false;
  return allocations.load();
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

namespace grindforce {
namespace {

// the counter itself works: a vector allocates
TEST(Realtime, CounterSeesAnAllocation) {
  const long n = allocations_in([] {
    std::vector<double> v(100);
    v[5] = 1.0;
    EXPECT_EQ(v[5], 1.0);
  });
  EXPECT_GE(n, 1);
}

// 10^5 DPAVIC steps with the NTD, including faulty samples, allocate nothing
TEST(Realtime, DpavicStepAllocatesNothing) {
  ImpedanceController c;
  ImpedanceParams p = ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01);
  p.force_limit = 200.0;
  c.configure(p);
  RandomEngine rng(5);
  NormalDistribution noise(0.0, 0.05);
  double sum = 0.0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 100000; ++k) {
      double fm = 5.0 + noise(rng);
      if (k % 1000 == 7) fm = std::nan("");
      if (k % 1000 == 9) fm = 1e6;
      c.step(5.0, fm);
      sum += c.command_offset();
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// every law and the literal lambda form
TEST(Realtime, EveryLawStepAllocatesNothing) {
  for (ImpedanceParams p : {ImpedanceParams::cic(1, 10, 0), ImpedanceParams::avic(1, 8, 0, 0.003)}) {
    p.adaptation = DampingAdaptation::literal_lambda;
    ImpedanceController c;
    c.configure(p);
    EXPECT_EQ(allocations_in([&] {
                for (int k = 0; k < 100000; ++k) c.step(5.0, 0.001 * (k % 5000));
              }),
              0);
  }
}

// the exact stability verdict on the 6.1 plant (12 states) allocates nothing
TEST(Realtime, StabilityVerdictAllocatesNothing) {
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  const LoopPlant m = sim::loop_plant(scenario);
  const ImpedanceParams& p = scenario.find_controller("dpavic")->params;
  StabilityVerdict v;
  EXPECT_EQ(allocations_in([&] { v = analyze_stability(p, m); }), 0);
  EXPECT_EQ(v.states, 12);
  EXPECT_TRUE(v.stable);
}

// a whole simulated run into a trace of the right size allocates nothing per sample
TEST(Realtime, SimulationRunIntoASizedTraceAllocatesNothing) {
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  sim::Simulation simulation(scenario, scenario.controllers.back());
  sim::Trace trace;
  simulation.run(trace);
  EXPECT_EQ(allocations_in([&] { simulation.run(trace); }), 0);
  EXPECT_EQ(trace.size(), 10000u);
}

// 10^5 compensations along a moving orientation, faulty samples among them, allocate nothing
TEST(Realtime, GravityCompensateAllocatesNothing) {
  GravityCompensator comp;
  comp.configure(GravityParams::paper());
  Wrench measured{{0.5, -0.3, 9.4}, {0.02, 0.01, -0.04}};
  Wrench out;
  double sum = 0.0;
  int faults = 0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 100000; ++k) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(1e-4 * k, Eigen::Vector3d(0.6, 0.8, 0.0)));
      measured.force.x() = k % 1000 == 7 ? std::nan("") : 0.5;
      if (comp.compensate(q, measured, out) != Status::ok) ++faults;
      sum += out.force.z();
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(faults, 100);
  EXPECT_TRUE(std::isfinite(sum));
}

// the supervisor's step allocates nothing, through every state
TEST(Realtime, SafetySupervisorAllocatesNothing) {
  SafetySupervisor s;
  s.configure(SafetyParams{});
  s.reset(0.0);
  SafetyInput in;
  in.f_measured = 5.0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 1000; ++k) {
      in.fresh = k < 500;
      s.step(in);
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(s.state(), SafetyState::retract);
}

// one runtime cycle (receive and decode a wrench, control step, supervisor, encode and send the
// command, push the log record) allocates nothing; 200 cycles with packets waiting and without
TEST(Realtime, RuntimeCycleAllocatesNothing) {
  using namespace grindforce::runtime;
  RuntimeConfig c;
  c.realtime = false;
  c.duration = 1.0;
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  UdpSocket server(Endpoint{"127.0.0.1", 0});
  UdpSocket sensor(Endpoint{"127.0.0.1", 0});
  UdpSocket robot(Endpoint{"127.0.0.1", 0});
  const sockaddr_in loop_address = Endpoint{"127.0.0.1", sensor.local_port()}.to_sockaddr();
  const sockaddr_in peer = Endpoint{"127.0.0.1", server.local_port()}.to_sockaddr();
  RuntimeLoop loop(c, simserver::runtime_params(scenario, c.controller),
                   std::make_unique<GrindforceSensorLink>(std::move(sensor), peer),
                   std::make_unique<GrindforceRobotLink>(std::move(robot), peer));
  const auto path = std::filesystem::temp_directory_path() / "grindforce-realtime-trace.csv";
  TraceWriter writer(path.string());
  loop.set_writer(&writer);
  std::array<std::uint8_t, kWrenchSize> bytes{};
  WrenchPacket w;
  // a first cycle outside the count, as the loop's own warm-up
  loop.cycle(monotonic_ns());
  const long n = allocations_in([&] {
    for (std::uint32_t k = 0; k < 200; ++k) {
      w.sequence = k;
      w.wrench[2] = -1.0;
      encode(w, bytes);
      if (k % 3 != 0) server.send_to(bytes, loop_address);
      loop.cycle(monotonic_ns());
    }
  });
  writer.close();
  std::filesystem::remove(path);
  EXPECT_EQ(n, 0);
  EXPECT_GT(loop.stats().sensor_packets.received, 100u);
}

// `duration: 86400` with a short period once reserved the whole run's timing samples up front (207
// GB: a bare std::bad_alloc); the loop's memory is now fixed whatever the duration: a day at 1 kHz
// costs what a second does, under 4 MB
TEST(Realtime, RuntimeLoopMemoryIsIndependentOfTheDuration) {
  using namespace grindforce::runtime;
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  const auto built_with = [&](double duration) {
    RuntimeConfig c;
    c.realtime = false;
    c.duration = duration;
    UdpSocket sensor(Endpoint{"127.0.0.1", 0});
    UdpSocket robot(Endpoint{"127.0.0.1", 0});
    const sockaddr_in peer = Endpoint{"127.0.0.1", 9}.to_sockaddr();
    std::unique_ptr<SensorLink> s = std::make_unique<GrindforceSensorLink>(std::move(sensor), peer);
    std::unique_ptr<RobotLink> r = std::make_unique<GrindforceRobotLink>(std::move(robot), peer);
    const RuntimeParams params = simserver::runtime_params(scenario, c.controller);
    std::size_t bytes = 0;
    allocations_in([&] {
      RuntimeLoop loop(c, params, std::move(s), std::move(r));
      bytes = allocated_bytes.load();
    });
    return bytes;
  };
  const std::size_t second = built_with(1.0);
  const std::size_t day = built_with(86400.0);
  EXPECT_EQ(day, second);
  EXPECT_LT(day, std::size_t{4} << 20);
}

// decoding a long KUKA RSI message and answering it, 10^4 times, allocates nothing; nor do numbers
// that std::from_chars finds hard (many digits, out of range, NaN)
TEST(Realtime, KukaRsiCodecAllocatesNothing) {
  using namespace grindforce::runtime;
  std::string hard(test::kRsiRobLong);
  hard.replace(hard.find("445.0312"), 8, std::string(300, '7').append(".").append(std::string(300, '1')));
  std::string huge(test::kRsiRobLong);
  huge.replace(huge.find("445.0312"), 8, "1e999");
  std::string tiny(test::kRsiRobLong);
  tiny.replace(tiny.find("445.0312"), 8, "-1e-999");
  ASSERT_LE(hard.size(), kRsiMaxMessage);
  std::array<char, kRsiMaxMessage> out{};
  std::uint64_t sum = 0;
  int refused = 0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 10000; ++k) {
      RsiRobotMessage robot;
      if (decode(test::datagram(test::kRsiRobLong), robot) != DecodeResult::ok) ++refused;
      if (decode(test::datagram(hard), robot) != DecodeResult::ok) ++refused;
      if (decode(test::datagram(tiny), robot) != DecodeResult::ok) ++refused;
      if (decode(test::datagram(huge), robot) != DecodeResult::non_finite) ++refused;
      robot.ipoc += static_cast<std::uint64_t>(k);
      RsiSensorMessage answer{{0.0, 0.0, 1e-4 * k, 0.0, 0.0, 0.0}, robot.ipoc};
      const std::size_t size = encode(answer, out);
      if (decode(test::datagram({out.data(), size}), answer) != DecodeResult::ok) ++refused;
      sum += size + encode(robot, out);
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(refused, 0);
  EXPECT_GT(sum, 10000u * 300u);
}

// the ATI RDT codec and the counts conversion allocate nothing
TEST(Realtime, AtiRdtCodecAllocatesNothing) {
  using namespace grindforce::runtime;
  std::array<std::uint8_t, kRdtRecordSize> bytes{};
  std::array<std::uint8_t, kRdtRequestSize> request{};
  double sum = 0.0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 10000; ++k) {
      RdtRecord r;
      r.rdt_sequence = static_cast<std::uint32_t>(k);
      r.counts = rdt_counts({0.0, 0.0, 5.0 + 1e-3 * k, 0.0, 0.0, 0.0}, 1e6, 1e6);
      encode(r, bytes);
      encode(RdtRequest{}, request);
      RdtRequest q;
      if (decode(bytes, r) == DecodeResult::ok && decode(request, q) == DecodeResult::ok) {
        sum += rdt_to_wrench(r, 1e6, 1e6)[2];
      }
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_GT(sum, 50000.0);
}

// the whole system's cycles on every adapter allocate nothing: the runtime (ATI RDT sensor, KUKA
// RSI robot, weight compensation) against the sim-server (the 1-D plant with the tool's weight),
// both cycled by hand on loopback, 400 cycles each after the start-up
TEST(Realtime, HardwareAdaptersAndSimServerAllocateNothing) {
  using namespace grindforce::runtime;
  const auto dir = std::filesystem::temp_directory_path() / "grindforce-realtime-adapters";
  std::filesystem::create_directories(dir);
  GravityIdentification calibration;
  calibration.params = GravityParams::paper();
  std::ofstream(dir / "calib.yaml") << io::calibration_yaml(calibration);
  sim::Scenario scenario = sim::load_scenario("paper-6.3-curvature");
  scenario.sensor.gravity.enabled = true;
  scenario.sensor.gravity.compensation = sim::GravityCorrection::none;
  RuntimeConfig c;
  c.realtime = false;
  c.duration = 1.0;
  c.calibration = (dir / "calib.yaml").string();
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.robot.protocol = RobotProtocol::kuka_rsi;
  UdpSocket sensor(Endpoint{"127.0.0.1", 0}), robot(Endpoint{"127.0.0.1", 0});
  UdpSocket sim_sensor(Endpoint{"127.0.0.1", 0}), sim_robot(Endpoint{"127.0.0.1", 0});
  c.sensor.local = {"127.0.0.1", sensor.local_port()};
  c.robot.local = {"127.0.0.1", robot.local_port()};
  c.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
  c.robot.remote = {"127.0.0.1", sim_robot.local_port()};
  simserver::SimServer server(c, scenario, simserver::make_sim_plant(scenario), std::move(sim_sensor),
                              std::move(sim_robot));
  RuntimeLoop loop(c, simserver::runtime_params(scenario, c.controller), make_sensor_link(c.sensor, std::move(sensor)),
                   make_robot_link(c.robot, scenario.x_start(), std::move(robot)));
  TraceWriter writer((dir / "trace.csv").string());
  loop.set_writer(&writer);
  // start-up with the server running on its own: the RDT request, the robot's first messages
  std::atomic<bool> stop{false};
  std::thread plant([&] { server.run(&stop); });
  const std::string missing = loop.wait_for_hardware();
  stop.store(true);
  plant.join();
  ASSERT_EQ(missing, "");
  const long n = allocations_in([&] {
    for (int k = 0; k < 400; ++k) {
      server.cycle(monotonic_ns());
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      loop.cycle(monotonic_ns());
    }
  });
  writer.close();
  std::filesystem::remove_all(dir);
  EXPECT_EQ(n, 0);
  EXPECT_GT(loop.stats().sensor_packets.received, 300u);
  EXPECT_GT(loop.stats().robot_packets.received, 80u);
  EXPECT_GT(server.commands(), 80u);
  EXPECT_TRUE(std::isfinite(loop.f_measured()));
}

#ifdef GRINDFORCE_WITH_MUJOCO
// MuJoCo's own allocator (mju_malloc, which mj_makeData and any scratch allocation go through),
// counted like operator new; 64-byte aligned as MuJoCo's default
std::atomic<long> mujoco_allocations{0};
void* counted_mujoco_malloc(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) mujoco_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::aligned_alloc(64, (size + 63) / 64 * 64);
}
void mujoco_free(void* p) { std::free(p); }

// 1000 samples of the arm loop allocate nothing, neither in C++ nor through MuJoCo: the plant's
// step_axis and step_pose (IK, mj_step2/mj_step1, the contact, the thin wall, the patch) with the
// gravity compensation and the DPAVIC step; the counters see the plant's construction allocate
TEST(Realtime, PandaPlantStepAllocatesNothing) {
  mju_user_malloc = counted_mujoco_malloc;
  mju_user_free = mujoco_free;
  mujoco_allocations = 0;
  const sim::Scenario s = sim::load_scenario("panda-6.4-grinding", {{"plant.environment.patch.enabled", "true"},
                                                                    {"plant.environment.patch.start", "0.005"}});
  std::unique_ptr<sim::PandaPlant> plant;
  const long setup = allocations_in([&] { plant = std::make_unique<sim::PandaPlant>(s); });
  EXPECT_GT(setup, 0);
  EXPECT_GT(mujoco_allocations.load(), 0);
  GravityCompensator compensator;
  compensator.configure(plant->calibrate(1).params);
  ImpedanceParams params = s.find_controller("dpavic")->params;
  params.ts = s.sample_time;
  ImpedanceController controller;
  controller.configure(params);
  sim::PandaPlantSample out = plant->rest_sample();
  mujoco_allocations = 0;
  const long n = allocations_in([&] {
    for (int k = 0; k < 1000; ++k) {
      Wrench contact;
      (void)compensator.compensate(out.sensor_orientation, out.wrench, contact);
      (void)controller.step(5.0, -contact.force.z());
      const double x_command = -s.plant.gap + controller.command_offset();
      if (k % 2 == 0) {
        plant->step_axis(x_command, out);
      } else {
        Eigen::Vector3d p;
        Eigen::Quaterniond R;
        plant->command_pose(plant->time(), x_command, p, R);
        plant->step_pose(p, R, out);
      }
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(mujoco_allocations.load(), 0);
  EXPECT_GT(out.f_contact, 1.0);
  EXPECT_GT(plant->thin_wall().deflection(), 0.0);
}
#endif

}  // namespace
}  // namespace grindforce
