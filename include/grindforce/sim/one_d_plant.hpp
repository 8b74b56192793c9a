#pragma once
//! \file one_d_plant.hpp
//! \brief What the plants along one pressing axis share: the sensor's nominal pose and the tool's
//! weight and drift as the axis tilts with the surface (sensor_gravity.hpp).
//!
//! The nominal geometry starts the TCP at (400, 0, 200) mm and presses along -z of the base; the
//! plant itself (make_one_d_plant, make_pad_plant) is built through the plant table (plant.hpp).

#include <Eigen/Geometry>

#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/sim/plant.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce::sim {

//! The acceleration the 1-D plant's sensor carries `plant.tool_mass` times: the backward second
//! difference (x(k) - 2 x(k-1) + x(k-2)) / ts^2 of the tool's positions [m/s^2]; the identification's
//! fit reads the same difference of the measured positions.
constexpr double tool_acceleration(double x, double x1, double x2, double ts) noexcept {
  return (x - 2.0 * x1 + x2) / (ts * ts);
}

//! The sensor of a plant along one axis: its pose and what the weight and drift add to its reading.
//! configure() may allocate and throw; observe() and tare() are real-time safe.
class AxisSensor {
 public:
  //! Stores the start and configures the weight and drift (`sensor.gravity`, which calibrates with
  //! `identified`); throws std::invalid_argument.
  void configure(const Scenario& scenario);
  //! The sensor's pose, the TCP's start and the other axes at rest (hanging down, no weight): a
  //! plant's reset() calls it before its first observe().
  void rest(PlantReading& out) const noexcept;
  //! Fills what the hardware shows at time t [s] with the tool at x [m] and `f_sensor` [N] through
  //! the sensor: the TCP, f_sensed and, when the weight is simulated, the pose and the wrench with the
  //! weight and drift (f_sensed includes them then); returns f_sensed [N].
  double observe(double t, double x, double f_sensor, PlantReading& out) const noexcept {
    out.x_measured = x;
    out.position.z() = 0.2 - (x - x_start_);
    out.f_sensed = f_sensor;
    return gravity_.enabled() ? observe_weight(t, f_sensor, out) : f_sensor;
  }
  //! The weight and drift at the start pose [N] (0 when not simulated).
  double tare() const noexcept { return gravity_.disturbance(0.0); }
  //! The calibration from synthetic noisy poses of the true tool (`sensor.gravity.calibration_*`).
  GravityIdentification calibrate() const;
  //! The start along the pressing axis [m].
  double x_start() const noexcept { return x_start_; }

 private:
  double observe_weight(double t, double f_sensor, PlantReading& out) const noexcept;

  SensorGravity gravity_{};
  SensorGravityParams params_{};
  SurfaceParams surface_{};
  GravityParams truth_{};
  Eigen::Quaterniond down_{Eigen::Quaterniond::Identity()};
  double x_start_{0.0};
};

}  // namespace grindforce::sim
