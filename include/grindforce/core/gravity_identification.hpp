#pragma once
//! \file gravity_identification.hpp
//! \brief Identifies the tool's weight, centre of mass, the base's tilt and the sensor's zero drift
//! from static, contact-free poses (docs/gravity-compensation.md, paper Eq. 38-46).
//!
//! Two linear least-squares steps, each solved by a column-pivoting Householder QR (never the
//! normal equations): the torque equation gives r and a = M_0 - r x F_0, the force equation gives
//! b and F_0; then G = |b|, theta1 = asin(-b_y/G), theta2 = atan2(b_x, -b_z) and M_0 = a + r x F_0.
//! Configuration-time code: it allocates and throws std::invalid_argument on a pose set that cannot
//! determine the unknowns, with the reason and the orientations to add.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/random.hpp"

namespace grindforce {

//! One static pose without contact: the sensor's orientation in {B} and the raw wrench in {S}.
struct GravityPose {
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  //!< sensor in {B}, unit quaternion
  Wrench wrench{};                                                 //!< raw wrench in {S} [N, N*m]
};

//! How identify_gravity() judges a pose set.
struct IdentificationOptions {
  //! Two orientations closer than this count as one [deg]; > 0.
  double min_separation_deg{2.0};
  //! A step whose condition number exceeds this is rejected as rank-deficient [-]; > 1.
  double max_condition{1e8};
  //! A pose whose residual exceeds this many times the median pose residual is an outlier [-]; > 1.
  double outlier_factor{5.0};
  //! Force residuals below this never make an outlier (noiseless data) [N]; >= 0.
  double outlier_floor_force{1e-6};
  //! Torque residuals below this never make an outlier (noiseless data) [N*m]; >= 0.
  double outlier_floor_torque{1e-7};

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "IdentificationOptions") const;
};

//! What identify_gravity() found.
struct GravityIdentification {
  GravityParams params{};  //!< the identified parameters
  //! Per-axis RMS of the force left after compensating the calibration poses [N].
  Eigen::Vector3d force_rms{Eigen::Vector3d::Zero()};
  //! Per-axis RMS of the torque left after compensating the calibration poses [N*m].
  Eigen::Vector3d torque_rms{Eigen::Vector3d::Zero()};
  double torque_condition{0.0};         //!< condition number of the torque step's 3N x 6 regressor [-]
  double force_condition{0.0};          //!< condition number of the force step's 3N x 6 regressor [-]
  std::size_t poses{0};                 //!< number of poses used
  std::vector<std::size_t> outliers;    //!< 0-based indices of poses whose residual is far outside the rest
  std::vector<double> force_residual;   //!< per pose, |F_e| after compensation [N]
  std::vector<double> torque_residual;  //!< per pose, |M_e| after compensation [N*m]
};

//! The two least-squares steps on `poses`. Throws std::invalid_argument when the set cannot
//! determine the unknowns: fewer than 3 poses or 3 distinct orientations, fewer than 3 distinct
//! directions of the weight in {S} (rotations about the vertical do not change it), or all
//! rotations about one axis (the force step is then rank-deficient); the message says which poses
//! are alike and which orientations to add.
GravityIdentification identify_gravity(std::span<const GravityPose> poses, const IdentificationOptions& options = {});

//! The condition numbers (torque step, force step) the poses' orientations would give for a tool
//! `nominal`, without measurements; for judging a pose set before driving the robot to it.
std::pair<double, double> pose_set_condition(std::span<const Eigen::Quaterniond> orientations,
                                             const GravityParams& nominal);

//! Most poses a pose set may have (suggested, synthesized or identified from): 10^6.
inline constexpr std::size_t kMaxPoses = 1000000;

//! `n` orientations of the sensor in {B} for a tool hanging straight down at the home pose
//! (sensor z along the base's -z): the tool axis spread evenly over the cone of half-angle
//! `max_tilt_deg` about the vertical (a Fibonacci spiral by area, the first pose at home) and a
//! spin about the tool axis advancing by the golden angle. Deterministic. Throws
//! std::invalid_argument unless 3 <= n <= kMaxPoses and 0 < max_tilt_deg <= 180.
std::vector<Eigen::Quaterniond> suggest_poses(std::size_t n, double max_tilt_deg);

//! Synthetic poses: the raw wrench `truth` gives at each orientation, plus Gaussian noise of
//! `force_noise` [N] and `torque_noise` [N*m] per axis drawn from `rng`.
std::vector<GravityPose> synthesize_poses(const GravityParams& truth, std::span<const Eigen::Quaterniond> orientations,
                                          double force_noise, double torque_noise, RandomEngine& rng);

}  // namespace grindforce
