#pragma once
//! \file sensor_gravity.hpp
//! \brief The tool's weight and the sensor's zero drift in the 1-D plant, and their compensation.
//!
//! Opt-in (`sensor.gravity.enabled: true`). The pressing axis follows the surface normal: at path
//! length s the tool tilts by phi(s) = atan(dx_e/ds) about the base's y axis from hanging straight
//! down, so the sensor's orientation in {B} is R(t) = R_y(phi) * R_x(pi) (sensor z along the
//! pressing axis). The 6-axis sensor reads `-f_e*z + R^T b + F_0` (the workpiece pushes the tool
//! back along -z), with the paper's Tables 1 and 2 as the true tool; the 1-D chain measures its
//! pressing-positive z reading, `f_e + d(t)` with `d(t) = -(R^T b + F_0)_z`. The controller then
//! runs on that reading corrected by one of three methods (`sensor.gravity.compensation`):
//! - `none`: the raw reading, weight and drift included;
//! - `tare`: the reading zeroed once at the start pose, before contact (common practice);
//! - `identified` (the default): a GravityCompensator with parameters identified from
//!   `calibration_poses` synthetic noisy poses (never the true ones).

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/core/status.hpp"
#include "grindforce/sim/environment.hpp"

namespace grindforce::sim {

//! How the controller's force is corrected for the weight and the drift.
enum class GravityCorrection : std::uint8_t {
  none,        //!< the raw reading
  tare,        //!< zeroed once at the start pose
  identified,  //!< full compensation with identified parameters
};

//! Parameters of the weight and drift in the 1-D sensor (`sensor.gravity.*`).
struct SensorGravityParams {
  bool enabled{false};  //!< off by default: the sensor sees the contact force only
  GravityCorrection compensation{GravityCorrection::identified};  //!< none, tare or identified
  GravityParams truth{GravityParams::paper()};                    //!< the true tool and drift (the paper's Tables 1, 2)
  int calibration_poses{10};                                      //!< poses of the simulated calibration; 3..1000
  double calibration_max_tilt_deg{60.0};                          //!< their tilt cone [deg]; 0 < tilt <= 180
  double calibration_force_noise{0.05};                           //!< force noise of the calibration [N]; >= 0
  double calibration_torque_noise{0.002};                         //!< torque noise of the calibration [N*m]; >= 0
  std::uint64_t calibration_seed{1};                              //!< seed of the calibration noise

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "sensor.gravity") const;
};

//! The schema of `sensor.gravity.*`'s numbers: what validate() checks (after the true tool's own
//! check) and docs/parameters.md lists.
inline constexpr std::array<ranges::Field<SensorGravityParams>, 4> kSensorGravityParameters{{
    {{"calibration_poses", "", ranges::closed(3.0, 1000.0), "poses of the simulated calibration", "identified"},
     nullptr,
     &SensorGravityParams::calibration_poses},
    {{"calibration_max_tilt_deg", "deg", ranges::above_up_to(0.0, 180.0), "the calibration poses' tilt cone",
      "identified"},
     &SensorGravityParams::calibration_max_tilt_deg},
    {{"calibration_force_noise", "N", ranges::at_least(0.0), "force noise of the calibration", "identified"},
     &SensorGravityParams::calibration_force_noise},
    {{"calibration_torque_noise", "N*m", ranges::at_least(0.0), "torque noise of the calibration", "identified"},
     &SensorGravityParams::calibration_torque_noise},
}};

//! The weight and drift along the pressing axis as the tool tilts, and the correction of the
//! reading. configure() identifies (allocates, may throw); the per-sample calls are real-time safe.
class SensorGravity {
 public:
  //! Stores the parameters and the surface; when enabled with `identified`, runs the calibration.
  //! Throws std::invalid_argument on bad parameters or a calibration the identification refuses.
  void configure(const SensorGravityParams& params, const SurfaceParams& surface);
  //! True when the weight and drift are simulated.
  bool enabled() const noexcept { return params_.enabled; }
  //! The sensor's orientation in {B} at time t: the pressing axis along the surface normal.
  Eigen::Quaterniond orientation(double t) const noexcept;
  //! The tilt of the pressing axis from the vertical at time t [rad].
  double tilt(double t) const noexcept;
  //! What the weight and drift add to the pressing-positive reading at time t [N]; 0 when disabled.
  double disturbance(double t) const noexcept;
  //! The force the controller runs on, from the reading `f_measured` [N] at time t. Returns the
  //! compensator's status (Status::ok when disabled, or for `none` and `tare`).
  Status correct(double t, double f_measured, double& f_used) const noexcept;
  //! The calibration's result, when `identified` ran one.
  const std::optional<GravityIdentification>& calibration() const noexcept { return calibration_; }

 private:
  SensorGravityParams params_{};
  SurfaceParams surface_{};
  GravityCompensator compensator_{};
  std::optional<GravityIdentification> calibration_{};
  double tare_{0.0};
};

}  // namespace grindforce::sim
