#pragma once
//! \file panda_plant.hpp
//! \brief The Panda grinding a workpiece, stepped one control sample at a time (differential IK, the
//! joint loop and the contact in MuJoCo; the raw F/T wrench at the end of the sample); behind the
//! plant table as `plant.model: panda`. Physics: docs/control-law.md, "The Panda plant".
//! Configure-time members allocate and may throw; reset(), step_axis(), step_pose(),
//! command_pose() and time() allocate nothing and never throw.

#include <cstdint>
#include <memory>

#include <Eigen/Geometry>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/thin_wall.hpp"

namespace grindforce::sim {

//! What the simulated arm's hardware reports after one control sample.
struct PandaPlantSample {
  //! what the simulated F/T sensor streams, in {S}: contact + the tool's weight + Table 2's drift +
  //! noise (raw, uncompensated) [N, N*m]
  Wrench wrench{};
  Eigen::Quaterniond sensor_orientation{Eigen::Quaterniond::Identity()};  //!< {S} in the base frame
  Eigen::Vector3d tcp_position{Eigen::Vector3d::Zero()};                  //!< the disc centre in the base frame [m]
  //! the tool's position along the pressing axis, pressing-positive, 0 on the (undeformed) surface
  //! path [m] (the 1-D plant's coordinate)
  double x_measured{0.0};
  double f_contact{0.0};  //!< the true normal contact force [N]
};

//! The Panda, its F/T sensor, the tool and the workpiece of one `plant.model: panda` scenario.
class PandaPlant {
 public:
  //! Builds the arm, the workpiece (surface, patch, thin wall) and the start pose by IK (the disc
  //! `plant.gap` above the path's start, the tool axis along the inward normal), then reset().
  //! Throws std::invalid_argument (an unsupported surface, an unreachable start) or
  //! std::runtime_error (MuJoCo).
  explicit PandaPlant(const Scenario& scenario);
  ~PandaPlant();
  PandaPlant(const PandaPlant&) = delete;
  PandaPlant& operator=(const PandaPlant&) = delete;

  //! At rest at the start pose (x = -gap), the thin wall at rest, time 0, the noise restarted.
  void reset() noexcept;
  //! One control sample with the command along the pressing axis (same coordinate as
  //! x_measured): the pose command_pose(time(), x_command) through step_pose().
  void step_axis(double x_command, PandaPlantSample& out) noexcept;
  //! One control sample (scenario sample_time, physics substeps inside) with a full TCP pose
  //! command in the base frame: the disc centre p [m] and the tool's orientation R.
  void step_pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& R, PandaPlantSample& out) noexcept;
  //! The TCP pose that step_axis(x_command) commands at time t [s]: the reference path point at
  //! path length feed_speed * t, moved x_command [m] along the inward normal, the tool axis along
  //! that normal (the start orientation turned with the normal) — so a remote controller can send
  //! full poses.
  void command_pose(double t, double x_command, Eigen::Vector3d& p, Eigen::Quaterniond& R) const noexcept;
  //! The calibration procedure run on this arm in free air: the `sensor.gravity.calibration_poses`
  //! orientations of suggest_poses() within `calibration_max_tilt_deg` of the tool hanging down,
  //! each reached by IK from the start pose with the disc 0.1 m above the path's start; at each,
  //! the arm held static reads its actual orientation and the static wrench plus Table 2's drift
  //! plus `calibration_force_noise` / `calibration_torque_noise` per axis (a static reading
  //! averaged, quieter than one streamed sample) drawn from `seed`; then identify_gravity().
  //! Restores reset() afterwards. Allocates; throws what identify_gravity() throws.
  GravityIdentification calibrate(std::uint64_t seed);
  //! Time since reset() [s]: the number of steps times the sample time.
  double time() const noexcept { return static_cast<double>(steps_) * sample_time_; }

  //! What the hardware reports at rest after reset(), before any step, without noise (what a tare
  //! averages to).
  const PandaPlantSample& rest_sample() const noexcept { return rest_; }
  //! The true tool and drift the wrench carries (Table 1's tool as modelled, Table 2's drift, a level base).
  const GravityParams& truth() const noexcept { return truth_; }
  //! The workpiece's surface.
  const Workpiece& workpiece() const noexcept { return workpiece_; }
  //! The thin wall's mode (disabled: rigid).
  const ThinWall& thin_wall() const noexcept { return wall_; }
  //! The tool's path length along the workpiece at the end of the last step [m].
  double path_position() const noexcept { return path_; }
  //! The contact stiffness under the tool at the end of the last step [N/m].
  double contact_stiffness() const noexcept { return stiffness_; }
  //! The arm (joints, torques, saturations).
  const PandaArm& arm() const noexcept { return *arm_; }

 private:
  // the contact at the arm's current state: penetration [m], its rate [m/s], normal, path length
  struct Contact {
    double penetration{0.0};
    double rate{0.0};
    double distance{0.0};
    double path{0.0};
    Eigen::Vector3d normal{Eigen::Vector3d::UnitZ()};
    Eigen::Vector3d position{Eigen::Vector3d::Zero()};
    Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
  };
  Contact contact_now() const noexcept;
  void observe(PandaPlantSample& out, bool noisy) noexcept;

  EnvironmentParams environment_{};
  double sample_time_{0.001};
  int substeps_{2};
  double friction_{0.3};
  double gap_{0.0};
  double feed_speed_{0.0};
  bool noisy_{false};
  double force_noise_{0.0};
  double torque_noise_{0.0};
  std::uint64_t seed_{1};
  SensorGravityParams gravity_{};
  std::unique_ptr<PandaArm> arm_;
  Workpiece workpiece_{};
  ThinWall wall_{};
  PandaVector q_start_{};
  Eigen::Matrix3d R_start_{Eigen::Matrix3d::Identity()};
  GravityParams truth_{};
  PandaPlantSample rest_{};
  RandomEngine rng_{};
  NormalDistribution noise_{};
  std::uint64_t steps_{0};
  // the contact at the arm's state as observe() last computed it: the next step's first physics
  // step starts from that state, so it reads this instead of computing it again
  Contact contact_{};
  double path_{0.0};
  double stiffness_{0.0};
};

}  // namespace grindforce::sim
