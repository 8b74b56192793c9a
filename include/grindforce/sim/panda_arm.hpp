#pragma once
//! \file panda_arm.hpp
//! \brief The Panda in MuJoCo: the model, its position loop and the tool, and the workpiece's surface.
//!
//! The robot side is an industrial arm that opens only a position loop: every control sample a TCP
//! pose command becomes joint targets by damped-least-squares differential IK on the TCP site's
//! Jacobian (MuJoCo's numbers, by SerialChainKinematics; a null-space posture term and joint-limit
//! avoidance), and a joint PD with gravity
//! compensation tracks them at the physics rate (`plant.panda.physics_substeps` steps per control
//! sample; 2 by default, 0.5 ms). The tool-workpiece contact force is computed outside (PandaPlant,
//! panda_plant.hpp) and applied to the tool body through `xfrc_applied`, so the F/T sensor between
//! flange and tool feels it. The workpiece follows `plant.environment.surface`: `flat` a plate,
//! `slope` an inclined plane, `arc` a cylinder of radius R (axis horizontal, across the feed).

#include <array>
#include <cstddef>
#include <memory>

#include <Eigen/Geometry>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/panda_description.hpp"

namespace grindforce::sim {

//! One control sample of the arm: joints, commanded torques and the tool's pose.
struct ArmSample {
  PandaVector q{};               //!< joint positions [rad]
  PandaVector qd{};              //!< joint velocities [rad/s]
  PandaVector tau{};             //!< commanded joint torques (PD + gravity compensation) [N*m]
  std::array<double, 7> tool{};  //!< disc centre x, y, z [m] and orientation w, x, y, z in the base
};

//! The workpiece's surface in the base frame, parametrised by the path length s along the feed.
struct Workpiece {
  SurfaceProfile profile{SurfaceProfile::flat};  //!< flat plate, slope (inclined plane) or arc (cylinder)
  Eigen::Vector3d start{0.4, 0.0, 0.2};          //!< the path's start on the surface [m]
  double angle{0.0};                             //!< slope angle [rad]; positive recedes from the tool along the feed
  double radius{0.5};                            //!< cylinder radius [m]
  double center{0.15};                           //!< path length of the cylinder's apex [m]
  double heading{0.0};  //!< the feed's direction in the base's xy plane, from +x towards +y [rad]

  //! The surface point at path length s [m].
  Eigen::Vector3d point(double s) const noexcept;
  //! The outward unit normal at path length s.
  Eigen::Vector3d normal(double s) const noexcept;
  //! Signed distance of p above the surface [m] and the outward normal at its nearest point.
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d& n) const noexcept;
  //! The path length s [m] of the surface point nearest to p (point(s) is p's foot on the surface).
  double path_position(const Eigen::Vector3d& p) const noexcept;
};

//! The Panda in MuJoCo with its position-controlled joints, the F/T sensor, the tool and the
//! workpiece. configure-time code allocates and may throw; step() is allocation-free.
class PandaArm {
 public:
  //! Loads the project's MJCF (panda_mjcf) at physics timestep `timestep`, or the same model the
  //! build compiled from it (panda_compiled_model.hpp); throws std::runtime_error.
  explicit PandaArm(double timestep, const PandaToolParams& tool = {});
  ~PandaArm();
  //! Whether the model is the one the build compiled (else its MJCF was compiled here).
  bool precompiled() const noexcept;
  PandaArm(const PandaArm&) = delete;
  PandaArm& operator=(const PandaArm&) = delete;

  //! Puts the arm at rest at q (velocities zero, targets q) and recomputes the kinematics.
  void set_configuration(const PandaVector& q) noexcept;
  //! The flange body's pose in the base frame.
  Eigen::Isometry3d flange_pose() const noexcept;
  //! The disc centre (site `tcp`) pose in the base frame.
  Eigen::Isometry3d tcp_pose() const noexcept;
  //! The F/T site's orientation in the base frame.
  Eigen::Quaterniond sensor_orientation() const noexcept;
  //! The gravity torques at the current configuration from MuJoCo's inverse dynamics (mj_rne).
  PandaVector gravity_torques() noexcept;
  //! The raw 6-axis wrench the tool exerts on the sensor, in {S}, for the arm held static by
  //! gravity compensation at the current configuration (no contact).
  Wrench static_sensor_wrench() noexcept;
  //! Solves the IK for a TCP pose from the current configuration (many DLS iterations); returns
  //! the position error left [m].
  double solve_ik(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, int iterations) noexcept;
  //! The joint targets [rad] that solve_ik's `iterations` steps reach from the targets `q` [rad]
  //! towards (p, R), the same numbers, the arm left as it is: const, so several may run at once.
  PandaVector ik_targets(const PandaVector& q, const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                         int iterations) const noexcept;
  //! One differential-IK step of the joint targets towards the TCP pose (p, R) over `dt` [s].
  void ik_step(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, double dt) noexcept;
  //! The disc centre's position [m] and linear velocity [m/s] in the base frame, current state.
  void tcp_motion(Eigen::Vector3d& p, Eigen::Vector3d& v) const noexcept;
  //! Advances the physics one timestep with the joint PD tracking the targets and `force` [N]
  //! (base frame) applied to the tool at `point` [m], then computes the new state's positions and
  //! velocities (MuJoCo's mj_step2, then mj_step1 of the next step, through SerialChainKinematics:
  //! the same numbers). With `sense` false the F/T sensor is not computed (sensor_wrench() keeps the
  //! previous reading); the motion is the same.
  void physics_step(const Eigen::Vector3d& force, const Eigen::Vector3d& point, bool sense = true) noexcept;
  //! The raw wrench the tool exerts on the sensor in {S}, as of the last physics step.
  Wrench sensor_wrench() const noexcept;
  //! Current joint positions, velocities and last commanded torques, and the tool pose.
  void sample(ArmSample& out) const noexcept;
  //! Joint targets of the position loop [rad].
  const PandaVector& targets() const noexcept { return q_ref_; }
  //! Number of physics steps whose commanded torque exceeded a limit (then saturated).
  std::size_t saturations() const noexcept { return saturations_; }
  //! Starts the saturation count again (a run's start).
  void clear_saturations() noexcept { saturations_ = 0; }
  //! The PD gains per joint: stiffness [N*m/rad] and damping [N*m*s/rad].
  static PandaVector stiffness();
  //! The joint damping (derivative gain) per joint [N*m*s/rad].
  static PandaVector damping();
  //! The posture the null-space term pulls towards (the Panda's "ready" pose) [rad].
  static PandaVector rest_posture();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PandaVector q_ref_{};
  PandaVector qd_ref_{};
  std::size_t saturations_{0};
};

//! True when the library was built with MuJoCo (GRINDFORCE_WITH_MUJOCO).
bool panda_available() noexcept;

}  // namespace grindforce::sim
