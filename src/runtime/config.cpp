#include "grindforce/runtime/config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "grindforce/io/text_file.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::runtime {
namespace {

// strict reading of one YAML map: every key known, every value of its type and range
class MapReader {
 public:
  // a reader of `node` (a map or absent) whose keys are named `prefix.key` in errors
  MapReader(const std::string& source, const YAML::Node& node, std::string prefix)
      : source_(source), node_(node), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsMap()) fail("", "must be a map");
    // yaml-cpp keeps both of a repeated key and `node[key]` finds the first: refuse it, as the
    // scenario loader does
    if (!node_) return;
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!seen.insert(key).second) fail(key, fmt::format("given twice (line {} repeats it)", kv.first.Mark().line + 1));
    }
  }
  // throws naming the source and key
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument(fmt::format("{}: key '{}{}': {}", source_, prefix_, key, what));
  }
  // reads `key` into `out` when present
  template <class T>
  void read(const std::string& key, T& out) {
    known_.insert(key);
    if (!node_ || !node_[key]) return;
    try {
      out = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "has the wrong type");
    }
  }
  // reads a finite number within [lo, hi]
  void number(const std::string& key, double& out, double lo, double hi = INFINITY) {
    read(key, out);
    if (!std::isfinite(out) || out < lo || out > hi) fail(key, fmt::format("{} is outside [{}, {}]", out, lo, hi));
  }
  // reads one of `names` into `out` (its index)
  template <class E>
  void choice(const std::string& key, E& out, const std::vector<std::string>& names) {
    std::string text(to_string(out));
    read(key, text);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == text) {
        out = static_cast<E>(i);
        return;
      }
    fail(key, fmt::format("'{}' is not one of {}", text, fmt::join(names, ", ")));
  }
  // reads an endpoint "A.B.C.D:PORT"
  void endpoint(const std::string& key, Endpoint& out) {
    std::string text = fmt::format("{}:{}", out.address, out.port);
    read(key, text);
    try {
      out = Endpoint::parse(text);
    } catch (const std::invalid_argument& e) {
      fail(key, e.what());
    }
  }
  // whether `key` is given (and marks it known)
  bool has(const std::string& key) {
    known_.insert(key);
    return node_ && node_[key];
  }
  // a sub-map
  YAML::Node child(const std::string& key) {
    known_.insert(key);
    return node_ ? node_[key] : YAML::Node();
  }
  // throws on any key not read
  void finish() const {
    if (!node_) return;
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!known_.count(key)) fail(key, "is not a known key");
    }
  }

 private:
  std::string source_;
  YAML::Node node_;
  std::string prefix_;
  std::set<std::string> known_;
};

// a MapReader as a protocol's hook reads it
class Section final : public ConfigSection {
 public:
  // the section `in` reads
  explicit Section(MapReader& in) : in_(in) {}
  void read(const std::string& key, int& out) override { in_.read(key, out); }
  void read(const std::string& key, double& out) override { in_.read(key, out); }
  void read(const std::string& key, std::string& out) override { in_.read(key, out); }
  void read(const std::string& key, std::vector<double>& out) override { in_.read(key, out); }
  void number(const std::string& key, double& out, double lo, double hi) override { in_.number(key, out, lo, hi); }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const override { in_.fail(key, what); }

 private:
  MapReader& in_;
};

// the `control:` section: the law by name, every parameter it reads (kImpedanceParameters), the
// force profile and the start position, validated as the runtime will run them
RuntimeParams read_control(const std::string& source, const YAML::Node& node) {
  RuntimeParams r;
  MapReader in(source, node, "control.");
  std::string law;
  in.read("law", law);
  const std::optional<ImpedanceLaw> chosen = law_from_name(law);
  if (!chosen) in.fail("law", fmt::format("'{}' is not one of {}", law, law_names()));
  r.law.law = *chosen;
  r.controller = law;
  r.law.use_ntd = law_traits(*chosen).ntd_by_default;
  in.read("ntd", r.law.use_ntd);
  in.number("sample_time", r.law.ts, kMinLoopPeriod, 0.1);
  for (const LawParameter& f : kImpedanceParameters) {
    if (!law_reads(r.law.law, f.group, r.law.use_ntd)) continue;
    const std::string key(f.key);
    if (f.required && !in.has(key)) in.fail(key, fmt::format("missing (required by law {})", law));
    in.read(key, r.law.*f.field);
  }
  if (law_reads(r.law.law, LawParameterGroup::adaptation, r.law.use_ntd)) {
    std::string form = "product";
    in.read("adaptation", form);
    if (form != "product" && form != "literal_lambda")
      in.fail("adaptation", fmt::format("'{}' is not one of product, literal_lambda", form));
    r.law.adaptation = form == "product" ? DampingAdaptation::product : DampingAdaptation::literal_lambda;
    in.read("adapt_from_contact", r.law.adapt_from_contact);
  }
  // on a real cell the start and the force are the user's to give: no default may press
  if (!in.has("x_start")) in.fail("x_start", "missing (the start position along the force axis, 0 on the surface [m])");
  in.read("x_start", r.x_start);
  if (!in.has("force")) in.fail("force", "missing (at least `force: {desired: F}` [N])");
  MapReader force(source, in.child("force"), "control.force.");
  if (!force.has("desired")) force.fail("desired", "missing (the desired pressing force [N])");
  force.read("desired", r.force.desired);
  force.read("step_time", r.force.step_time);
  force.read("step_value", r.force.step_value);
  force.finish();
  in.finish();
  try {
    r.validate("control");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return r;
}

}  // namespace

std::string_view to_string(CommandMode m) noexcept { return m == CommandMode::pose ? "pose" : "axis"; }

RuntimeConfig parse_runtime_config(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  RuntimeConfig c;
  // top level
  MapReader top(source, root, "");
  top.read("scenario", c.scenario);
  top.read("controller", c.controller);
  if (top.has("control")) {
    // one source of the law: the config's own, or a scenario's controller, never both
    if (top.has("controller"))
      top.fail("controller", "given beside `control:`, which already names the law: keep one of them");
    c.control = read_control(source, top.child("control"));
  }
  top.number("duration", c.duration, 1e-3, 86400.0);
  top.read("output", c.output);
  top.number("startup_timeout", c.startup_timeout, 0.0, 3600.0);
  // the force sensor
  MapReader sensor(source, top.child("sensor"), "sensor.");
  std::string sensor_protocol(to_string(c.sensor.protocol));
  sensor.read("protocol", sensor_protocol);
  if (const auto p = sensor_protocol_named(sensor_protocol)) c.sensor.protocol = *p;
  else
    sensor.fail("protocol", fmt::format("'{}' is not one of {}", sensor_protocol, sensor_protocol_names()));
  sensor.endpoint("local", c.sensor.local);
  sensor.endpoint("remote", c.sensor.remote);
  // every protocol's own keys, whichever is chosen
  Section sensor_section(sensor);
  for (const SensorProtocolInfo& p : sensor_protocols())
    if (p.read_config != nullptr) p.read_config(sensor_section, c.sensor.settings);
  sensor.read("pressing_sign", c.sensor.pressing_sign);
  if (c.sensor.pressing_sign != 1.0 && c.sensor.pressing_sign != -1.0)
    sensor.fail("pressing_sign", fmt::format("{} is not -1 or 1", c.sensor.pressing_sign));
  sensor.number("tare_ms", c.sensor.tare_ms, 0.0, 5000.0);
  sensor.finish();
  // the robot
  MapReader robot(source, top.child("robot"), "robot.");
  std::string robot_protocol_name(to_string(c.robot.protocol));
  robot.read("protocol", robot_protocol_name);
  if (const auto p = robot_protocol_named(robot_protocol_name)) c.robot.protocol = *p;
  else
    robot.fail("protocol", fmt::format("'{}' is not one of {}", robot_protocol_name, robot_protocol_names()));
  robot.choice("command", c.robot.command, {"axis", "pose"});
  robot.endpoint("local", c.robot.local);
  robot.endpoint("remote", c.robot.remote);
  // every protocol's own keys, whichever is chosen
  Section robot_section(robot);
  for (const RobotProtocolInfo& p : robot_protocols())
    if (p.read_config != nullptr) p.read_config(robot_section, c.robot.settings);
  if (c.robot.command == CommandMode::pose && !robot_protocol(c.robot.protocol).pose_commands)
    robot.fail("command", fmt::format("pose is not available with {} ({})", to_string(c.robot.protocol),
                                      robot_protocol(c.robot.protocol).pose_refusal));
  robot.finish();
  // the weight and drift compensation
  MapReader gravity(source, top.child("gravity"), "gravity.");
  gravity.read("calibration", c.calibration);
  gravity.finish();
  // real-time scheduling
  MapReader rt(source, top.child("realtime"), "realtime.");
  rt.read("enabled", c.realtime);
  rt.read("require", c.require_realtime);
  rt.read("priority", c.priority);
  if (c.priority < 1 || c.priority > 99) rt.fail("priority", fmt::format("{} is outside [1, 99]", c.priority));
  rt.number("spin_us", c.spin_us, 0.0, 900.0);
  rt.read("cpu", c.cpu);
  if (c.cpu < -1 || c.cpu > 1023) rt.fail("cpu", fmt::format("{} is outside [-1, 1023] (-1: not pinned)", c.cpu));
  rt.read("writer_cpu", c.writer_cpu);
  if (c.writer_cpu < -1 || c.writer_cpu > 1023)
    rt.fail("writer_cpu", fmt::format("{} is outside [-1, 1023] (-1: not pinned)", c.writer_cpu));
  rt.finish();
  // the simulated hardware
  MapReader srv(source, top.child("sim_server"), "sim_server.");
  srv.number("idle_timeout", c.server.idle_timeout, 0.01, 3600.0);
  srv.number("max_duration", c.server.max_duration, 0.01, 86400.0);
  // every simulated protocol's own keys
  Section server_section(srv);
  for (const RobotProtocolInfo& p : robot_protocols())
    if (p.read_server_config != nullptr) p.read_server_config(server_section, c.server.settings);
  srv.read("calibration_out", c.server.calibration_out);
  srv.finish();
  // the identification experiment's bounds
  MapReader id(source, top.child("identify"), "identify.");
  id.number("travel_limit", c.identify.travel_limit, 0.001, 0.5);
  id.number("amplitude", c.identify.amplitude, 1e-6, 5e-3);
  id.number("approach_speed", c.identify.approach_speed, 1e-5, 0.1);
  id.number("contact_force", c.identify.contact_force, 1e-3, 200.0);
  id.number("force_limit", c.identify.force_limit, 0.0, 200.0);
  id.number("rest_time", c.identify.rest_time, 0.05, 60.0);
  id.number("free_time", c.identify.free_time, 0.1, 600.0);
  id.number("contact_time", c.identify.contact_time, 0.1, 600.0);
  if (c.identify.amplitude >= c.identify.travel_limit)
    id.fail("amplitude",
            fmt::format("{} m is not below identify.travel_limit = {} m", c.identify.amplitude, c.identify.travel_limit));
  id.finish();
  // the supervisor
  MapReader s(source, top.child("safety"), "safety.");
  s.number("force_limit", c.safety.force_limit, 0.0, 200.0);
  s.number("sensor_timeout_ms", c.sensor_timeout_ms, 1.0, 10000.0);
  s.number("hold_ms", c.hold_ms, 0.0, 10000.0);
  s.number("robot_timeout_ms", c.robot_timeout_ms, 1.0, 10000.0);
  s.read("max_sequence_gap", c.safety.max_sequence_gap);
  s.number("displacement_limit", c.safety.displacement_limit, 0.0);
  s.number("displacement_rate_limit", c.safety.displacement_rate_limit, 0.0);
  s.number("command_rate_limit", c.safety.command_rate_limit, 0.0);
  s.number("retract_distance", c.safety.retract_distance, 0.0);
  s.number("retract_speed", c.safety.retract_speed, 0.0);
  s.number("contact_force", c.safety.contact_force, 0.0);
  s.read("contact_loss_cycles", c.safety.contact_loss_cycles);
  s.read("deadline_miss_budget", c.safety.deadline_miss_budget);
  s.number("start_tolerance", c.start_tolerance, 0.0, 0.005);
  s.number("start_move_limit", c.start_move_limit, 0.0, 0.1);
  s.finish();
  top.finish();
  try {
    c.safety.validate();
    if (c.control) check_run(c, *c.control);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return c;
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
  if (overrides.empty()) return parse_runtime_config(text, path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument(path + ": the config is not a YAML map");
  const bool has_control = root["control"].IsDefined();
  // each override into the tree, by its dotted key; tune's controllers.<name>.<key> as control.<key>
  std::vector<std::pair<std::string, std::string>> applied;  // key as applied, who gave it
  for (const ConfigOverride& o : overrides) {
    const std::string who = o.origin.empty() ? "--set " + o.key : o.origin;
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
      const auto dot = o.key.find('.', start);
      parts.push_back(o.key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    if (parts.front() == "controllers") {
      if (!has_control) continue;
      if (parts.size() != 3)
        throw std::invalid_argument(
            fmt::format("{}: key '{}': a controller's parameter is controllers.NAME.KEY", who, o.key));
      parts = {"control", parts[2]};
    }
    for (const auto& part : parts)
      if (part.empty()) throw std::invalid_argument(fmt::format("{}: key '{}': an empty part", who, o.key));
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(
          fmt::format("{}: key '{}': the value '{}' is not YAML: {}", who, o.key, o.value, e.what()));
    }
    // down the maps, made where missing; a key under a value that is not a map is refused
    YAML::Node at = root;
    std::string walked;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      walked += (walked.empty() ? "" : ".") + parts[i];
      YAML::Node next = at[parts[i]];
      if (next.IsDefined() && !next.IsMap() && !next.IsNull())
        throw std::invalid_argument(fmt::format("{}: key '{}': '{}' is a value, not a map", who, o.key, walked));
      if (!next.IsDefined() || next.IsNull()) at[parts[i]] = YAML::Node(YAML::NodeType::Map);
      at.reset(at[parts[i]]);
    }
    at[parts.back()] = value;
    std::string applied_key;
    for (const auto& part : parts) applied_key += (applied_key.empty() ? "" : ".") + part;
    applied.emplace_back(applied_key, who);
  }
  // read as a file is, a refusal naming who gave the key it is about
  try {
    return parse_runtime_config(YAML::Dump(root), path);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (auto it = applied.rbegin(); it != applied.rend(); ++it)
      if (what.find("'" + it->first + "'") != std::string::npos || what.find(it->first + ":") != std::string::npos)
        throw std::invalid_argument(what + " (given by " + it->second + ")");
    throw;
  }
}

RuntimeConfig load_runtime_config(const std::string& path) {
  // a config is a few KB: a device, a directory or a huge file is refused before it is read
  return parse_runtime_config(io::read_text_file(path, io::kMaxConfigBytes, "runtime config"), path);
}

}  // namespace grindforce::runtime
