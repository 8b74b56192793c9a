#pragma once
//! \file panda_description.hpp
//! \brief The Franka Emika Panda as published (Franka's datasheet, Gaz et al. 2019): modified-DH kinematics, joint
//! limits, Gaz et al.'s inertial parameters, and the project's MJCF model written from them.
//!
//! The MJCF has one body per MDH link frame (link1..link7, each with a hinge about its z axis), a
//! fixed `flange` body 0.107 m along link 7's z axis, and the grinding tool as the body `tool` below
//! the flange. The 6-axis force/torque sensor is the site `ft_site` at the tool body's origin (the
//! flange face, sensor z along the tool axis), read by the MuJoCo sensors `ft_force` and
//! `ft_torque`; `tcp` is the centre of the grinding disc's face. No code here depends on MuJoCo.

#include <array>
#include <string>

#include <Eigen/Geometry>

namespace grindforce::sim {

//! Number of arm joints.
inline constexpr int kPandaJoints = 7;

//! A joint-space vector of the arm.
using PandaVector = std::array<double, kPandaJoints>;

//! One row of the modified (Craig) DH table: T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d).
struct MdhRow {
  double a;      //!< link length a [m]
  double d;      //!< link offset d [m]
  double alpha;  //!< link twist alpha [rad]
};

//! The published modified-DH rows of joints 1..7, then the flange (theta = 0).
std::array<MdhRow, kPandaJoints + 1> panda_mdh();

//! The Panda's joint limits (Franka documentation, the current edition).
struct PandaLimits {
  PandaVector q_min;    //!< lower position limit [rad]
  PandaVector q_max;    //!< upper position limit [rad]
  PandaVector qd_max;   //!< velocity limit [rad/s]
  PandaVector tau_max;  //!< torque limit [N*m]
};

//! The published joint limits.
PandaLimits panda_limits();

//! The inertial parameters of one link in its MDH frame.
struct LinkInertia {
  double mass;                    //!< mass [kg]
  Eigen::Vector3d com;            //!< centre of mass in the link frame [m]
  std::array<double, 6> inertia;  //!< about the CoM, link-frame axes: Ixx Iyy Izz Ixy Ixz Iyz [kg*m^2]
};

//! Gaz et al. 2019's identified inertial parameters of links 1..7 (c1z filled with -0.04762).
std::array<LinkInertia, kPandaJoints> panda_gaz_inertia();

//! The grinding tool on the flange.
struct PandaToolParams {
  double weight{8.542};                           //!< the tool's true weight [N]
  Eigen::Vector3d com{-0.0020, -0.0053, 0.0455};  //!< centre of mass in the sensor frame [m] (Table 1)
  double disc_radius{0.025};                      //!< grinding disc radius [m] (Ø50 mm)
  double length{0.09};                            //!< sensor origin to the disc's face along the tool axis [m]
  double gravity{9.81};                           //!< gravitational acceleration of the model [m/s^2]
};

//! The arm's joint damping, the joint PD's derivative gain per joint [N*m*s/rad] (PandaArm::damping()).
PandaVector panda_joint_damping();

//! The Panda with the tool as MJCF text, at timestep `timestep` [s] with joint damping `damping`
//! [N*m*s/rad] (the joint PD's derivative gains, integrated implicitly by MuJoCo's Euler scheme).
std::string panda_mjcf(const PandaToolParams& tool, double timestep, const PandaVector& damping);

//! The flange's pose in the base frame by the modified-DH forward kinematics (the reference the
//! MuJoCo model is tested against).
Eigen::Isometry3d panda_mdh_flange(const PandaVector& q);

}  // namespace grindforce::sim
