// the runtime's hardware adapters cycle by cycle against scripted hardware on loopback: ATI RDT,
// KUKA RSI, pose commands and the weight compensation in the loop
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"
#include "grindforce/runtime/protocols/ati_rdt/config.hpp"
#include "grindforce/runtime/protocols/grindforce/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/link.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

using test::waiting;

using Rig = test::RuntimeRig;

// an RDT record of `fz` [N] at 1e6 counts per N
void send_rdt(Rig& r, std::uint32_t sequence, double fz, std::uint32_t status = 0) {
  RdtRecord record;
  record.rdt_sequence = sequence;
  record.status = status;
  record.counts = rdt_counts({0.0, 0.0, fz, 0.0, 0.0, 0.0}, 1e6, 1e6);
  std::array<std::uint8_t, kRdtRecordSize> bytes{};
  encode(record, bytes);
  r.hardware.send_to(bytes, r.sensor_address());
}

// ATI RDT: start() asks for endless high-speed streaming; records in counts become newtons with
// the configured scale and the pressing sign; stop() asks it to stop
TEST(SensorLinks, AtiRdtStreamsInCounts) {
  RuntimeConfig c = test::cycle_config();
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.sensor.settings.get<AtiRdtSettings>().counts_per_force = 1e6;
  Rig r(c);
  UdpSocket sensor(Endpoint{"127.0.0.1", 0});
  auto link = make_sensor_link(r.config.sensor, std::move(sensor));
  link->start();
  auto got = r.received();
  ASSERT_EQ(got.size(), 1u);
  RdtRequest request;
  ASSERT_EQ(decode(got[0], request), DecodeResult::ok);
  EXPECT_EQ(request.command, RdtCommand::start_realtime);
  EXPECT_EQ(request.sample_count, 0u);
  link->stop();
  got = r.received();
  ASSERT_EQ(got.size(), 1u);
  ASSERT_EQ(decode(got[0], request), DecodeResult::ok);
  EXPECT_EQ(request.command, RdtCommand::stop);
  // through the loop: -2.5 N on the sensor's z is 2.5 N of pressing
  send_rdt(r, 7, -2.5);
  r.cycle();
  EXPECT_DOUBLE_EQ(r.loop->f_measured(), 2.5);
  send_rdt(r, 9, -3.0);
  r.cycle();
  EXPECT_DOUBLE_EQ(r.loop->f_measured(), 3.0);
  EXPECT_EQ(r.loop->stats().sensor_packets.lost, 1u);
  EXPECT_EQ(r.loop->supervisor().state(), SafetyState::active);
  // a nonzero status word is a sensor error: retract at once
  send_rdt(r, 10, -3.0, 0x80000000u);
  r.cycle();
  EXPECT_EQ(r.loop->supervisor().cause(), FaultCause::sensor_status);
  EXPECT_EQ(r.loop->supervisor().state(), SafetyState::retract);
}

// a grindforce wrench record is not an RDT record: malformed, never used
TEST(SensorLinks, AtiRdtRejectsOtherRecords) {
  RuntimeConfig c = test::cycle_config();
  c.sensor.protocol = SensorProtocol::ati_rdt;
  Rig r(c);
  r.send_force(1, 80.0);
  r.cycle();
  EXPECT_EQ(r.loop->stats().sensor_packets.malformed, 1u);
  EXPECT_EQ(r.loop->stats().sensor_packets.received, 0u);
  EXPECT_EQ(r.loop->supervisor().state(), SafetyState::active);
}

// KUKA RSI: each robot message is answered once, in the cycle that takes it, with its IPOC and
// the command as a correction along rsi_axis in mm; a cycle without a message sends nothing; an
// IPOC that is not newer is late and not answered
TEST(RobotLinks, KukaRsiAnswersEachMessageOnce) {
  RuntimeConfig c = test::cycle_config();
  c.robot.protocol = RobotProtocol::kuka_rsi;
  Rig r(c);
  const auto send_rob = [&](std::uint64_t ipoc, double z_mm) {
    RsiRobotMessage m;
    m.rist = {400.0, 0.0, z_mm, 0.0, 0.0, 180.0};
    m.ipoc = ipoc;
    std::array<char, kRsiMaxMessage> text{};
    const std::size_t n = encode(m, text);
    r.hardware.send_to(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), n),
                       r.robot_address());
  };
  for (std::uint32_t k = 0; k < 20; ++k) {
    r.send_force(k, 1.0);
    if (k % 4 == 0) send_rob(1000 + k, 200.0);
    r.cycle();
    const auto got = r.received();
    if (k % 4 != 0) {
      EXPECT_TRUE(got.empty()) << k;
      continue;
    }
    ASSERT_EQ(got.size(), 1u) << k;
    RsiSensorMessage answer;
    ASSERT_EQ(decode(got[0], answer), DecodeResult::ok);
    EXPECT_EQ(answer.ipoc, 1000u + k);
    // pressing along -z: the correction is -1000 * (x_command - x_reference) in Z, 4 decimals on the wire
    EXPECT_NEAR(answer.rkorr[2], -1000.0 * (r.loop->x_command() - r.loop->x_reference()), 1e-4);
    EXPECT_EQ(answer.rkorr[0], 0.0);
    EXPECT_EQ(answer.rkorr[1], 0.0);
  }
  EXPECT_NE(r.loop->x_command(), r.loop->x_reference());
  send_rob(1000, 200.0);
  r.cycle();
  EXPECT_TRUE(r.received().empty());
  EXPECT_EQ(r.loop->stats().robot_packets.late, 1u);
  EXPECT_EQ(r.loop->stats().robot_packets.received, 5u);
}

// KUKA's A B C are Rz(A) Ry(B) Rx(C), and back
TEST(RobotLinks, KukaAbcRoundTrip) {
  const Eigen::Quaterniond q = kuka_abc_to_quaternion(30.0, -20.0, 170.0);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(30.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-20.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(170.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-12);
  const Eigen::Vector3d abc = quaternion_to_kuka_abc(q);
  EXPECT_NEAR(abc.x(), 30.0, 1e-9);
  EXPECT_NEAR(abc.y(), -20.0, 1e-9);
  EXPECT_NEAR(abc.z(), 170.0, 1e-9);
}

// a fixed pose reference: the TCP at (0.5, 0, 0.3 - x), pointing down
struct StraightDown final : PoseReference {
  void pose(double, double x, Eigen::Vector3d& p, Eigen::Quaterniond& q) const noexcept override {
    p = Eigen::Vector3d(0.5, 0.0, 0.3 - x);
    q = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  }
};

// pose mode: every cycle sends a GFPP record with the reference's pose for the command
TEST(RobotLinks, PoseModeSendsThePose) {
  RuntimeConfig c = test::cycle_config();
  c.robot.command = CommandMode::pose;
  EXPECT_THROW(Rig{c}, std::invalid_argument);
  Rig r(c, std::make_unique<StraightDown>());
  r.send_force(0, 1.0);
  r.cycle();
  const auto got = r.received();
  ASSERT_EQ(got.size(), 1u);
  PoseCommandPacket p;
  ASSERT_EQ(decode(got[0], p), DecodeResult::ok);
  EXPECT_EQ(p.x_command, r.loop->x_command());
  EXPECT_DOUBLE_EQ(p.position[2], 0.3 - r.loop->x_command());
  EXPECT_NEAR(std::abs(p.orientation[1]), 1.0, 1e-12);
}

// the weight in the loop: with a calibration, the tool's weight and drift at the orientation the
// robot reports are removed (exact parameters: to 1e-9 N); before any pose the loop cannot
// compensate and retracts; without a calibration the weight stays in the force
TEST(Gravity, CompensatedAtTheReportedOrientation) {
  test::TempDir dir("gf-links-");
  GravityIdentification calibration;
  calibration.params = GravityParams::paper();
  test::write_bytes(dir.path() / "calib.yaml", io::calibration_yaml(calibration));
  RuntimeConfig c = test::cycle_config();
  c.calibration = (dir.path() / "calib.yaml").string();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const Wrench g = gravity_wrench(GravityParams::paper(), q);
  const std::array<double, 6> raw{g.force.x(), g.force.y(), g.force.z() - 4.0, g.torque.x(), g.torque.y(), g.torque.z()};
  {
    Rig r(c);
    r.send_state(0, q);
    r.send_wrench(0, raw);
    r.cycle();
    EXPECT_NEAR(r.loop->f_measured(), 4.0, 1e-9);
    EXPECT_EQ(r.loop->supervisor().state(), SafetyState::active);
  }
  {
    Rig r(c);
    r.send_wrench(0, raw);
    r.cycle();
    EXPECT_TRUE(std::isnan(r.loop->f_measured()));
    EXPECT_EQ(r.loop->supervisor().state(), SafetyState::retract);
  }
  {
    Rig r(test::cycle_config());
    r.send_state(0, q);
    r.send_wrench(0, raw);
    r.cycle();
    EXPECT_GT(std::abs(r.loop->f_measured() - 4.0), 1.0);
  }
  c.calibration = (dir.path() / "missing.yaml").string();
  EXPECT_THROW(Rig{c}, std::invalid_argument);
}

// a robot whose state reports an error: the loop holds on that cycle (robot_status)
TEST(RobotLinks, RobotErrorHolds) {
  Rig r(test::cycle_config());
  const Eigen::Quaterniond down(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  for (std::uint32_t k = 0; k < 5; ++k) {
    r.send_state(k, down);
    r.send_force(k, 1.0);
    r.cycle();
  }
  EXPECT_EQ(r.loop->supervisor().state(), SafetyState::active);
  r.send_state(5, down, 3);
  r.send_force(5, 1.0);
  r.cycle();
  EXPECT_EQ(r.loop->supervisor().cause(), FaultCause::robot_status);
  EXPECT_EQ(r.loop->supervisor().state(), SafetyState::hold);
}

// a reference that moves along x with time, as a feed does
struct Feed final : PoseReference {
  void pose(double t, double x, Eigen::Vector3d& p, Eigen::Quaterniond& q) const noexcept override {
    p = Eigen::Vector3d(0.4 + 0.03 * t, 0.0, 0.2 - x);
    q = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  }
};

// after a fault the pose stops feeding along the path: holding and retracting, only the pressing
// coordinate moves
TEST(RobotLinks, PoseStopsFeedingOnAFault) {
  RuntimeConfig c = test::cycle_config();
  c.robot.command = CommandMode::pose;
  Rig r(c, std::make_unique<Feed>());
  const auto last_pose = [&] {
    PoseCommandPacket p;
    for (const auto& d : r.received()) EXPECT_EQ(decode(d, p), DecodeResult::ok);
    return p;
  };
  for (std::uint32_t k = 0; k < 50; ++k) {
    r.send_force(k, 1.0);
    r.cycle();
  }
  EXPECT_NEAR(last_pose().position[0], 0.4 + 0.03 * 0.049, 1e-12);
  r.send_force(50, 150.0);
  r.cycle();
  ASSERT_EQ(r.loop->supervisor().state(), SafetyState::retract);
  const double x_at_fault = last_pose().position[0];
  for (std::uint32_t k = 51; k < 80; ++k) {
    r.send_force(k, 1.0);
    r.cycle();
  }
  const PoseCommandPacket later = last_pose();
  EXPECT_EQ(later.position[0], x_at_fault);
  EXPECT_GT(later.position[2], 0.2 - r.loop->x_reference());  // retracting: away from the surface
}

// RSI's latency is each answer's own: the time from the poll that took the message to the
// answer, recorded in the cycle that answers, and nothing in a cycle without a message
TEST(RobotLinks, KukaRsiLatencyIsTheAnswersOwn) {
  RuntimeConfig c = test::cycle_config();
  c.robot.protocol = RobotProtocol::kuka_rsi;
  UdpSocket hardware(Endpoint{"127.0.0.1", 0});
  c.robot.remote = {"127.0.0.1", hardware.local_port()};
  UdpSocket socket(Endpoint{"127.0.0.1", 0});
  const sockaddr_in link_address = Endpoint{"127.0.0.1", socket.local_port()}.to_sockaddr();
  auto link = make_robot_link(c.robot, -0.002, std::move(socket));
  RobotFeedback feedback;
  RobotCommand command;
  command.x_command = -0.001;
  EXPECT_EQ(link->send(command), -1);  // no message yet: nothing to answer
  RsiRobotMessage m;
  m.ipoc = 77;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  hardware.send_to(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), n), link_address);
  test::settle();
  ASSERT_TRUE(link->poll(feedback));
  EXPECT_EQ(feedback.latency_ns, -1);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const std::int64_t latency = link->send(command);
  EXPECT_GE(latency, 2'000'000);
  EXPECT_LT(latency, 500'000'000);
  EXPECT_EQ(link->send(command), -1);  // answered once
}

// a <Rob> message with IPOC `ipoc`, as text on the wire
std::vector<std::uint8_t> rob_message(std::uint64_t ipoc) {
  RsiRobotMessage m;
  m.rist = {400.0, 0.0, 200.0, 0.0, 0.0, 180.0};
  m.ipoc = ipoc;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  return {text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n)};
}

// a KR C4 sends from a port the PC does not configure (and may change it): the link takes the
// configured address with any port, answers each message at its source with the configured Sen
// Type, and counts datagrams from another address as foreign (never answered)
TEST(RobotLinks, KukaRsiAnswersTheMessagesSource) {
  RuntimeConfig c = test::cycle_config();
  c.robot.protocol = RobotProtocol::kuka_rsi;
  c.robot.remote = {"127.0.0.1", 49999};  // not where the robot sends from
  c.robot.settings.get<KukaRsiSettings>().sen_type = "RSI_Grind";
  UdpSocket socket(Endpoint{"127.0.0.1", 0});
  const sockaddr_in link_address = Endpoint{"127.0.0.1", socket.local_port()}.to_sockaddr();
  auto link = make_robot_link(c.robot, -0.002, std::move(socket));
  UdpSocket first(Endpoint{"127.0.0.1", 0}), second(Endpoint{"127.0.0.1", 0}), stranger(Endpoint{"127.0.0.2", 0});
  RobotFeedback feedback;
  RobotCommand command;
  std::uint64_t ipoc = 100;
  for (UdpSocket* robot : {&first, &second, &first}) {
    robot->send_to(rob_message(++ipoc), link_address);
    test::settle();
    ASSERT_TRUE(link->poll(feedback));
    link->send(command);
    const auto got = waiting(*robot);
    ASSERT_EQ(got.size(), 1u);
    RsiSensorMessage answer;
    ASSERT_EQ(decode(got[0], answer), DecodeResult::ok);
    EXPECT_EQ(answer.ipoc, ipoc);
    EXPECT_EQ(std::string(got[0].begin(), got[0].begin() + 21), R"(<Sen Type="RSI_Grind")");
  }
  // another address: foreign, not answered
  stranger.send_to(rob_message(++ipoc), link_address);
  test::settle();
  EXPECT_FALSE(link->poll(feedback));
  EXPECT_EQ(link->send(command), -1);
  EXPECT_TRUE(waiting(stranger).empty());
  EXPECT_EQ(link->counters().received, 3u);
  EXPECT_EQ(link->counters().foreign, 1u);
}

// with robot.rsi_source_port set, only that port is the robot (the socket is connected to it)
TEST(RobotLinks, KukaRsiConfiguredSourcePortOnly) {
  RuntimeConfig c = test::cycle_config();
  c.robot.protocol = RobotProtocol::kuka_rsi;
  UdpSocket robot(Endpoint{"127.0.0.1", 0}), other(Endpoint{"127.0.0.1", 0});
  c.robot.remote = {"127.0.0.1", 49999};
  c.robot.settings.get<KukaRsiSettings>().source_port = robot.local_port();
  UdpSocket socket(Endpoint{"127.0.0.1", 0});
  const sockaddr_in link_address = Endpoint{"127.0.0.1", socket.local_port()}.to_sockaddr();
  auto link = make_robot_link(c.robot, -0.002, std::move(socket));
  RobotFeedback feedback;
  other.send_to(rob_message(5), link_address);
  test::settle();
  EXPECT_FALSE(link->poll(feedback));
  robot.send_to(rob_message(6), link_address);
  test::settle();
  ASSERT_TRUE(link->poll(feedback));
  link->send(RobotCommand{});
  EXPECT_EQ(waiting(robot).size(), 1u);
  EXPECT_TRUE(waiting(other).empty());
}

// a start-up without the robot's state says how many datagrams came from where
TEST(RobotLinks, NoStateSaysWhatCameFromWhere) {
  RuntimeConfig c = test::cycle_config();
  c.robot.protocol = RobotProtocol::kuka_rsi;
  c.startup_timeout = 0.2;
  Rig r(c);
  UdpSocket stranger(Endpoint{"127.0.0.2", 0});
  r.send_force(0, 0.0);
  for (std::uint64_t k = 0; k < 3; ++k) stranger.send_to(rob_message(10 + k), r.robot_address());
  const std::string missing = r.loop->wait_for_hardware();
  EXPECT_TRUE(test::has_all(missing, {"no state from the robot at 127.0.0.1 (port any)", "3 datagrams arrived",
                                      "3 from 127.0.0.2:" + std::to_string(stranger.local_port()) + " (foreign)",
                                      "0 accepted", "3 foreign"}))
      << missing;
}

// a flood of datagrams: one poll takes at most kMaxDatagramsPerPoll, the rest wait for the next
TEST(SensorLinks, AFloodIsTakenInBoundedBites) {
  Rig r(test::cycle_config());
  for (std::uint32_t k = 0; k < 100; ++k) r.send_force(k, 1.0);
  r.cycle();
  EXPECT_EQ(r.loop->stats().sensor_packets.received, static_cast<std::uint64_t>(kMaxDatagramsPerPoll));
  r.cycle();
  EXPECT_EQ(r.loop->stats().sensor_packets.received, 100u);
}

}  // namespace
}  // namespace grindforce::runtime
