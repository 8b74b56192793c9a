#include "grindforce/runtime/sim_server.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "grindforce/runtime/ati_rdt.hpp"
#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/kuka_rsi.hpp"
#include "grindforce/runtime/protocol.hpp"
#include "grindforce/runtime/robot_link.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/robot_model.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce::runtime {
namespace {

// the 1-D plant: robot lag and delay, contact, sensor chain, and the tool's weight when simulated
class OneDimensionalPlant final : public SimPlant {
 public:
  // configures every part from the scenario, at rest at -gap
  explicit OneDimensionalPlant(const sim::Scenario& scenario) : ts_(scenario.sample_time) {
    robot_.configure(scenario.plant.robot, ts_);
    environment_.configure(scenario.plant.environment, ts_);
    sensor_.configure(scenario.sensor, ts_);
    gravity_.configure(scenario.sensor.gravity, scenario.plant.environment.surface);
    truth_ = scenario.sensor.gravity.truth;
    x_start_ = scenario.x_start();
    x_ = x_start_;
    robot_.reset(x_);
    environment_.reset(x_);
    sensor_.reset(scenario.seed, gravity_.disturbance(0.0));
  }
  void initial(PlantSample& out) noexcept override { measure(out); }
  void step(const PlantCommand& command, PlantSample& out) noexcept override {
    x_ = robot_.step(command.x_command);
    ++k_;
    measure(out);
  }
  double x_start() const noexcept override { return x_start_; }

 private:
  // contact, the sensor's reading and the nominal pose at the current sample
  void measure(PlantSample& out) noexcept {
    const double t = static_cast<double>(k_) * ts_;
    out.f_contact = environment_.contact_force(x_, t);
    out.x_measured = x_;
    out.position = Eigen::Vector3d(0.4, 0.0, 0.2 - (x_ - x_start_));
    // without weight the wrench is the pressing force alone, pushing the tool back along -z of {S}
    if (!gravity_.enabled()) {
      out.sensor_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
      out.wrench = {0.0, 0.0, -sensor_.measure(out.f_contact), 0.0, 0.0, 0.0};
      return;
    }
    // with it: the weight and drift on every axis, z the 1-D chain's reading of both
    out.sensor_orientation = gravity_.orientation(t);
    const Wrench g = gravity_wrench(truth_, out.sensor_orientation);
    const double reading = sensor_.measure(out.f_contact + gravity_.disturbance(t));
    out.wrench = {g.force.x(), g.force.y(), -reading, g.torque.x(), g.torque.y(), g.torque.z()};
  }

  double ts_{0.001};
  sim::RobotModel robot_{};
  sim::Environment environment_{};
  sim::ForceSensor sensor_{};
  sim::SensorGravity gravity_{};
  GravityParams truth_{};
  double x_start_{0.0};
  double x_{0.0};
  std::uint64_t k_{0};
};

// a datagram's bytes as a span
std::span<const std::uint8_t> bytes_of(const char* text, std::size_t n) noexcept {
  return {reinterpret_cast<const std::uint8_t*>(text), n};
}

}  // namespace

std::unique_ptr<SimPlant> make_panda_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out);

std::unique_ptr<SimPlant> make_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out) {
  if (scenario.plant.model == sim::PlantModel::panda) return make_panda_sim_plant(scenario, calibration_out);
  if (!calibration_out.empty())
    throw std::invalid_argument("sim_server.calibration_out: the 1-D plant has no arm to calibrate on "
                                "(use `grindforce calibrate --synthesize`)");
  return std::make_unique<OneDimensionalPlant>(scenario);
}

SimServer::SimServer(const RuntimeConfig& config, const sim::Scenario& scenario)
    : SimServer(config, scenario, make_sim_plant(scenario, config.server.calibration_out),
                UdpSocket(config.sensor.remote), UdpSocket(config.robot.remote)) {}

SimServer::SimServer(const RuntimeConfig& config, const sim::Scenario& scenario, std::unique_ptr<SimPlant> plant,
                     UdpSocket sensor_socket, UdpSocket robot_socket)
    : config_(config),
      ts_(scenario.sample_time),
      plant_(std::move(plant)),
      sensor_socket_(std::move(sensor_socket)),
      robot_socket_(std::move(robot_socket)),
      sensor_peer_(config.sensor.local.to_sockaddr()),
      robot_peer_(config.robot.local.to_sockaddr()) {
  // at rest at the start, its first reading taken; the robot's messages every RSI cycle, in whole samples
  if (!plant_) throw std::invalid_argument("sim-server needs a plant");
  command_.x_command = plant_->x_start();
  plant_->initial(sample_);
  rsi_period_cycles_ = std::max(1, static_cast<int>(std::lround(config.server.rsi_cycle_ms * 1e-3 / ts_)));
  rsi_ipoc_ = 1000000;
}

void SimServer::send_state(std::uint32_t sequence, std::uint64_t timestamp_ns) noexcept {
  RobotStatePacket s;
  s.sequence = state_sequence_++;
  s.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
  s.command_sequence = sequence;
  s.command_timestamp_ns = timestamp_ns;
  s.content = kStatePoseValid | kStateContactValid;
  s.x_measured = sample_.x_measured;
  s.position = {sample_.position.x(), sample_.position.y(), sample_.position.z()};
  const Eigen::Quaterniond& q = sample_.sensor_orientation;
  s.sensor_orientation = {q.w(), q.x(), q.y(), q.z()};
  s.f_contact = sample_.f_contact;
  std::array<std::uint8_t, kStateSize> bytes{};
  encode(s, bytes);
  robot_socket_.send_to(bytes, robot_peer_);
}

void SimServer::take_commands(std::int64_t now_ns) noexcept {
  std::array<std::uint8_t, kRsiMaxMessage + 1> buffer{};
  DropCounters drops;
  receive_from(robot_socket_, robot_peer_, buffer, drops, [&](std::span<const std::uint8_t> datagram) {
    // kuka-rsi: the answer to the message just sent, applied when it echoes its IPOC
    if (config_.robot.protocol == RobotProtocol::kuka_rsi) {
      RsiSensorMessage m;
      if (decode(datagram, m) != DecodeResult::ok || m.ipoc != rsi_ipoc_ || !rsi_waiting_ || rsi_stopped_) {
        ++dropped_;
        return;
      }
      rsi_waiting_ = false;
      rsi_late_in_row_ = 0;
      const Eigen::Vector3d correction_mm(m.rkorr[0], m.rkorr[1], m.rkorr[2]);
      command_.pose = false;
      command_.x_command = plant_->x_start() + config_.robot.rsi_axis.dot(correction_mm) * 1e-3;
      have_command_ = true;
      last_command_ns_ = now_ns;
      ++commands_;
      return;
    }
    // grindforce: an axis or a pose command, the newest by sequence, each answered with the state
    std::uint32_t sequence = 0;
    std::uint64_t timestamp = 0;
    PlantCommand next = command_;
    CommandPacket c;
    PoseCommandPacket p;
    if (decode(datagram, c) == DecodeResult::ok) {
      sequence = c.sequence;
      timestamp = c.timestamp_ns;
      next.pose = false;
      next.x_command = c.x_command;
    } else if (decode(datagram, p) == DecodeResult::ok) {
      sequence = p.sequence;
      timestamp = p.timestamp_ns;
      next.pose = true;
      next.x_command = p.x_command;
      next.position = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
      next.orientation = Eigen::Quaterniond(p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3]);
    } else {
      ++dropped_;
      return;
    }
    if (have_command_ && static_cast<std::int32_t>(sequence - last_command_sequence_) <= 0) return;
    have_command_ = true;
    last_command_sequence_ = sequence;
    last_command_ns_ = now_ns;
    command_ = next;
    ++commands_;
    send_state(sequence, timestamp);
  });
  dropped_ += drops.foreign + drops.oversize;
}

void SimServer::serve_sensor() noexcept {
  // grindforce: push every sample
  if (config_.sensor.protocol == SensorProtocol::grindforce) {
    WrenchPacket w;
    w.sequence = wrench_sequence_++;
    w.timestamp_ns = static_cast<std::uint64_t>(monotonic_ns());
    w.wrench = sample_.wrench;
    std::array<std::uint8_t, kWrenchSize> bytes{};
    encode(w, bytes);
    sensor_socket_.send_to(bytes, sensor_peer_);
    return;
  }
  // ati-rdt: requests start, stop and bias the stream
  std::array<std::uint8_t, 64> buffer{};
  DropCounters drops;
  receive_from(sensor_socket_, sensor_peer_, buffer, drops, [&](std::span<const std::uint8_t> datagram) {
    RdtRequest r;
    if (decode(datagram, r) != DecodeResult::ok) {
      ++dropped_;
      return;
    }
    if (r.command == RdtCommand::stop) rdt_streaming_ = false;
    if (r.command == RdtCommand::start_realtime || r.command == RdtCommand::start_buffered) {
      rdt_streaming_ = true;
      rdt_remaining_ = r.sample_count;
    }
    if (r.command == RdtCommand::set_bias) rdt_bias_ = sample_.wrench;
  });
  dropped_ += drops.foreign + drops.oversize;
  if (!rdt_streaming_) return;
  // one record in counts, biased as requested
  std::array<double, 6> biased = sample_.wrench;
  for (std::size_t i = 0; i < 6; ++i) biased[i] -= rdt_bias_[i];
  RdtRecord record;
  record.rdt_sequence = wrench_sequence_++;
  // a reading that cannot be put in counts is a sensor error, as a saturated transducer's
  bool finite = true;
  for (double v : biased) finite = finite && std::isfinite(v);
  record.status = finite ? 0u : 0x80000000u;
  record.ft_sequence = static_cast<std::uint32_t>(k_);
  record.counts = rdt_counts(biased, config_.sensor.counts_per_force, config_.sensor.counts_per_torque);
  std::array<std::uint8_t, kRdtRecordSize> bytes{};
  encode(record, bytes);
  sensor_socket_.send_to(bytes, sensor_peer_);
  if (rdt_remaining_ > 0 && --rdt_remaining_ == 0) rdt_streaming_ = false;
}

void SimServer::rsi_cycle() noexcept {
  // the robot's cycle: an unanswered message is late; too many in a row stop the robot
  if (config_.robot.protocol != RobotProtocol::kuka_rsi || rsi_stopped_) return;
  if (k_ % static_cast<std::uint64_t>(rsi_period_cycles_) != 0) return;
  if (rsi_waiting_) {
    ++rsi_late_;
    if (++rsi_late_in_row_ >= config_.server.rsi_timeout_count) {
      rsi_stopped_ = true;
      rsi_waiting_ = false;
      return;
    }
  }
  // the message: IPOC in ms, the TCP in mm and the sensor's orientation as A B C
  rsi_ipoc_ += static_cast<std::uint64_t>(std::llround(config_.server.rsi_cycle_ms));
  RsiRobotMessage m;
  const Eigen::Vector3d abc = quaternion_to_kuka_abc(sample_.sensor_orientation);
  m.rist = {sample_.position.x() * 1e3, sample_.position.y() * 1e3, sample_.position.z() * 1e3, abc.x(), abc.y(), abc.z()};
  m.delay = static_cast<std::uint32_t>(rsi_late_);
  m.ipoc = rsi_ipoc_;
  std::array<char, kRsiMaxMessage> text{};
  const std::size_t n = encode(m, text);
  if (n > 0) robot_socket_.send_to(bytes_of(text.data(), n), robot_peer_);
  rsi_waiting_ = true;
}

void SimServer::cycle(std::int64_t now_ns) noexcept {
  // the plant rests until the first command, then steps with the newest one every cycle (a robot
  // that stopped holds its last command)
  take_commands(now_ns);
  if (started_) {
    plant_->step(command_, sample_);
  } else {
    started_ = have_command_;
  }
  // what the sensor reads, and the robot's own message
  serve_sensor();
  rsi_cycle();
  ++k_;
}

void SimServer::run(const std::atomic<bool>* stop) {
  // absolute deadlines, until stopped, idle after the last command, or out of time
  const auto period = static_cast<std::int64_t>(std::llround(ts_ * 1e9));
  const std::int64_t start = monotonic_ns();
  const auto idle = static_cast<std::int64_t>(config_.server.idle_timeout * 1e9);
  const auto limit = static_cast<std::int64_t>(config_.server.max_duration * 1e9);
  std::int64_t deadline = start;
  for (;;) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return;
    sleep_until(deadline);
    const std::int64_t now = monotonic_ns();
    cycle(now);
    if (now - start > limit || (have_command_ && now - last_command_ns_ > idle)) return;
    deadline += period;
    while (deadline < monotonic_ns()) deadline += period;
  }
}

}  // namespace grindforce::runtime
