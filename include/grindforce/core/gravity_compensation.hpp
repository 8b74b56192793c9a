#pragma once
//! \file gravity_compensation.hpp
//! \brief The tool's weight and the sensor's zero drift: the model, and its removal every sample.
//!
//! A 6-axis sensor between flange and tool measures, in its own frame {S} (docs/
//! gravity-compensation.md): `F_m = F_e + R^T b + F_0` and `M_m = M_e + r x (R^T b) + M_0`, where
//! `R` is the sensor's orientation in the robot base frame {B}, `b` the tool's weight expressed in
//! {B} (from G and the base's tilt theta1, theta2), `r` the centre of mass in {S} and `F_0, M_0` the
//! zero drift. The compensator inverts it: `F_e = F_m - F_0 - R^T b`, `M_e = M_m - M_0 - r x (R^T b)`.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

#include "grindforce/core/status.hpp"

namespace grindforce {

//! A force and a torque in one frame.
struct Wrench {
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};   //!< force [N]
  Eigen::Vector3d torque{Eigen::Vector3d::Zero()};  //!< torque [N*m]
};

//! What the sensor sees without contact: the tool's weight, its centre of mass, the base's tilt
//! and the zero drift (the spec's unknowns).
struct GravityParams {
  double weight{0.0};                            //!< G, the tool's weight [N]; > 0
  Eigen::Vector3d com{Eigen::Vector3d::Zero()};  //!< r = (x, y, z), centre of mass in {S} [m]; finite
  double tilt_x{0.0};  //!< theta1, the base's tilt about the world's x axis [rad]; |theta1| < pi/2
  double tilt_y{0.0};  //!< theta2, the base's tilt about the world's y axis [rad]; |theta2| < pi/2
  Eigen::Vector3d force_bias{Eigen::Vector3d::Zero()};   //!< F_0, force zero drift in {S} [N]; finite
  Eigen::Vector3d torque_bias{Eigen::Vector3d::Zero()};  //!< M_0, torque zero drift in {S} [N*m]; finite

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "GravityParams") const;
  //! b = (G cos(theta1) sin(theta2), -G sin(theta1), -G cos(theta1) cos(theta2)): the weight in {B} [N].
  Eigen::Vector3d gravity_in_base() const noexcept;
  //! The paper's identified values (Tables 1 and 2), a realistic ground truth.
  static GravityParams paper();
};

//! The wrench the sensor reads at orientation `q` (the sensor in {B}, unit quaternion) with no
//! contact: `(R^T b + F_0, r x (R^T b) + M_0)`. Real-time safe.
Wrench gravity_wrench(const GravityParams& params, const Eigen::Quaterniond& q) noexcept;

//! Removes the tool's weight and the zero drift from every sample.
//!
//! configure() validates and may throw; compensate() is real-time safe: fixed-size types, no heap
//! allocation, no exceptions, no I/O.
class GravityCompensator {
 public:
  //! Largest accepted deviation of |q| from 1; a larger one is Status::input_out_of_range.
  static constexpr double kQuaternionTolerance = 1e-3;

  //! Validates and stores the parameters; throws std::invalid_argument on bad ones.
  void configure(const GravityParams& params);
  //! The contact wrench from the raw wrench `measured` (in {S}) at the sensor's orientation `q` in
  //! {B}. Returns Status::ok; Status::non_finite_input for a NaN or infinite input,
  //! Status::input_out_of_range for a quaternion whose norm is off by more than
  //! kQuaternionTolerance, Status::not_configured before configure(). On a fault `contact` is left
  //! untouched. The quaternion is normalised before use.
  Status compensate(const Eigen::Quaterniond& q, const Wrench& measured, Wrench& contact) const noexcept;

  //! The configured parameters.
  const GravityParams& params() const noexcept { return params_; }
  //! True after a successful configure().
  bool configured() const noexcept { return configured_; }

 private:
  GravityParams params_{};
  Eigen::Vector3d b_{Eigen::Vector3d::Zero()};  // the weight in {B}, precomputed at configure
  bool configured_{false};
};

}  // namespace grindforce
