// a new robot protocol through its own folder and one row: the config reader, the sim-server and the
// loop take it without an edit (docs/runtime.md, "Adding a protocol")
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/protocols.hpp"
#include "grindforce/runtime/trace_writer.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "grindforce/simserver/sim_server.hpp"
#include "runtime/echo_robot/echo_robot.hpp"
#include "support/runtime_rig.hpp"
#include "support/test_support.hpp"

namespace grindforce {
namespace {

using namespace runtime;

// the message a config is refused with
std::string refusal(const std::string& yaml) {
  try {
    parse_runtime_config(yaml, "cell.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// the row is found by its name, and its own key is read (and checked) by its hook
TEST(EchoRobot, ItsRowAndItsConfigKeyNeedNoSharedEdit) {
  const RobotProtocol echo = test::register_echo_robot();
  EXPECT_EQ(robot_protocol_named("echo"), echo);
  EXPECT_EQ(robot_protocol_names(), "grindforce, kuka-rsi, echo");
  EXPECT_EQ(test::register_echo_robot(), echo);
  const RuntimeConfig c = parse_runtime_config("robot: {protocol: echo}\nsim_server: {echo_period: 3}\n", "cell.yaml");
  EXPECT_EQ(c.robot.protocol, echo);
  EXPECT_EQ(c.server.settings.get<test::EchoSimSettings>().period, 3);
  // the shared reader's refusals, with the row's words
  const std::string period = refusal("sim_server: {echo_period: 0}\n");
  EXPECT_NE(period.find("sim_server.echo_period"), std::string::npos) << period;
  EXPECT_NE(period.find("0 is outside [1, 100]"), std::string::npos) << period;
  EXPECT_EQ(refusal("robot: {protocol: echo, command: pose}\n"),
            "cell.yaml:1: key 'robot.command': pose is not available with echo (it echoes positions only)");
  EXPECT_THROW(register_robot_protocol(robot_protocol(echo)), std::invalid_argument);
}

// the sim-server plays it and the loop controls through it, to the force the 1-D cell settles at
TEST(EchoRobot, RunsACellThroughTheSimServer) {
  test::register_echo_robot();
  RuntimeConfig config = parse_runtime_config("robot: {protocol: echo}\nsim_server: {echo_period: 1}\n", "cell.yaml");
  const sim::Scenario scenario = sim::load_scenario("paper-6.1-flat");
  config.realtime = false;
  config.startup_timeout = 20.0;
  test::tolerate_stalls(config);
  config.server.idle_timeout = 0.5;
  UdpSocket sensor(Endpoint{"127.0.0.1", 0}), robot(Endpoint{"127.0.0.1", 0});
  UdpSocket sim_sensor(Endpoint{"127.0.0.1", 0}), sim_robot(Endpoint{"127.0.0.1", 0});
  config.sensor.local = {"127.0.0.1", sensor.local_port()};
  config.robot.local = {"127.0.0.1", robot.local_port()};
  config.sensor.remote = {"127.0.0.1", sim_sensor.local_port()};
  config.robot.remote = {"127.0.0.1", sim_robot.local_port()};
  simserver::SimServer server(config, scenario, simserver::make_sim_plant(scenario), std::move(sim_sensor),
                              std::move(sim_robot));
  RuntimeLoop loop(config, simserver::runtime_params(scenario, config.controller),
                   make_sensor_link(config.sensor, std::move(sensor)),
                   make_robot_link(config.robot, scenario.x_start(), std::move(robot)));
  // the whole run, logged to a temporary directory
  test::TempDir dir("gf-echo-");
  TraceWriter writer((dir.path() / "trace.csv").string());
  loop.set_writer(&writer);
  std::atomic<bool> stop{false};
  std::thread plant([&] { server.run(&stop); });
  const std::string missing = loop.wait_for_hardware();
  RunStats s;
  if (missing.empty()) s = loop.run();
  stop.store(true);
  plant.join();
  writer.close();
  loop.set_writer(nullptr);
  ASSERT_EQ(missing, "");
  EXPECT_EQ(s.fault, FaultCause::none);
  EXPECT_NEAR(s.f_measured_final_mean, 5.0, 0.1);
  EXPECT_GT(s.robot_packets.received, 1500u);
  EXPECT_NE(server.robot_summary().find("echo reports"), std::string::npos) << server.robot_summary();
}

}  // namespace
}  // namespace grindforce
