// the Panda arm behind the sim-server
#include <filesystem>
#include <stdexcept>
#include <string>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/panda_plant.hpp"
#include "grindforce/simserver/sim_server.hpp"

namespace grindforce::simserver {

std::unique_ptr<SimPlant> make_panda_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out);

namespace {

// the arm as the sim-server's plant: PandaPlant's raw transducer wrench, its z force through the
// scenario's sensor chain exactly as PandaRun reads it (low-pass, ADC, delay; the noise is the
// plant's when the weight is simulated), the other axes raw
class PandaSimPlant final : public SimPlant {
 public:
  // builds the arm and the chain; the calibration, when asked for, is run on the arm and written
  PandaSimPlant(const sim::Scenario& scenario, const std::string& calibration_out)
      : weight_(scenario.sensor.gravity.enabled), x_start_(scenario.x_start()), plant_(scenario) {
    sim::SensorParams chain = scenario.sensor;
    if (weight_) chain.noise_std = 0.0;
    sensor_.configure(chain, scenario.sample_time);
    if (!calibration_out.empty()) {
      const GravityIdentification calibration = plant_.calibrate(scenario.sensor.gravity.calibration_seed);
      const std::filesystem::path parent = std::filesystem::path(calibration_out).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent);
      io::OutputBatch batch;
      batch.add(calibration_out, io::calibration_yaml(calibration));
      batch.commit();
    }
    plant_.reset();
    last_ = plant_.rest_sample();
    sensor_.reset(scenario.seed, weight_ ? -last_.wrench.force.z() : 0.0);
  }
  void initial(PlantSample& out) noexcept override { read(out); }
  void step(const PlantCommand& command, PlantSample& out) noexcept override {
    if (command.pose) {
      plant_.step_pose(command.position, command.orientation, last_);
    } else {
      plant_.step_axis(command.x_command, last_);
    }
    read(out);
  }
  double x_start() const noexcept override { return x_start_; }

 private:
  // the last sample as the sensor streams it and the robot reports it
  void read(PlantSample& out) noexcept {
    const Wrench& w = last_.wrench;
    const double reading = sensor_.measure(weight_ ? -w.force.z() : last_.f_contact);
    out.wrench = weight_
                     ? std::array<double, 6>{w.force.x(), w.force.y(), -reading, w.torque.x(), w.torque.y(), w.torque.z()}
                     : std::array<double, 6>{0.0, 0.0, -reading, 0.0, 0.0, 0.0};
    out.position = last_.tcp_position;
    out.sensor_orientation = last_.sensor_orientation;
    out.x_measured = last_.x_measured;
    out.f_contact = last_.f_contact;
  }

  bool weight_{false};
  double x_start_{0.0};
  sim::PandaPlant plant_;
  sim::ForceSensor sensor_{};
  sim::PandaPlantSample last_{};
};

}  // namespace

std::unique_ptr<SimPlant> make_panda_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out) {
  if (!sim::panda_available())
    throw std::invalid_argument(scenario.name + ": plant.model: panda needs grindforce built with MuJoCo");
  return std::make_unique<PandaSimPlant>(scenario, calibration_out);
}

}  // namespace grindforce::simserver
