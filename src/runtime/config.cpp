#include "grindforce/runtime/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "grindforce/io/key_reader.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::runtime {
namespace {

// the names of `robot.command`
constexpr io::NameTable<CommandMode, 2> kCommandModeNames{{{"axis", CommandMode::axis}, {"pose", CommandMode::pose}}};

// a runtime config as the key reader names it
constexpr io::KeyReaderOptions kConfigOptions{.document = "config"};

// an int within [lo, hi] at `key`, or `fallback` when not given
int integer(io::KeyReader& in, const std::string& key, int fallback, int lo, int hi, std::string_view note = {}) {
  return static_cast<int>(in.integer(key, fallback, lo, hi, note));
}

// the `control:` section: the law block (read as a scenario's controller is), the force profile and
// the start position, validated as the runtime will run them
RuntimeParams read_control(io::KeyReader& in) {
  RuntimeParams r;
  const double ts = in.number("control.sample_time", r.law.ts, kMinLoopPeriod, 0.1);
  r.law = io::read_law_block(in, "control.", "", ts);
  r.controller = std::string(to_string(r.law.law));
  // on a real cell the start and the force are the user's to give: no default may press
  if (!in.has("control.x_start"))
    in.fail("control.x_start", "missing (the start position along the force axis, 0 on the surface [m])");
  r.x_start = in.number("control.x_start");
  if (!in.has_section("control.force")) in.fail("control.force", "missing (at least `force: {desired: F}` [N])");
  if (!in.has("control.force.desired")) in.fail("control.force.desired", "missing (the desired pressing force [N])");
  r.force.desired = in.number("control.force.desired");
  r.force.step_time = in.number("control.force.step_time", r.force.step_time);
  r.force.step_value = in.number("control.force.step_value", r.force.step_value);
  // every range, named where the key was given
  try {
    r.validate("control");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(in.located(e.what()));
  }
  return r;
}

// the whole config out of `in`, every key known, every value of its type and range
RuntimeConfig read_config(io::KeyReader& in) {
  RuntimeConfig c;
  // top level
  c.scenario = in.text("scenario", c.scenario);
  c.controller = in.text("controller", c.controller);
  if (in.has_section("control")) {
    // one source of the law: the config's own, or a scenario's controller, never both
    if (in.has("controller"))
      in.fail("controller", "given beside `control:`, which already names the law: keep one of them");
    c.control = read_control(in);
  }
  c.duration = in.duration("duration", c.duration, 1e-3, 86400.0);
  c.output = in.text("output", c.output);
  c.startup_timeout = in.duration("startup_timeout", c.startup_timeout, 0.0, 3600.0);
  // the force sensor
  const std::string sensor_protocol = in.text("sensor.protocol", std::string(to_string(c.sensor.protocol)));
  if (const auto p = sensor_protocol_named(sensor_protocol)) c.sensor.protocol = *p;
  else
    in.fail("sensor.protocol", fmt::format("'{}' is not one of {}", sensor_protocol, sensor_protocol_names()));
  c.sensor.local = read_endpoint(in, "sensor.local", c.sensor.local);
  c.sensor.remote = read_endpoint(in, "sensor.remote", c.sensor.remote);
  // every protocol's own keys, whichever is chosen
  ConfigSection sensor_section(in, "sensor.");
  for (const SensorProtocolInfo& p : sensor_protocols())
    if (p.read_config != nullptr) p.read_config(sensor_section, c.sensor.settings);
  c.sensor.pressing_sign = in.number("sensor.pressing_sign", c.sensor.pressing_sign);
  if (c.sensor.pressing_sign != 1.0 && c.sensor.pressing_sign != -1.0)
    in.fail("sensor.pressing_sign", fmt::format("{} is not -1 or 1", c.sensor.pressing_sign));
  c.sensor.tare_ms = in.number("sensor.tare_ms", c.sensor.tare_ms, 0.0, 5000.0, "[ms]");
  // the robot
  const std::string robot_protocol_name = in.text("robot.protocol", std::string(to_string(c.robot.protocol)));
  if (const auto p = robot_protocol_named(robot_protocol_name)) c.robot.protocol = *p;
  else
    in.fail("robot.protocol", fmt::format("'{}' is not one of {}", robot_protocol_name, robot_protocol_names()));
  c.robot.command = in.choice("robot.command", kCommandModeNames, c.robot.command);
  c.robot.local = read_endpoint(in, "robot.local", c.robot.local);
  c.robot.remote = read_endpoint(in, "robot.remote", c.robot.remote);
  // every protocol's own keys, whichever is chosen
  ConfigSection robot_section(in, "robot.");
  for (const RobotProtocolInfo& p : robot_protocols())
    if (p.read_config != nullptr) p.read_config(robot_section, c.robot.settings);
  if (c.robot.command == CommandMode::pose && !robot_protocol(c.robot.protocol).pose_commands)
    in.fail("robot.command", fmt::format("pose is not available with {} ({})", to_string(c.robot.protocol),
                                         robot_protocol(c.robot.protocol).pose_refusal));
  // the weight and drift compensation
  c.calibration = in.text("gravity.calibration", c.calibration);
  // real-time scheduling
  c.realtime = in.boolean("realtime.enabled", c.realtime);
  c.require_realtime = in.boolean("realtime.require", c.require_realtime);
  c.priority = integer(in, "realtime.priority", c.priority, 1, 99);
  c.spin_us = in.number("realtime.spin_us", c.spin_us, 0.0, 900.0, "[us]");
  c.cpu = integer(in, "realtime.cpu", c.cpu, -1, 1023, "(-1: not pinned)");
  c.writer_cpu = integer(in, "realtime.writer_cpu", c.writer_cpu, -1, 1023, "(-1: not pinned)");
  // the simulated hardware
  c.server.idle_timeout = in.duration("sim_server.idle_timeout", c.server.idle_timeout, 0.01, 3600.0);
  c.server.max_duration = in.duration("sim_server.max_duration", c.server.max_duration, 0.01, 86400.0);
  // every simulated protocol's own keys
  ConfigSection server_section(in, "sim_server.");
  for (const RobotProtocolInfo& p : robot_protocols())
    if (p.read_server_config != nullptr) p.read_server_config(server_section, c.server.settings);
  c.server.calibration_out = in.text("sim_server.calibration_out", c.server.calibration_out);
  // the identification experiment's bounds
  IdentifyConfig& id = c.identify;
  id.travel_limit = in.number("identify.travel_limit", id.travel_limit, 0.001, 0.5, "[m]");
  id.amplitude = in.number("identify.amplitude", id.amplitude, 1e-6, 5e-3, "[m]");
  id.approach_speed = in.number("identify.approach_speed", id.approach_speed, 1e-5, 0.1, "[m/s]");
  id.contact_force = in.number("identify.contact_force", id.contact_force, 1e-3, 200.0, "[N]");
  id.force_limit = in.number("identify.force_limit", id.force_limit, 0.0, 200.0, "[N]");
  id.rest_time = in.duration("identify.rest_time", id.rest_time, 0.05, 60.0);
  id.free_time = in.duration("identify.free_time", id.free_time, 0.1, 600.0);
  id.contact_time = in.duration("identify.contact_time", id.contact_time, 0.1, 600.0);
  if (id.amplitude >= id.travel_limit)
    in.fail("identify.amplitude",
            fmt::format("{} m is not below identify.travel_limit = {} m", id.amplitude, id.travel_limit));
  // the supervisor
  SafetyParams& s = c.safety;
  s.force_limit = in.number("safety.force_limit", s.force_limit, 0.0, 200.0, "[N]");
  c.sensor_timeout_ms = in.number("safety.sensor_timeout_ms", c.sensor_timeout_ms, 1.0, 10000.0, "[ms]");
  c.hold_ms = in.number("safety.hold_ms", c.hold_ms, 0.0, 10000.0, "[ms]");
  c.robot_timeout_ms = in.number("safety.robot_timeout_ms", c.robot_timeout_ms, 1.0, 10000.0, "[ms]");
  s.max_sequence_gap = static_cast<std::uint32_t>(
      in.integer("safety.max_sequence_gap", s.max_sequence_gap, 0, std::numeric_limits<std::uint32_t>::max()));
  s.displacement_limit = in.number("safety.displacement_limit", s.displacement_limit, 0.0, INFINITY, "[m]");
  s.displacement_rate_limit = in.number("safety.displacement_rate_limit", s.displacement_rate_limit, 0.0, INFINITY,
                                        "[m/s]");
  s.command_rate_limit = in.number("safety.command_rate_limit", s.command_rate_limit, 0.0, INFINITY, "[m/s]");
  s.retract_distance = in.number("safety.retract_distance", s.retract_distance, 0.0, INFINITY, "[m]");
  s.retract_speed = in.number("safety.retract_speed", s.retract_speed, 0.0, INFINITY, "[m/s]");
  s.contact_force = in.number("safety.contact_force", s.contact_force, 0.0, INFINITY, "[N]");
  s.contact_loss_cycles = integer(in, "safety.contact_loss_cycles", s.contact_loss_cycles,
                                  std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  s.deadline_miss_budget = integer(in, "safety.deadline_miss_budget", s.deadline_miss_budget,
                                   std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  c.start_tolerance = in.number("safety.start_tolerance", c.start_tolerance, 0.0, 0.005, "[m]");
  c.start_move_limit = in.number("safety.start_move_limit", c.start_move_limit, 0.0, 0.1, "[m]");
  // nothing left over, then the checks across keys
  in.finish();
  try {
    c.safety.validate();
    if (c.control) check_run(c, *c.control);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(in.located(e.what()));
  }
  return c;
}

}  // namespace

std::string_view to_string(CommandMode m) noexcept { return io::name_of(kCommandModeNames, m); }

ConfigSection::ConfigSection(io::KeyReader& in, std::string prefix) : in_(in), prefix_(std::move(prefix)) {}

void ConfigSection::read(const std::string& key, int& out) {
  out = static_cast<int>(
      in_.integer(prefix_ + key, out, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

void ConfigSection::read(const std::string& key, double& out) { out = in_.number(prefix_ + key, out); }

void ConfigSection::read(const std::string& key, std::string& out) { out = in_.text(prefix_ + key, out); }

void ConfigSection::read(const std::string& key, std::vector<double>& out) {
  if (in_.has(prefix_ + key)) out = in_.numbers(prefix_ + key);
}

void ConfigSection::number(const std::string& key, double& out, double lo, double hi) {
  out = in_.number(prefix_ + key, out, lo, hi);
}

void ConfigSection::fail(const std::string& key, const std::string& what) const { in_.fail(prefix_ + key, what); }

RuntimeConfig parse_runtime_config(const std::string& yaml, const std::string& source) {
  io::KeyReader in(source, yaml, kConfigOptions);
  return read_config(in);
}

void check_run(const RuntimeConfig& config, const RuntimeParams& params, std::string_view prefix) {
  const std::string p(prefix);
  // the start: behind the surface, or at most the tolerance past it
  if (!(params.x_start <= config.start_tolerance))
    throw std::invalid_argument(fmt::format(
        "{}.x_start: {} m is inside the workpiece (pressing-positive, 0 on the surface): a start may lie at most "
        "safety.start_tolerance = {} m past the surface",
        p, params.x_start, config.start_tolerance));
  // the force asked for, below the limit that would fault it
  const double limit = config.safety.force_limit;
  if (!(std::abs(params.force.desired) < limit))
    throw std::invalid_argument(
        fmt::format("{}.force.desired: {} N is not below safety.force_limit = {} N", p, params.force.desired, limit));
  if (std::isfinite(params.force.step_time) && !(std::abs(params.force.step_value) < limit))
    throw std::invalid_argument(fmt::format("{}.force.step_value: {} N is not below safety.force_limit = {} N", p,
                                            params.force.step_value, limit));
  // a period the loop can hold
  if (!(params.law.ts >= kMinLoopPeriod))
    throw std::invalid_argument(fmt::format("{}.sample_time: {} s is below the shortest period the loop holds, {} s", p,
                                            params.law.ts, kMinLoopPeriod));
}

RuntimeConfig load_runtime_config(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  const std::string text = io::read_text_file(path, io::kMaxConfigBytes, "runtime config");
  io::KeyReader in(path, text, kConfigOptions);
  // each override over the file, by its dotted key; tune's controllers.<name>.<key> as control.<key>
  const bool has_control = in.has_section("control");
  for (const ConfigOverride& o : overrides) {
    std::string key = o.key;
    if (key.rfind("controllers.", 0) == 0) {
      if (!has_control) continue;
      const std::string rest = key.substr(std::string_view("controllers.").size());
      const auto dot = rest.find('.');
      if (dot == std::string::npos || dot == 0 || rest.find('.', dot + 1) != std::string::npos)
        throw std::invalid_argument(fmt::format("{}: key '{}': a controller's parameter is controllers.NAME.KEY",
                                                o.origin.empty() ? "--set " + o.key : o.origin, o.key));
      key = "control." + rest.substr(dot + 1);
    }
    in.apply(io::KeyOverride{key, o.value, o.origin});
  }
  return read_config(in);
}

RuntimeConfig load_runtime_config(const std::string& path) {
  // a config is a few KB: a device, a directory or a huge file is refused before it is read
  return parse_runtime_config(io::read_text_file(path, io::kMaxConfigBytes, "runtime config"), path);
}

Endpoint read_endpoint(io::KeyReader& in, const std::string& key, const Endpoint& fallback) {
  // the text, or the fallback's, parsed; a bad one named at its key
  const std::string text = in.text(key, fmt::format("{}:{}", fallback.address, fallback.port));
  try {
    return Endpoint::parse(text);
  } catch (const std::invalid_argument& e) {
    in.fail(key, e.what());
  }
}

}  // namespace grindforce::runtime
