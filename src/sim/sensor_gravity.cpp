#include "grindforce/sim/sensor_gravity.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::sim {

namespace v = grindforce::validation;

void SensorGravityParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  truth.validate(p + "truth");
  v::require_fields(prefix, *this, kSensorGravityParameters);
}

void SensorGravity::configure(const SensorGravityParams& params, const SurfaceParams& surface) {
  params.validate();
  surface_ = surface;
  params_ = params;
  calibration_.reset();
  // the calibration: synthetic noisy poses of the true tool, identified as a robot would be
  if (params.enabled && params.compensation == GravityCorrection::identified) {
    const auto orientations = suggest_poses(static_cast<std::size_t>(params.calibration_poses),
                                            params.calibration_max_tilt_deg);
    RandomEngine rng(params.calibration_seed);
    const auto poses = synthesize_poses(params.truth, orientations, params.calibration_force_noise,
                                        params.calibration_torque_noise, rng);
    calibration_ = identify_gravity(poses);
    compensator_.configure(calibration_->params);
  }
  // the tare: the reading at the start pose, before contact
  tare_ = disturbance(0.0);
}

double SensorGravity::tilt(double t) const noexcept {
  // the surface's slope along the feed, by a central difference of its position
  constexpr double h = 1e-6;
  const double s = surface_.feed_speed * t;
  return std::atan((surface_.position(s + h) - surface_.position(s - h)) / (2.0 * h));
}

Eigen::Quaterniond SensorGravity::orientation(double t) const noexcept {
  // hanging down (sensor z along the base's -z), tilted about the base's y axis by the normal
  return Eigen::AngleAxisd(tilt(t), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX());
}

double SensorGravity::disturbance(double t) const noexcept {
  if (!params_.enabled) return 0.0;
  return -gravity_wrench(params_.truth, orientation(t)).force.z();
}

Status SensorGravity::correct(double t, double f_measured, double& f_used) const noexcept {
  // off, raw or tared: no model needed
  if (!params_.enabled || params_.compensation == GravityCorrection::none) {
    f_used = f_measured;
    return Status::ok;
  }
  if (params_.compensation == GravityCorrection::tare) {
    f_used = f_measured - tare_;
    return Status::ok;
  }
  // the 6-axis wrench whose z the 1-D chain measured (the other axes carry the weight alone)
  const Eigen::Quaterniond q = orientation(t);
  Wrench measured = gravity_wrench(params_.truth, q);
  measured.force.z() = -f_measured;
  Wrench contact;
  const Status status = compensator_.compensate(q, measured, contact);
  if (status == Status::ok) f_used = -contact.force.z();
  return status;
}

}  // namespace grindforce::sim
