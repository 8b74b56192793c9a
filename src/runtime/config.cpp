#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "grindforce/runtime/loop.hpp"

namespace grindforce::runtime {
namespace {

// strict reading of one YAML map: every key known, every value of its type
class MapReader {
 public:
  // a reader of `node` (a map or absent) whose keys are named `prefix.key` in errors
  MapReader(const std::string& source, const YAML::Node& node, std::string prefix)
      : source_(source), node_(node), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsMap()) fail("", "must be a map");
  }
  // throws naming the source and key
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument(source_ + ": key '" + prefix_ + key + "': " + what);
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
  // reads a finite number, at least `lo`
  void number(const std::string& key, double& out, double lo, double hi = INFINITY) {
    read(key, out);
    if (!std::isfinite(out) || out < lo || out > hi) fail(key, std::to_string(out) + " is out of range");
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

}  // namespace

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
  top.number("duration", c.duration, 1e-3);
  top.read("output", c.output);
  top.number("startup_timeout", c.startup_timeout, 0.0);
  // network endpoints, loopback unless named
  MapReader net(source, top.child("network"), "network.");
  std::string controller = "127.0.0.1:49200", server = "127.0.0.1:49201";
  net.read("controller", controller);
  net.read("server", server);
  const auto endpoint = [&](const std::string& key, const std::string& text) {
    try {
      return Endpoint::parse(text);
    } catch (const std::invalid_argument& e) {
      net.fail(key, e.what());
    }
  };
  c.controller_endpoint = endpoint("controller", controller);
  c.server_endpoint = endpoint("server", server);
  net.finish();
  // real-time scheduling
  MapReader rt(source, top.child("realtime"), "realtime.");
  rt.read("enabled", c.realtime);
  rt.read("require", c.require_realtime);
  rt.read("priority", c.priority);
  if (c.priority < 1 || c.priority > 99) rt.fail("priority", "must be 1..99");
  rt.finish();
  // the simulated hardware's lifetime
  MapReader srv(source, top.child("sim_server"), "sim_server.");
  srv.number("idle_timeout", c.server_idle_timeout, 0.01);
  srv.number("max_duration", c.server_max_duration, 0.01);
  srv.finish();
  // the supervisor
  MapReader s(source, top.child("safety"), "safety.");
  s.number("force_limit", c.safety.force_limit, 0.0, 200.0);
  s.number("sensor_timeout_ms", c.sensor_timeout_ms, 1.0);
  s.number("hold_ms", c.hold_ms, 0.0);
  s.number("robot_timeout_ms", c.robot_timeout_ms, 1.0);
  s.read("max_sequence_gap", c.safety.max_sequence_gap);
  s.number("displacement_limit", c.safety.displacement_limit, 0.0);
  s.number("displacement_rate_limit", c.safety.displacement_rate_limit, 0.0);
  s.number("command_rate_limit", c.safety.command_rate_limit, 0.0);
  s.number("retract_distance", c.safety.retract_distance, 0.0);
  s.number("retract_speed", c.safety.retract_speed, 0.0);
  s.number("contact_force", c.safety.contact_force, 0.0);
  s.read("contact_loss_cycles", c.safety.contact_loss_cycles);
  s.finish();
  top.finish();
  try {
    c.safety.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return c;
}

RuntimeConfig load_runtime_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_runtime_config(text.str(), path);
}

}  // namespace grindforce::runtime
