#pragma once
//! \file calibration_io.hpp
//! \brief Calibration files: pose CSV in and out, the calibration YAML out and back in (the files
//! the GravityCompensator is configured from; used by `calibrate`, the simulator and the runtime).
//!
//! Pose CSV: the header `qw,qx,qy,qz,fx,fy,fz,mx,my,mz`, then one pose per row: the sensor's
//! orientation in {B} as a unit quaternion, then the raw wrench in {S} [N, N*m]. Reading is strict:
//! exactly those ten columns, every cell a finite number, every quaternion's norm within 1e-3 of 1,
//! at least 3 rows; an error names the row and the column.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/core/gravity_identification.hpp"

namespace grindforce::io {

//! The exact header line of a pose CSV (without the newline).
inline constexpr std::string_view kPoseCsvHeader = "qw,qx,qy,qz,fx,fy,fz,mx,my,mz";

//! The exact header line of a suggested-orientations CSV (without the newline).
inline constexpr std::string_view kOrientationCsvHeader = "qw,qx,qy,qz";

//! Reads a pose CSV. Throws std::invalid_argument "<source>: row R (line L), column C 'name': ..."
//! on a missing or extra column, a non-numeric or non-finite cell, a quaternion whose norm is off
//! by more than 1e-3, or fewer than 3 rows. Rows are numbered from 1 after the header.
std::vector<GravityPose> parse_poses_csv(std::string_view text, std::string_view source);

//! A pose CSV (header, then one row per pose; shortest round-trip decimals).
std::string poses_csv(std::span<const GravityPose> poses);

//! Orientations as CSV with the header kOrientationCsvHeader.
std::string orientations_csv(std::span<const Eigen::Quaterniond> orientations);

//! The exact header of a calibration-wrench CSV (without the newline).
inline constexpr std::string_view kCalibrationWrenchCsvHeader =
    "pose,fx,fy,fz,mx,my,mz,fx_compensated,fy_compensated,fz_compensated,mx_compensated,my_compensated,mz_compensated";

//! Each pose's raw wrench and the wrench left after compensating it with `params` (zero, up to
//! noise, for a good calibration of contact-free poses), as CSV with kCalibrationWrenchCsvHeader;
//! poses numbered from 1.
std::string calibration_wrench_csv(std::span<const GravityPose> poses, const GravityParams& params);

//! The calibration as YAML: weight_N, com_m (3), tilt_deg (theta1, theta2), force_bias_N (3),
//! torque_bias_Nm (3), residual_rms {force_N (3), torque_Nm (3)}, condition {torque_step,
//! force_step}, poses, outliers (1-based pose numbers, i.e. CSV data rows).
std::string calibration_yaml(const GravityIdentification& calibration);

//! The parameters of a calibration YAML (as calibration_yaml writes it; residual_rms, condition,
//! poses and outliers are allowed and ignored). Throws std::invalid_argument naming the source and
//! the key on a missing, unknown or malformed key, or a parameter out of range.
GravityParams parse_calibration_yaml(std::string_view text, std::string_view source);

}  // namespace grindforce::io
