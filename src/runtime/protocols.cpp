#include "grindforce/runtime/protocols.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "grindforce/runtime/protocols/ati_rdt/config.hpp"
#include "grindforce/runtime/protocols/grindforce/config.hpp"
#include "grindforce/runtime/protocols/kuka_rsi/config.hpp"

namespace grindforce::runtime {
namespace {

// the lists: one row per protocol, in enumerator order (a deque: registering keeps every reference)
std::deque<SensorProtocolInfo>& sensor_list() {
  static std::deque<SensorProtocolInfo> list{grindforce_sensor_row(), ati_rdt_row()};
  return list;
}
std::deque<RobotProtocolInfo>& robot_list() {
  static std::deque<RobotProtocolInfo> list{grindforce_robot_row(), kuka_rsi_row()};
  return list;
}

// names joined by a separator
template <class List>
std::string joined(const List& list, std::string_view separator) {
  std::string out;
  for (const auto& p : list) {
    if (!out.empty()) out += separator;
    out += p.name;
  }
  return out;
}

// a new row's name free and its factories given
template <class List, class Row>
void check_new_row(const List& list, const Row& row, std::string_view kind) {
  if (row.name.empty() || row.make_link == nullptr || row.make_peer == nullptr)
    throw std::invalid_argument(fmt::format("a {} protocol needs a name, a link and a peer", kind));
  for (const auto& p : list)
    if (p.name == row.name) throw std::invalid_argument(fmt::format("{} protocol '{}' exists already", kind, row.name));
  if (list.size() > 255) throw std::invalid_argument(fmt::format("more than 256 {} protocols", kind));
}

}  // namespace

const std::deque<SensorProtocolInfo>& sensor_protocols() noexcept { return sensor_list(); }
const std::deque<RobotProtocolInfo>& robot_protocols() noexcept { return robot_list(); }

SensorProtocol register_sensor_protocol(SensorProtocolInfo row) {
  // the next enumerator
  auto& list = sensor_list();
  check_new_row(list, row, "sensor");
  row.protocol = static_cast<SensorProtocol>(list.size());
  list.push_back(row);
  return row.protocol;
}

RobotProtocol register_robot_protocol(RobotProtocolInfo row) {
  // the next enumerator
  auto& list = robot_list();
  check_new_row(list, row, "robot");
  row.protocol = static_cast<RobotProtocol>(list.size());
  list.push_back(row);
  return row.protocol;
}

const SensorProtocolInfo& sensor_protocol(SensorProtocol p) noexcept {
  const auto& list = sensor_list();
  const auto i = static_cast<std::size_t>(p);
  return i < list.size() ? list[i] : list[0];  // the first for an invalid enumerator
}

const RobotProtocolInfo& robot_protocol(RobotProtocol p) noexcept {
  const auto& list = robot_list();
  const auto i = static_cast<std::size_t>(p);
  return i < list.size() ? list[i] : list[0];  // the first for an invalid enumerator
}

std::optional<SensorProtocol> sensor_protocol_named(std::string_view name) noexcept {
  for (const auto& p : sensor_list())
    if (p.name == name) return p.protocol;
  return std::nullopt;
}

std::optional<RobotProtocol> robot_protocol_named(std::string_view name) noexcept {
  for (const auto& p : robot_list())
    if (p.name == name) return p.protocol;
  return std::nullopt;
}

std::string sensor_protocol_names(std::string_view separator) { return joined(sensor_list(), separator); }
std::string robot_protocol_names(std::string_view separator) { return joined(robot_list(), separator); }

std::string describe_robot_remote(const RobotLinkConfig& config) {
  // the row's own words, or the endpoint
  const RobotProtocolInfo& row = robot_protocol(config.protocol);
  if (row.describe_remote != nullptr) return row.describe_remote(config);
  return fmt::format("{}:{}", config.remote.address, config.remote.port);
}

std::string_view to_string(SensorProtocol p) noexcept { return sensor_protocol(p).name; }
std::string_view to_string(RobotProtocol p) noexcept { return robot_protocol(p).name; }

std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config) {
  return make_sensor_link(config, UdpSocket(config.local));
}

std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config, UdpSocket socket) {
  return sensor_protocol(config.protocol).make_link(config, std::move(socket));
}

std::unique_ptr<RobotLink> make_robot_link(const RobotLinkConfig& config, double x_reference) {
  return make_robot_link(config, x_reference, UdpSocket(config.local));
}

std::unique_ptr<RobotLink> make_robot_link(const RobotLinkConfig& config, double x_reference, UdpSocket socket) {
  return robot_protocol(config.protocol).make_link(config, x_reference, std::move(socket));
}

}  // namespace grindforce::runtime
