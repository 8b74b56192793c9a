// interoperability with stock peers, scripted on loopback as libfranka's tests script a robot: an
// ATI Net F/T RDT client as the common Python and ROS drivers behave (an ephemeral source port),
// a KUKA KR C4 that sends RSI from a port of its own choosing with the messages ROS-Industrial's
// RSI simulator builds, and the sim-server's peers taking such clients
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols.hpp"
#include "grindforce/runtime/protocols/ati_rdt/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/codec.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/peer.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

using test::waiting;

// the bytes of a text
std::span<const std::uint8_t> bytes_of(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

// an RDT request
std::array<std::uint8_t, kRdtRequestSize> rdt_request(RdtCommand command, std::uint32_t count = 0) {
  std::array<std::uint8_t, kRdtRequestSize> bytes{};
  encode(RdtRequest{command, count}, bytes);
  return bytes;
}

// the sim-server's Net F/T answers the request's source, as the sensor does: a client asking from
// an ephemeral port (not sensor.local) gets the stream there, in counts, until it asks to stop
TEST(Interop, SimServerRdtAnswersAnEphemeralClient) {
  RuntimeConfig c = test::cycle_config();
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.sensor.local = {"127.0.0.1", 49998};  // the configured controller, which never asks
  c.server.max_duration = 30.0;
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  UdpSocket sensor(Endpoint{"127.0.0.1", 0}), robot(Endpoint{"127.0.0.1", 0});
  const sockaddr_in sensor_address = Endpoint{"127.0.0.1", sensor.local_port()}.to_sockaddr();
  simserver::SimServer server(c, scenario, simserver::make_sim_plant(scenario), std::move(sensor), std::move(robot));
  std::atomic<bool> stop{false};
  std::thread plant([&] { server.run(&stop); });
  // the client: start, read until the stream begins (a loaded machine may run the server's thread
  // late) and then for 100 ms, stop, drain what was in flight
  UdpSocket client(Endpoint{"127.0.0.1", 0});
  client.send_to(rdt_request(RdtCommand::start_realtime), sensor_address);
  std::vector<std::vector<std::uint8_t>> streamed;
  for (int k = 0; k < 100 && streamed.empty(); ++k) streamed = waiting(client, std::chrono::milliseconds(20));
  for (auto& d : waiting(client, std::chrono::milliseconds(100))) streamed.push_back(std::move(d));
  client.send_to(rdt_request(RdtCommand::stop), sensor_address);
  for (int k = 0; k < 50; ++k)
    if (waiting(client, std::chrono::milliseconds(20)).empty()) break;  // drained: 20 ms brought nothing
  const auto after = waiting(client, std::chrono::milliseconds(50));
  stop.store(true);
  plant.join();
  ASSERT_GT(streamed.size(), 20u);
  std::uint32_t previous = 0;
  for (std::size_t i = 0; i < streamed.size(); ++i) {
    RdtRecord r;
    ASSERT_EQ(decode(streamed[i], r), DecodeResult::ok);
    EXPECT_EQ(r.status, 0u);
    if (i > 0) {
      EXPECT_EQ(r.rdt_sequence, previous + 1);
    }
    previous = r.rdt_sequence;
  }
  EXPECT_TRUE(after.empty());
  EXPECT_EQ(server.dropped(), 0u);
}

// a sim-server robot of `protocol` on an ephemeral port, talking to a controller socket of the test's
struct SimRobotRig {
  explicit SimRobotRig(RobotProtocol protocol) {
    RuntimeConfig c = test::cycle_config();
    c.robot.protocol = protocol;
    c.robot.local = {"127.0.0.1", controller.local_port()};
    UdpSocket socket(Endpoint{"127.0.0.1", 0});
    address = Endpoint{"127.0.0.1", socket.local_port()}.to_sockaddr();
    robot = robot_protocol(protocol).make_peer(c, 0.001, -0.002, std::move(socket));
  }
  UdpSocket controller{Endpoint{"127.0.0.1", 0}};  // the controller (robot.local)
  sockaddr_in address{};                           // where the robot listens
  std::unique_ptr<RobotPeer> robot;                // the sim-server's robot
};

// the sim-server's RSI robot takes RKorr only: an answer's AK is counted and never applied
TEST(Interop, SimRsiRobotIgnoresAxisCorrections) {
  SimRobotRig rig(RobotProtocol::kuka_rsi);
  UdpSocket& controller = rig.controller;
  const sockaddr_in robot_address = rig.address;
  RobotPeer* robot = rig.robot.get();
  PlantSample sample;
  PlantCommand command;
  command.x_command = -0.002;
  // an answer with both: the RKorr is applied, the AK counted
  const auto answer = [&](const std::string& corrections) {
    const auto got = waiting(controller);
    ASSERT_EQ(got.size(), 1u);
    RsiRobotMessage m;
    ASSERT_EQ(decode(got[0], m), DecodeResult::ok);
    controller.send_to(bytes_of("<Sen Type=\"ImFree\">" + corrections + "<IPOC>" + std::to_string(m.ipoc) +
                                "</IPOC></Sen>"),
                       robot_address);
    test::settle();
  };
  robot->publish(0, sample);
  answer(R"(<RKorr X="0" Y="0" Z="-1.0" A="0" B="0" C="0"/><AK A1="5" A2="0" A3="0" A4="0" A5="0" A6="0"/>)");
  EXPECT_EQ(robot->take_commands(sample, command), 1u);
  EXPECT_NEAR(command.x_command, -0.001, 1e-12);
  EXPECT_EQ(kuka_rsi_diagnostics(*robot).ak_ignored, 1u);
  // an answer with axis corrections only: on time, nothing moves
  robot->publish(4, sample);
  answer(R"(<AK A1="5" A2="0" A3="0" A4="0" A5="0" A6="0"/>)");
  EXPECT_EQ(robot->take_commands(sample, command), 0u);
  EXPECT_NEAR(command.x_command, -0.001, 1e-12);
  EXPECT_EQ(kuka_rsi_diagnostics(*robot).ak_ignored, 2u);
  robot->publish(8, sample);
  EXPECT_EQ(kuka_rsi_diagnostics(*robot).late, 0u);
}

// the sim-server's robots talk only to the configured controller, so their sockets are connected
// to it: a stranger's flood (three polls' worth, ahead of the real answer) is dropped by the
// kernel, never counted and never pushes the controller's datagram out of a poll
TEST(Interop, SimServerRobotsDropAStrangersFloodInTheKernel) {
  UdpSocket stranger(Endpoint{"127.0.0.1", 0});
  const auto flood = [&](const sockaddr_in& to) {
    const std::string garbage(40, 'x');
    for (int k = 0; k < 3 * kMaxDatagramsPerPoll; ++k) stranger.send_to(bytes_of(garbage), to);
  };
  PlantSample sample;
  // the RSI robot: its message answered behind the flood
  SimRobotRig rsi(RobotProtocol::kuka_rsi);
  PlantCommand rsi_command;
  rsi.robot->publish(0, sample);
  const auto got = waiting(rsi.controller);
  ASSERT_EQ(got.size(), 1u);
  RsiRobotMessage m;
  ASSERT_EQ(decode(got[0], m), DecodeResult::ok);
  flood(rsi.address);
  rsi.controller.send_to(bytes_of(
                             "<Sen Type=\"ImFree\"><RKorr X=\"0\" Y=\"0\" Z=\"-1.0\" A=\"0\" B=\"0\" C=\"0\"/><IPOC>" +
                             std::to_string(m.ipoc) + "</IPOC></Sen>"),
                         rsi.address);
  test::settle();
  EXPECT_EQ(rsi.robot->take_commands(sample, rsi_command), 1u);
  EXPECT_NEAR(rsi_command.x_command, -0.001, 1e-12);
  EXPECT_EQ(rsi.robot->dropped(), 0u);
  // the grindforce robot: the command behind the flood applied and answered
  SimRobotRig own(RobotProtocol::grindforce);
  flood(own.address);
  CommandPacket packet;
  packet.sequence = 1;
  packet.x_command = -0.001;
  std::array<std::uint8_t, kCommandSize> bytes{};
  encode(packet, bytes);
  own.controller.send_to(bytes, own.address);
  test::settle();
  PlantCommand command;
  EXPECT_EQ(own.robot->take_commands(sample, command), 1u);
  EXPECT_NEAR(command.x_command, -0.001, 1e-12);
  EXPECT_EQ(own.robot->dropped(), 0u);
  own.robot->publish(0, sample);                  // the cycle's answer, after its step
  EXPECT_EQ(waiting(own.controller).size(), 1u);  // the state answering it
}

// a KR C4 as ROS-Industrial's RSI simulator builds its messages (RIst, RSol, AIPos, ASPos, the
// manual's empty Delay, IPOC), sent every 4 ms from an ephemeral port that the PC's config does
// not name; a Net F/T that answers the request's source; a stranger on another address sending
// <Rob> too. 3 s of the runtime: every robot message answered at its source, echoing its IPOC,
// with the configured Sen Type (an answer that a stalled cycle sent after the next message is late,
// not wrong); the stranger's counted foreign, never answered; the 1-D contact
// the two scripts make (300 N/m, 2 mm away) pressed at 5 N
TEST(Interop, StockKrC4AndNetFtOnEphemeralPorts) {
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  RuntimeConfig c = test::cycle_config();
  c.duration = 3.0;
  c.startup_timeout = 10.0;
  c.sensor_timeout_ms = 100.0;  // a test process is not real-time: tolerate a VM's stall
  c.robot_timeout_ms = 200.0;
  c.sensor.protocol = SensorProtocol::ati_rdt;
  c.robot.protocol = RobotProtocol::kuka_rsi;
  c.robot.settings.get<KukaRsiSettings>().sen_type = "RSI_Grind";
  UdpSocket sensor_link(Endpoint{"127.0.0.1", 0}), robot_link(Endpoint{"127.0.0.1", 0});
  UdpSocket netft(Endpoint{"127.0.0.1", 0}), krc4(Endpoint{"127.0.0.1", 0}), stranger(Endpoint{"127.0.0.2", 0});
  c.sensor.local = {"127.0.0.1", sensor_link.local_port()};
  c.robot.local = {"127.0.0.1", robot_link.local_port()};
  c.sensor.remote = {"127.0.0.1", netft.local_port()};
  c.robot.remote = {"127.0.0.1", 49997};  // the robot's address; its port is not where it sends from
  const sockaddr_in pc = Endpoint{"127.0.0.1", robot_link.local_port()}.to_sockaddr();
  RuntimeLoop loop(c, simserver::runtime_params(scenario, "dpavic"), make_sensor_link(c.sensor, std::move(sensor_link)),
                   make_robot_link(c.robot, scenario.x_start(), std::move(robot_link)));
  std::atomic<bool> done{false};
  std::atomic<double> x{scenario.x_start()};  // where the robot is along the force axis [m]
  // the Net F/T: streams to whoever asked, 1 kHz, f = 300 N/m into the surface
  std::thread sensor_thread([&] {
    std::array<std::uint8_t, 64> buffer{};
    sockaddr_in client{};
    bool streaming = false;
    std::uint32_t sequence = 0;
    while (!done.load()) {
      sockaddr_in from{};
      for (long n; (n = netft.receive(buffer, from)) >= 0;) {
        RdtRequest r;
        if (decode(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)), r) != DecodeResult::ok)
          continue;
        streaming = r.command == RdtCommand::start_realtime;
        client = from;
      }
      if (streaming) {
        RdtRecord record;
        record.rdt_sequence = sequence++;
        record.counts = rdt_counts({0.0, 0.0, -300.0 * std::max(0.0, x.load()), 0.0, 0.0, 0.0}, 1e6, 1e6);
        std::array<std::uint8_t, kRdtRecordSize> bytes{};
        encode(record, bytes);
        netft.send_to(bytes, client);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  // the KR C4: a message every 4 ms, the answer to the last one taken before the next
  int sent = 0, answered = 0, late = 0, wrong = 0, stranger_sent = 0;
  std::thread robot_thread([&] {
    constexpr std::uint64_t first_ipoc = 4208163213;
    std::uint64_t ipoc = first_ipoc - 1;
    std::array<std::uint8_t, 4096> buffer{};
    for (int tick = 0; !done.load(); ++tick) {
      const double z = 200.0 - 1000.0 * (x.load() - scenario.x_start());
      const std::string rob =
          "<Rob Type=\"KUKA\"><RIst X=\"400.0\" Y=\"0.0\" Z=\"" + std::to_string(z) +
          "\" A=\"0.0\" B=\"0.0\" C=\"180.0\"/><RSol X=\"400.0\" Y=\"0.0\" Z=\"200.0\" A=\"0.0\" B=\"0.0\" "
          "C=\"180.0\"/><AIPos A1=\"0.0\" A2=\"-90.0\" A3=\"90.0\" A4=\"0.0\" A5=\"90.0\" A6=\"0.0\"/><ASPos "
          "A1=\"0.0\" A2=\"-90.0\" A3=\"90.0\" A4=\"0.0\" A5=\"90.0\" A6=\"0.0\"/><Delay D=\"\"/><IPOC>" +
          std::to_string(++ipoc) + "</IPOC></Rob>";
      krc4.send_to(bytes_of(rob), pc);
      ++sent;
      if (tick % 10 == 0) {
        stranger.send_to(bytes_of(rob), pc);
        ++stranger_sent;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
      sockaddr_in from{};
      for (long n; (n = krc4.receive(buffer, from)) >= 0;) {
        const std::span<const std::uint8_t> datagram(buffer.data(), static_cast<std::size_t>(n));
        RsiSensorMessage m;
        const std::string text(datagram.begin(), datagram.end());
        if (decode(datagram, m) != DecodeResult::ok || m.ipoc < first_ipoc || m.ipoc > ipoc ||
            text.rfind("<Sen Type=\"RSI_Grind\">", 0) != 0) {
          ++wrong;
          continue;
        }
        // an answer to an earlier message (the runtime's cycle stalled past this one's 4 ms): a KR C4
        // drops it as late, as it does here
        if (m.ipoc != ipoc) {
          ++late;
          continue;
        }
        ++answered;
        x.store(scenario.x_start() - m.rkorr[2] * 1e-3);
      }
    }
  });
  const std::string missing = loop.wait_for_hardware();
  const int sent_before = sent;
  const int stranger_before = stranger_sent;
  const RunStats s = missing.empty() ? loop.run() : RunStats{};
  const int sent_during = sent - sent_before;
  const int stranger_during = stranger_sent - stranger_before;
  done.store(true);
  sensor_thread.join();
  robot_thread.join();
  ASSERT_EQ(missing, "");
  std::printf("%s", stats_text(s).c_str());
  EXPECT_EQ(s.fault, FaultCause::none) << stats_text(s);
  EXPECT_EQ(wrong, 0);
  // a message in flight at either end is not answered, nor the odd one a loaded machine's late cycle
  // misses (its answer late, dropped): at most 1 % of them
  EXPECT_LE(late, sent / 100);
  EXPECT_GE(answered, sent - 3 - sent / 100);
  EXPECT_NEAR(static_cast<double>(s.robot_packets.received), sent_during, 3.0);
  EXPECT_NEAR(static_cast<double>(s.robot_packets.foreign), stranger_during, 2.0);
  EXPECT_GT(s.robot_packets.foreign, 0u);
  EXPECT_EQ(s.robot_packets.malformed, 0u);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.3);
}

}  // namespace
}  // namespace grindforce::runtime
