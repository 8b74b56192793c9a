#include "grindforce/core/gravity_compensation.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce {
namespace {

// every component of a vector finite, named prefix.field.x, .y, .z
void require_finite_vector(const std::string& field, const Eigen::Vector3d& v) {
  static constexpr const char* axes[] = {".x", ".y", ".z"};
  for (int i = 0; i < 3; ++i) validation::require_finite(field + axes[i], v[i]);
}

// the paper's Tables 1 and 2 give the tilt in degrees
constexpr double radians(double deg) noexcept { return deg * std::numbers::pi / 180.0; }

}  // namespace

void GravityParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  namespace v = validation;
  // the weight and the base's tilt (beyond +-90 deg the tilt would not be unique)
  v::require_greater(p + "weight", weight, 0.0);
  v::require_open_interval(p + "tilt_x", tilt_x, -std::numbers::pi / 2, std::numbers::pi / 2);
  v::require_open_interval(p + "tilt_y", tilt_y, -std::numbers::pi / 2, std::numbers::pi / 2);
  // the centre of mass and the zero drift
  require_finite_vector(p + "com", com);
  require_finite_vector(p + "force_bias", force_bias);
  require_finite_vector(p + "torque_bias", torque_bias);
}

Eigen::Vector3d GravityParams::gravity_in_base() const noexcept {
  const double c1 = std::cos(tilt_x), s1 = std::sin(tilt_x);
  const double c2 = std::cos(tilt_y), s2 = std::sin(tilt_y);
  return {weight * c1 * s2, -weight * s1, -weight * c1 * c2};
}

GravityParams GravityParams::paper() {
  GravityParams p;
  p.weight = 8.956;
  p.com = {-0.0020, -0.0053, 0.0455};
  p.tilt_x = radians(0.8052);
  p.tilt_y = radians(1.8096);
  p.force_bias = {0.6382, -0.4779, 0.5209};
  p.torque_bias = {0.0295, 0.0134, -0.0379};
  return p;
}

Wrench gravity_wrench(const GravityParams& params, const Eigen::Quaterniond& q) noexcept {
  // the weight seen in the sensor frame, then its moment about the sensor's origin
  const Eigen::Vector3d weight = q.normalized().toRotationMatrix().transpose() * params.gravity_in_base();
  return Wrench{weight + params.force_bias, params.com.cross(weight) + params.torque_bias};
}

void GravityCompensator::configure(const GravityParams& params) {
  params.validate();
  params_ = params;
  b_ = params.gravity_in_base();
  configured_ = true;
}

Status GravityCompensator::compensate(const Eigen::Quaterniond& q, const Wrench& measured,
                                      Wrench& contact) const noexcept {
  // refuse before touching the output
  if (!configured_) return Status::not_configured;
  if (!q.coeffs().allFinite() || !measured.force.allFinite() || !measured.torque.allFinite())
    return Status::non_finite_input;
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionTolerance)) return Status::input_out_of_range;
  // the weight in the sensor frame, removed with its moment and the zero drift
  Eigen::Quaterniond unit = q;
  unit.coeffs() /= norm;
  const Eigen::Vector3d weight = unit.toRotationMatrix().transpose() * b_;
  contact.force = measured.force - params_.force_bias - weight;
  contact.torque = measured.torque - params_.torque_bias - params_.com.cross(weight);
  return Status::ok;
}

}  // namespace grindforce
