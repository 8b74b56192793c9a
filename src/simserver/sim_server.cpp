#include "grindforce/simserver/sim_server.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::simserver {

using namespace runtime;

SimPlant::SimPlant(const sim::Scenario& scenario, const std::string& calibration_out)
    : hardware_(scenario, false), x_start_(scenario.x_start()) {
  // the calibration, when asked for, run on the simulated arm and written, then the plant at rest again
  if (calibration_out.empty()) return;
  const sim::PlantTraits& traits = sim::plant_traits(scenario.plant.model);
  if (!traits.arm)
    throw std::invalid_argument(
        fmt::format("sim_server.calibration_out: the {} has no arm to calibrate on (use `grindforce calibrate "
                    "--synthesize`)",
                    traits.title));
  const GravityIdentification calibration = hardware_.plant().calibrate();
  const std::filesystem::path parent = std::filesystem::path(calibration_out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  io::OutputBatch batch;
  batch.add(calibration_out, io::calibration_yaml(calibration));
  batch.commit();
  hardware_.reset();
}

void SimPlant::initial(PlantSample& out) const noexcept { read(out); }

void SimPlant::step(const PlantCommand& command, PlantSample& out) noexcept {
  command_.x_command = command.x_command;
  command_.pose = command.pose;
  command_.position = command.position;
  command_.orientation = command.orientation;
  hardware_.step(command_);
  read(out);
}

void SimPlant::read(PlantSample& out) const noexcept {
  // what the sensor streams and the robot reports
  const sim::PlantReading& r = hardware_.reading();
  out.wrench = hardware_.wrench();
  out.position = r.position;
  out.sensor_orientation = r.sensor_orientation;
  out.x_measured = r.x_measured;
  out.f_contact = r.f_contact;
}

std::unique_ptr<SimPlant> make_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out) {
  return std::make_unique<SimPlant>(scenario, calibration_out);
}

SimServer::SimServer(const RuntimeConfig& config, const sim::Scenario& scenario)
    : SimServer(config, scenario, make_sim_plant(scenario, config.server.calibration_out),
                UdpSocket(config.sensor.remote),
                UdpSocket(robot_protocol(config.robot.protocol).speaks_first ? Endpoint{config.robot.remote.address, 0}
                                                                             : config.robot.remote)) {}

SimServer::SimServer(const RuntimeConfig& config, const sim::Scenario& scenario, std::unique_ptr<SimPlant> plant,
                     UdpSocket sensor_socket, UdpSocket robot_socket)
    : config_(config), ts_(scenario.sample_time), plant_(std::move(plant)) {
  // at rest at the start, its first reading taken; the protocols' peers from the one list
  if (!plant_) throw std::invalid_argument("sim-server needs a plant");
  command_.x_command = plant_->x_start();
  plant_->initial(sample_);
  sensor_ = sensor_protocol(config.sensor.protocol).make_peer(config, std::move(sensor_socket));
  robot_ = robot_protocol(config.robot.protocol).make_peer(config, ts_, plant_->x_start(), std::move(robot_socket));
}

void SimServer::cycle(std::int64_t now_ns) noexcept {
  // the controller's newest command; the plant rests until the first, then steps with the newest
  // one every cycle (a robot that stopped holds its last command)
  if (const std::uint32_t applied = robot_->take_commands(sample_, command_); applied > 0) {
    have_command_ = true;
    last_command_ns_ = now_ns;
    commands_ += applied;
  }
  if (started_) {
    plant_->step(command_, sample_);
  } else {
    started_ = have_command_;
  }
  // what the sensor reads, and the robot's own message
  sensor_->serve(k_, sample_);
  robot_->publish(k_, sample_);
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

std::string SimServer::robot_summary() const { return robot_->summary(); }

}  // namespace grindforce::simserver
