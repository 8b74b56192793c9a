// the runtime's own parameters (`control:`), read without a scenario, and the one list of protocols
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <typeinfo>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/protocols.hpp"
#include "grindforce/runtime/protocols/ati_rdt/link.hpp"
#include "grindforce/runtime/protocols/ati_rdt/peer.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/link.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/peer.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/simserver/scenario_runtime.hpp"
#include "support/test_support.hpp"

namespace grindforce::runtime {
namespace {

using test::has_all;

// paper-6.1-flat's DPAVIC, written in a runtime config
const std::string kControl = R"(control:
  law: dpavic
  m: 1.0
  b: 5.0
  sigma: 0.003
  kp: 0.4
  kd: 0.1
  ki: 0.001
  r: 100.0
  h: 0.01
  adapt_from_contact: true
  contact_threshold: 0.1
  x_start: -0.002371
  force: {desired: 5.0}
)";

// the message of the config's refusal
std::string refusal(const std::string& yaml) {
  try {
    parse_runtime_config(yaml, "cell.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// a cell's config gives the law itself: exactly what the scenario's controller would give
TEST(RuntimeControl, ConfigSectionEqualsTheScenariosController) {
  const RuntimeConfig c = parse_runtime_config(kControl, "cell.yaml");
  ASSERT_TRUE(c.control.has_value());
  const RuntimeParams from_scenario = simserver::runtime_params(sim::load_scenario("paper-6.1-flat"), "dpavic");
  const RuntimeParams& p = *c.control;
  EXPECT_EQ(p.law.law, from_scenario.law.law);
  for (const LawParameter& f : kImpedanceParameters) EXPECT_EQ(p.law.*f.field, from_scenario.law.*f.field) << f.key;
  EXPECT_EQ(p.law.use_ntd, from_scenario.law.use_ntd);
  EXPECT_EQ(p.law.adapt_from_contact, from_scenario.law.adapt_from_contact);
  EXPECT_EQ(p.law.ts, from_scenario.law.ts);
  EXPECT_EQ(p.force.desired, from_scenario.force.desired);
  EXPECT_EQ(p.force.step_time, from_scenario.force.step_time);
  EXPECT_EQ(p.x_start, from_scenario.x_start);
}

// the shipped cell config carries the same law
TEST(RuntimeControl, ShippedCellConfigIsTheScenariosDpavic) {
  const RuntimeConfig c = load_runtime_config(std::string(GRINDFORCE_SOURCE_DIR) + "/configs/cell.yaml");
  ASSERT_TRUE(c.control.has_value());
  const RuntimeParams s = simserver::runtime_params(sim::load_scenario("paper-6.1-flat"), "dpavic");
  for (const LawParameter& f : kImpedanceParameters)
    if (f.key != "force_limit") {
      EXPECT_EQ(c.control->law.*f.field, s.law.*f.field) << f.key;
    }
  EXPECT_EQ(c.control->law.force_limit, 50.0);
  EXPECT_EQ(c.control->x_start, s.x_start);
}

// no section: the scenario's controller is used, as before
TEST(RuntimeControl, AbsentSectionLeavesTheScenario) {
  EXPECT_FALSE(parse_runtime_config("scenario: paper-6.1-flat\n", "cell.yaml").control.has_value());
}

// what the law needs is required, what it does not read is unknown, values are range-checked
TEST(RuntimeControl, BadSectionsNameTheKey) {
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "  kp: 0.4\n", "")), {"cell.yaml", "control.kp", "missing"}));
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "law: dpavic", "law: pid")),
                      {"control.law", "'pid' is not one of cic | avic | dpavic | admittance"}));
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "law: dpavic", "law: cic")), {"control.sigma", "unknown key"}));
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "sigma: 0.003", "sigma: 3")),
                      {"cell.yaml", "control.law.sigma = 3", "0 < sigma < 1"}));
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "x_start: -0.002371", "x_start: 5")), {"control.x_start = 5"}));
  EXPECT_TRUE(has_all(refusal(test::replaced(kControl, "{desired: 5.0}", "{desired: 5.0, step: 1}")),
                      {"control.force.step", "unknown key"}));
}

// every protocol is one row: its name read back, its link and its peer of the right kind
TEST(ProtocolList, EveryRowIsItsEnumeratorsAndBuildsItsLinkAndPeer) {
  RuntimeConfig c;
  c.sensor.local = {"127.0.0.1", 0};
  c.robot.local = {"127.0.0.1", 0};
  for (std::size_t i = 0; i < sensor_protocols().size(); ++i) {
    const SensorProtocolInfo& p = sensor_protocols()[i];
    EXPECT_EQ(static_cast<std::size_t>(p.protocol), i);
    EXPECT_EQ(&sensor_protocol(p.protocol), &p);
    EXPECT_EQ(sensor_protocol_named(p.name), p.protocol);
    EXPECT_EQ(to_string(p.protocol), p.name);
    c.sensor.protocol = p.protocol;
    const auto link = make_sensor_link(c.sensor);
    const auto peer = p.make_peer(c, UdpSocket(Endpoint{"127.0.0.1", 0}));
    const bool rdt = p.protocol == SensorProtocol::ati_rdt;
    EXPECT_EQ(rdt, dynamic_cast<AtiRdtSensorLink*>(link.get()) != nullptr) << p.name;
    EXPECT_EQ(rdt, dynamic_cast<AtiRdtSensorPeer*>(peer.get()) != nullptr) << p.name;
  }
  for (std::size_t i = 0; i < robot_protocols().size(); ++i) {
    const RobotProtocolInfo& p = robot_protocols()[i];
    EXPECT_EQ(static_cast<std::size_t>(p.protocol), i);
    EXPECT_EQ(&robot_protocol(p.protocol), &p);
    EXPECT_EQ(robot_protocol_named(p.name), p.protocol);
    c.robot.protocol = p.protocol;
    const auto link = make_robot_link(c.robot, -0.002);
    const auto peer = p.make_peer(c, 0.001, -0.002, UdpSocket(Endpoint{"127.0.0.1", 0}));
    const bool rsi = p.protocol == RobotProtocol::kuka_rsi;
    EXPECT_EQ(rsi, dynamic_cast<KukaRsiRobotLink*>(link.get()) != nullptr) << p.name;
    EXPECT_EQ(rsi, dynamic_cast<KukaRsiRobotPeer*>(peer.get()) != nullptr) << p.name;
    EXPECT_EQ(p.pose_commands, !rsi);
  }
  EXPECT_EQ(sensor_protocol_names(), "grindforce, ati-rdt");
  EXPECT_EQ(robot_protocol_names(), "grindforce, kuka-rsi");
}

// a key given twice is refused with the line that repeats it, at every level (yaml-cpp alone would
// silently take the first force_limit of two)
TEST(RuntimeConfigKeys, DuplicateKeysAreRefused) {
  EXPECT_TRUE(has_all(refusal("safety:\n  force_limit: 10\n  force_limit: 150\n"),
                      {"cell.yaml:3:", "key 'safety.force_limit'", "given twice (first on line 2)"}));
  EXPECT_TRUE(has_all(refusal("duration: 1\nduration: 2\n"), {"key 'duration'", "given twice"}));
  EXPECT_TRUE(has_all(refusal("safety:\n  hold_ms: 10\nsafety:\n  force_limit: 10\n"), {"key 'safety'", "given twice"}));
  EXPECT_TRUE(has_all(refusal(kControl + "  kp: 0.5\n"), {"key 'control.kp'", "given twice"}));
  EXPECT_EQ(parse_runtime_config("safety:\n  force_limit: 10\n", "cell.yaml").safety.force_limit, 10.0);
}

// the RSI keys: the robot's source port (0: any) and the answer's Sen Type, checked
TEST(RuntimeConfigKeys, RsiSourcePortAndSenType) {
  const RuntimeConfig d = parse_runtime_config("robot: {protocol: kuka-rsi}\n", "cell.yaml");
  EXPECT_EQ(d.robot.settings.get<KukaRsiSettings>().source_port, 0u);
  EXPECT_EQ(d.robot.settings.get<KukaRsiSettings>().sen_type, "ImFree");
  const RuntimeConfig c =
      parse_runtime_config("robot: {protocol: kuka-rsi, rsi_source_port: 6008, rsi_sen_type: RSI_Sensor}\n", "cell.yaml");
  EXPECT_EQ(c.robot.settings.get<KukaRsiSettings>().source_port, 6008u);
  EXPECT_EQ(c.robot.settings.get<KukaRsiSettings>().sen_type, "RSI_Sensor");
  EXPECT_TRUE(has_all(refusal("robot: {rsi_source_port: 70000}\n"), {"robot.rsi_source_port", "70000", "[0, 65535]"}));
  EXPECT_TRUE(has_all(refusal("robot: {rsi_sen_type: 'Im Free'}\n"), {"robot.rsi_sen_type", "'Im Free'", "XML name"}));
}

// the real-time keys: the hybrid sleep's spin and the CPUs, range-checked
TEST(RuntimeConfigKeys, RealtimeSpinAndCpus) {
  const RuntimeConfig d = parse_runtime_config("realtime: {enabled: true}\n", "cell.yaml");
  EXPECT_EQ(d.spin_us, 250.0);
  EXPECT_EQ(d.cpu, -1);
  EXPECT_EQ(d.writer_cpu, -1);
  const RuntimeConfig c = parse_runtime_config("realtime: {spin_us: 150, cpu: 1, writer_cpu: 0}\n", "cell.yaml");
  EXPECT_EQ(c.spin_us, 150.0);
  EXPECT_EQ(c.cpu, 1);
  EXPECT_EQ(c.writer_cpu, 0);
  EXPECT_TRUE(has_all(refusal("realtime: {spin_us: 1000}\n"), {"realtime.spin_us", "1000", "0 <= spin_us <= 900"}));
  EXPECT_TRUE(has_all(refusal("realtime: {cpu: -2}\n"), {"realtime.cpu", "-2"}));
}

// an unknown protocol is refused with the list, never taken for the grindforce one
TEST(ProtocolList, UnknownNamesAreRefusedWithTheList) {
  EXPECT_TRUE(
      has_all(refusal("sensor: {protocol: netft}\n"), {"sensor.protocol", "'netft' is not one of grindforce, ati-rdt"}));
  EXPECT_TRUE(
      has_all(refusal("robot: {protocol: rsi}\n"), {"robot.protocol", "'rsi' is not one of grindforce, kuka-rsi"}));
}

// the config's text with `from` replaced by `to` (which must occur)
std::string with(const std::string& yaml, const std::string& from, const std::string& to) {
  const auto at = yaml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  std::string out = yaml;
  return at == std::string::npos ? out : out.replace(at, from.size(), to);
}

// a start inside the workpiece is refused before anything moves, naming the value and the
// tolerance; one within the tolerance is taken
TEST(RuntimeControl, StartInsideTheSurfaceIsRefused) {
  EXPECT_TRUE(
      has_all(refusal(with(kControl, "x_start: -0.002371", "x_start: 0.5")),
              {"cell.yaml", "control.x_start", "0.5", "inside the workpiece", "safety.start_tolerance = 0.0005"}));
  EXPECT_EQ(refusal(with(kControl, "x_start: -0.002371", "x_start: 0.0004")), "");
  EXPECT_TRUE(
      has_all(refusal(with(kControl, "x_start: -0.002371", "x_start: 0.002") + "safety: {start_tolerance: 0.001}\n"),
              {"control.x_start", "safety.start_tolerance = 0.001"}));
}

// a desired force at or above the force limit is refused naming both (likewise a step's value)
TEST(RuntimeControl, DesiredForceAboveTheForceLimitIsRefused) {
  EXPECT_TRUE(has_all(refusal(with(kControl, "force: {desired: 5.0}", "force: {desired: 80.0}")),
                      {"control.force.desired", "80 N", "safety.force_limit = 50 N"}));
  EXPECT_TRUE(
      has_all(refusal(with(kControl, "force: {desired: 5.0}", "force: {desired: 5.0, step_time: 1, step_value: 60}")),
              {"control.force.step_value", "60 N", "safety.force_limit = 50 N"}));
  EXPECT_TRUE(
      has_all(refusal(with(kControl, "force: {desired: 5.0}", "force: {desired: 30.0}") + "safety: {force_limit: 20}\n"),
              {"control.force.desired", "30 N", "safety.force_limit = 20 N"}));
}

// a period the loop cannot hold is refused, with the shortest it can
TEST(RuntimeControl, SampleTimeBelowWhatTheLoopHoldsIsRefused) {
  EXPECT_TRUE(has_all(refusal(with(kControl, "law: dpavic", "law: dpavic\n  sample_time: 1e-5")),
                      {"control.sample_time", "1e-05", "0.00025"}));
  EXPECT_EQ(refusal(with(kControl, "law: dpavic", "law: dpavic\n  sample_time: 0.0005")), "");
}

// a real cell gives its start and its force: neither has a silent default; and the law comes from
// `control:` or a scenario's `controller:`, never both
TEST(RuntimeControl, MissingStartOrForceAndAmbiguousLawAreRefused) {
  EXPECT_TRUE(has_all(refusal(with(kControl, "  x_start: -0.002371\n", "")), {"control.x_start", "missing"}));
  EXPECT_TRUE(has_all(refusal(with(kControl, "  force: {desired: 5.0}\n", "")), {"control.force", "missing"}));
  EXPECT_TRUE(has_all(refusal(with(kControl, "force: {desired: 5.0}", "force: {step_time: 1.0}")),
                      {"control.force.desired", "missing"}));
  EXPECT_TRUE(has_all(refusal("controller: cic\n" + kControl), {"'controller'", "beside `control:`"}));
}

// the start-up's own limits are read and range-checked
TEST(RuntimeControl, StartupLimitsAreRead) {
  const RuntimeConfig c = parse_runtime_config(kControl +
                                                   "safety: {start_tolerance: 0.001, start_move_limit: 0.05, "
                                                   "deadline_miss_budget: 7}\n",
                                               "cell.yaml");
  EXPECT_EQ(c.start_tolerance, 0.001);
  EXPECT_EQ(c.start_move_limit, 0.05);
  EXPECT_EQ(c.safety.deadline_miss_budget, 7);
  EXPECT_TRUE(has_all(refusal(kControl + "safety: {start_move_limit: 2}\n"), {"safety.start_move_limit", "2"}));
  EXPECT_TRUE(has_all(refusal(kControl + "safety: {deadline_miss_budget: 0}\n"), {"deadline_miss_budget"}));
}

// tune's tuned.yaml applies to a cell's config as it does to a scenario: controllers.NAME.KEY is
// control.KEY; any config key may be set; a key the config does not have is refused naming who gave it
TEST(RuntimeControl, OverridesAndTunedKeysApplyToTheControlSection) {
  test::TempDir dir("gf-config-");
  const auto path = (dir.path() / "cell.yaml").string();
  test::write_bytes(path, kControl);
  const RuntimeConfig c = load_runtime_config(path, {{"controllers.dpavic_tuned.b", "7.5", "tuned.yaml:4"},
                                                     {"control.force.desired", "6", ""},
                                                     {"safety.force_limit", "20", ""}});
  ASSERT_TRUE(c.control.has_value());
  EXPECT_EQ(c.control->law.b, 7.5);
  EXPECT_EQ(c.control->law.m, 1.0);
  EXPECT_EQ(c.control->force.desired, 6.0);
  EXPECT_EQ(c.safety.force_limit, 20.0);
  const auto refused = [&](const std::vector<ConfigOverride>& o) {
    try {
      load_runtime_config(path, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_TRUE(has_all(refused({{"controllers.dpavic_tuned.bogus", "1", "tuned.yaml:5"}}),
                      {"tuned.yaml:5: key 'control.bogus'", "no such key"}));
  EXPECT_TRUE(has_all(refused({{"control.force.desired", "80", ""}}),
                      {"--set control.force.desired", "control.force.desired: 80 N"}));
  EXPECT_TRUE(has_all(refused({{"control.b", "[1", ""}}), {"--set control.b", "not YAML"}));
  EXPECT_TRUE(has_all(refused({{"control.b.c", "1", ""}}), {"'control.b' is a value, not a map"}));
}

}  // namespace
}  // namespace grindforce::runtime
