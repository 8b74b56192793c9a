#include "grindforce/sim/sensor_chain.hpp"

#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

void SensorChain::configure(const Scenario& scenario, Plant& plant, bool correct) {
  // the chain after the transducer: a plant whose reading is noisy already gets no more noise
  const SensorGravityParams& g = scenario.sensor.gravity;
  SensorParams params = scenario.sensor;
  if (plant.noisy_reading()) params.noise_std = 0.0;
  sensor_.configure(params, scenario.sample_time);
  seed_ = scenario.seed;
  weight_ = g.enabled;
  correction_ = g.compensation;
  calibration_.reset();
  // the correction's calibration, run on the plant's hardware
  if (correct && g.enabled && g.compensation == GravityCorrection::identified) {
    calibration_ = plant.calibrate();
    compensator_.configure(calibration_->params);
  }
}

void SensorChain::reset(const Plant& plant) noexcept {
  // settled on the weight and drift at rest, when they are simulated
  tare_ = plant.tare();
  sensor_.reset(seed_, weight_ ? tare_ : 0.0);
}

Status SensorChain::correct_weight(const PlantReading& reading, double f_read, double& f_used) const noexcept {
  // tared at rest, or the 6-axis wrench whose z the chain measured compensated at the sensor's orientation
  if (correction_ == GravityCorrection::tare) {
    f_used = f_read - tare_;
    return Status::ok;
  }
  Wrench measured = reading.wrench;
  measured.force.z() = -f_read;
  Wrench contact;
  const Status status = compensator_.compensate(reading.sensor_orientation, measured, contact);
  if (status == Status::ok) f_used = -contact.force.z();
  return status;
}

std::array<double, 6> SensorChain::stream(const PlantReading& reading, double f_read) const noexcept {
  // the chain's z pushing the tool back; the plant's other axes only when the weight is simulated
  const Wrench& w = reading.wrench;
  if (!weight_) return {0.0, 0.0, -f_read, 0.0, 0.0, 0.0};
  return {w.force.x(), w.force.y(), -f_read, w.torque.x(), w.torque.y(), w.torque.z()};
}

SensedPlant::SensedPlant(const Scenario& scenario, bool correct) : plant_(make_plant(scenario)) {
  chain_.configure(scenario, *plant_, correct);
  reset();
}

void SensedPlant::reset() noexcept {
  // the plant at rest, then the chain settled on it and its first reading
  plant_->reset(reading_);
  chain_.reset(*plant_);
  f_read_ = chain_.read(reading_);
}

}  // namespace grindforce::sim
