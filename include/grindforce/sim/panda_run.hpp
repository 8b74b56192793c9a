#pragma once
//! \file panda_run.hpp
//! \brief One controller on the Panda plant: a `plant.model: panda` scenario's run.
//!
//! The loop is the 1-D simulation's (control-law.md, "One simulation sample") on a PandaPlant:
//! 1-2. the last sample's F/T reading: with `sensor.gravity.enabled` the raw z force through the
//!      scenario's ForceSensor (bias, low-pass, ADC, delay; its noise left out, the plant's wrench
//!      carries it), then the correction (`none`, `tare` at the start, or a GravityCompensator
//!      identified by PandaPlant::calibrate() on the arm); without it the true contact force
//!      through the whole ForceSensor chain (the weight not simulated);
//! 3.   the control step;
//! 4.   PandaPlant::step_axis(-gap + dx): differential IK, the joint loop and the contact.

#include <memory>
#include <optional>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

struct Trace;
class PandaPlant;

//! Runs a `plant.model: panda` scenario with one controller: the plant, the sensor's calibration
//! on the arm, then the 1 kHz loop. Configure-time code allocates and may throw.
class PandaRun {
 public:
  //! Builds the plant and calibrates the sensor (when `identified`); throws std::invalid_argument
  //! or std::runtime_error.
  PandaRun(const Scenario& scenario, const ImpedanceParams& params);
  ~PandaRun();
  //! Runs the scenario from rest into `trace` (trace.arm holds the arm's samples).
  void run(Trace& trace);
  //! The sensor calibration run on the arm (empty unless `identified`).
  const std::optional<GravityIdentification>& calibration() const noexcept { return calibration_; }
  //! The workpiece.
  const Workpiece& workpiece() const noexcept;
  //! The plant (after run(): in its final state).
  PandaPlant& plant() noexcept { return *plant_; }

 private:
  Scenario scenario_;
  ImpedanceParams params_;
  ImpedanceController controller_{};
  ForceSensor sensor_{};
  std::unique_ptr<PandaPlant> plant_;
  GravityCompensator compensator_{};
  std::optional<GravityIdentification> calibration_{};
};

}  // namespace grindforce::sim
