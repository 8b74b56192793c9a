#pragma once
//! \file chain_kinematics.hpp
//! \brief The Panda's forward kinematics and site Jacobian for the differential IK, as MuJoCo computes them.
//!
//! The IK evaluates the TCP pose and Jacobian at the joint targets every control sample. MuJoCo
//! does it with mj_kinematics, mj_comPos and mj_jacSite on a second mjData, which compute every
//! body's frame, inertia and motion dof for one site. SerialChainKinematics computes only what the
//! site needs, for a chain of hinge joints, with MuJoCo 2.2's operations in MuJoCo's order: the
//! results are the same doubles (a test compares them bit for bit with MuJoCo's on random
//! configurations), so the arm's traces are those of the MuJoCo calls, in about a third of the time
//! (`BM_TcpJacobianChain` against `BM_TcpJacobianMujoco`).
//! The order matters where it is not obvious: the translational Jacobian is MuJoCo's
//! `axis x (com - anchor) + axis x (site - com)` about the chain's centre of mass, not
//! `axis x (site - anchor)`; a quaternion is renormalised (times 1/|q|) after every body.

#include <array>

#include "grindforce/sim/panda_description.hpp"

struct mjModel_;

namespace grindforce::sim {

//! A site's frame and its Jacobian at one configuration, in MuJoCo's layout.
struct SiteKinematics {
  std::array<double, 3> position{};             //!< the site's position in the base frame [m]
  std::array<double, 9> rotation{};             //!< the site's orientation, row-major 3x3
  std::array<double, 3 * kPandaJoints> jacp{};  //!< translational Jacobian, row-major 3 x 7 [m/rad]
  std::array<double, 3 * kPandaJoints> jacr{};  //!< rotational Jacobian, row-major 3 x 7 [1]
};

//! The forward kinematics of the arm's serial chain to one site: the model's constants copied
//! once (configure time), evaluated allocation-free.
class SerialChainKinematics {
 public:
  //! Bodies after the world body: link0 ... link7, the flange and the tool.
  static constexpr int kBodies = 10;

  //! The chain of `m` (the project's Panda MJCF compiled) to the site `site`; throws
  //! std::invalid_argument when the model is not a serial chain of kPandaJoints hinges (one a
  //! body at most) ending at the site's body.
  SerialChainKinematics(const mjModel_* m, int site);

  //! The site's frame and Jacobian at joint positions q [rad].
  void evaluate(const PandaVector& q, SiteKinematics& out) const noexcept;

 private:
  //! One body: its frame in the parent's, its centre of mass and mass, its hinge (if any).
  struct Body {
    std::array<double, 3> pos{};     //!< position in the parent's frame [m]
    std::array<double, 4> quat{};    //!< orientation in the parent's frame (w, x, y, z)
    std::array<double, 3> ipos{};    //!< centre of mass in the body's frame [m]
    bool sameframe{false};           //!< the centre of mass frame is the body frame
    double mass{0.0};                //!< [kg]
    int joint{-1};                   //!< the hinge's index, or -1 for a fixed body
    std::array<double, 3> axis{};    //!< the hinge's axis in the body's frame
    std::array<double, 3> anchor{};  //!< the hinge's position in the body's frame [m]
    double qpos0{0.0};               //!< the hinge's reference position [rad]
  };
  std::array<Body, kBodies> bodies_{};
  std::array<double, 3> site_pos_{};   //!< the site in its body's frame [m]
  std::array<double, 4> site_quat_{};  //!< the site's orientation in its body's frame
  bool site_sameframe_{false};         //!< the site frame is its body's frame
};

}  // namespace grindforce::sim
