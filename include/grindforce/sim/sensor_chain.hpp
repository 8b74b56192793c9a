#pragma once
//! \file sensor_chain.hpp
//! \brief The sensor chain, written once for every plant, and a plant with its chain: what a
//! controller (the offline loop, or `run` through the sim-server) is connected to.
//!
//! The chain takes the plant's pressing-axis force (PlantReading::f_sensed) through the scenario's
//! ForceSensor (bias, noise unless the plant's reading is noisy already, low-pass, ADC, delay); the
//! offline loop then corrects it for the weight and drift (`sensor.gravity.compensation`: none,
//! tare at rest, or a GravityCompensator from the calibration on the plant); the sim-server streams
//! it as the wrench's z, with the plant's other axes when the weight is simulated.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/status.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/plant.hpp"

namespace grindforce::sim {

struct Scenario;

//! The scenario's sensor on a plant; read(), correct() and stream() are real-time safe.
class SensorChain {
 public:
  //! Configures the ForceSensor for `plant`; with `correct` and `identified`, calibrates on the
  //! plant (which resets it). Throws std::invalid_argument on bad parameters.
  void configure(const Scenario& scenario, Plant& plant, bool correct);
  //! Restarts the noise from the scenario's seed, the filter and delay line settled on the plant's
  //! tare when the weight is simulated (else on 0 N).
  void reset(const Plant& plant) noexcept;
  //! The chain's output f_m [N] for a reading, pressing-positive (one call per sample).
  double read(const PlantReading& reading) noexcept { return sensor_.measure(reading.f_sensed); }
  //! The chain's output f_m [N] for the pressing-axis force `f_sensed` [N] of a reading.
  double read(double f_sensed) noexcept { return sensor_.measure(f_sensed); }
  //! The force the controller runs on, from the chain's output `f_read` [N]; returns the
  //! compensator's status (Status::ok without the weight, or for `none` and `tare`).
  Status correct(const PlantReading& reading, double f_read, double& f_used) const noexcept {
    // without the weight, or raw: no model needed
    f_used = f_read;
    if (!weight_ || correction_ == GravityCorrection::none) return Status::ok;
    return correct_weight(reading, f_read, f_used);
  }
  //! The wrench a sensor streams [N, N*m]: z the chain's output pushing back along -z of {S}, the
  //! plant's other axes when the weight is simulated (else 0).
  std::array<double, 6> stream(const PlantReading& reading, double f_read) const noexcept;
  //! The calibration run on the plant (empty unless `correct` with `identified`).
  const std::optional<GravityIdentification>& calibration() const noexcept { return calibration_; }

 private:
  Status correct_weight(const PlantReading& reading, double f_read, double& f_used) const noexcept;

  ForceSensor sensor_{};
  GravityCompensator compensator_{};
  std::optional<GravityIdentification> calibration_{};
  std::uint64_t seed_{1};
  bool weight_{false};
  GravityCorrection correction_{GravityCorrection::identified};
  double tare_{0.0};
};

//! A scenario's plant (by its row) and its sensor chain, at rest after construction; step() is
//! real-time safe.
class SensedPlant {
 public:
  //! Builds the plant and the chain (`correct`: the offline loop's correction, with its calibration).
  SensedPlant(const Scenario& scenario, bool correct);
  //! At rest at the start: the plant's reading of sample 0 and the chain's output of it.
  void reset() noexcept;
  //! One sample with `command`, then the next sample's reading through the chain; returns the
  //! chain's output f_read() [N].
  double step(const PlantCommand& command) noexcept {
    f_read_ = chain_.read(plant_->step(command, reading_));
    return f_read_;
  }
  //! The current sample's reading.
  const PlantReading& reading() const noexcept { return reading_; }
  //! The chain's output of the current sample [N].
  double f_read() const noexcept { return f_read_; }
  //! The force the controller runs on, corrected (SensorChain::correct).
  Status corrected(double& f_used) const noexcept { return chain_.correct(reading_, f_read_, f_used); }
  //! The same for the chain's output `f_read` [N] of the current sample (step()'s value).
  Status corrected(double f_read, double& f_used) const noexcept { return chain_.correct(reading_, f_read, f_used); }
  //! The wrench the sensor streams at the current sample.
  std::array<double, 6> wrench() const noexcept { return chain_.stream(reading_, f_read_); }
  //! The plant.
  Plant& plant() noexcept { return *plant_; }
  //! The chain.
  const SensorChain& chain() const noexcept { return chain_; }

 private:
  std::unique_ptr<Plant> plant_;
  SensorChain chain_{};
  PlantReading reading_{};
  double f_read_{0.0};
};

}  // namespace grindforce::sim
