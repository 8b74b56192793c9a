#pragma once
//! \file chain_kinematics.hpp
//! \brief The Panda's kinematics, velocities and F/T sensor as MuJoCo 2.2 computes them, for its chain alone.
//!
//! Three quarters of an arm run were MuJoCo's calls, most of them generic code for one chain of 7
//! hinges: the IK's TCP frame and Jacobian at the joint targets (mj_kinematics, mj_comPos,
//! mj_jacSite on a second mjData) every sample, and per physics step the kinematics, the centres of
//! mass, the velocities, the bias forces, the mass matrix and its factorisation, the smooth
//! acceleration, the F/T sensor and the Euler step. SerialChainKinematics computes those for this
//! chain with MuJoCo 2.2's operations in MuJoCo's order, and calls MuJoCo for the rest of a step
//! (collision, the constraints and their solver, actuation, the passive forces of tendons and
//! fluids, the position and velocity sensors, energy and the checks' resets) whenever the model or
//! the state gives those something to do. Where they have nothing to do (no contact, equality,
//! friction loss or limit within its margin; no actuator, tendon, fluid, camera or light; all
//! sensors at the acceleration stage; no bad value), the step writes the few numbers they would
//! write (the counts, the joints' spring and damper forces, a zero actuator and constraint force,
//! the acceleration and its warm start the smooth one, zero energy), as MuJoCo 2.2.2's code does;
//! only the timers' call counts and the stack's high-water mark, which are statistics of the calls
//! made, differ. The results are the same doubles, so the arm's traces
//! are MuJoCo's, bit for bit (tests compare configurations, whole steps and every array and count
//! of the state with MuJoCo's own, and the limits and checks at their edges). A run took 0.65 of
//! MuJoCo's time, and 0.94 of that again once the idle calls were left out (BM_PandaFlat10s). The
//! order matters where it is not obvious:
//! floating-point addition is not associative, so every grouping is MuJoCo's: the translational
//! Jacobian is `axis x (com - anchor) + axis x (site - com)` about the chain's centre of mass, not
//! `axis x (site - anchor)`; a quaternion is renormalised (times 1/|q|) after every body; a
//! 6-vector dot product is summed as Debian's MuJoCo build sums it, `((p0 + p2) + (p1 + p3)) +
//! (p4 + p5)`. The file is compiled with -ffp-contract=off, so that no multiply-add is fused.

#include <array>

#include "grindforce/sim/panda_description.hpp"

struct mjModel_;
struct mjData_;

namespace grindforce::sim {

//! A site's frame and its Jacobian at one configuration, in MuJoCo's layout.
struct SiteKinematics {
  std::array<double, 3> position{};             //!< the site's position in the base frame [m]
  std::array<double, 9> rotation{};             //!< the site's orientation, row-major 3x3
  std::array<double, 3 * kPandaJoints> jacp{};  //!< translational Jacobian, row-major 3 x 7 [m/rad]
  std::array<double, 3 * kPandaJoints> jacr{};  //!< rotational Jacobian, row-major 3 x 7 [1]
};

//! The forward kinematics of the arm's serial chain: the model's constants copied once (configure
//! time), evaluated allocation-free, for the IK's site alone (evaluate) or for the whole position
//! stage of a physics step (forward).
class SerialChainKinematics {
 public:
  //! Bodies after the world body: link0 ... link7, the flange and the tool.
  static constexpr int kBodies = 10;
  //! The most geoms, and the most sites, the model may have.
  static constexpr int kMaxAttached = 4;

  //! The chain of `m` (the project's Panda MJCF compiled) and its site `site` for evaluate();
  //! throws std::invalid_argument when the model is not a serial chain of kPandaJoints hinges (one a
  //! body at most) ending at the site's body, or carries more than kMaxAttached geoms or sites.
  SerialChainKinematics(const mjModel_* m, int site);

  //! The site's frame and Jacobian at joint positions q [rad]: mj_kinematics, mj_comPos and
  //! mj_jacSite's numbers.
  void evaluate(const PandaVector& q, SiteKinematics& out) const noexcept;

  //! Everything mj_kinematics and mj_comPos write into `d` (of the model this was built from) at
  //! d's joint positions: the bodies' frames and centres of mass, the hinges' anchors and axes, the
  //! geoms' and sites' frames, the subtrees' centres of mass, the inertias and the motion dofs.
  void forward(mjData_* d) const noexcept;

  //! forward(d), and evaluate(q, out) alongside: the two chains' operations interleaved, so both
  //! take little more time than one.
  void forward(mjData_* d, const PandaVector& q, SiteKinematics& out) const noexcept;

  //! What MuJoCo 2.2's mj_fwdVelocity writes into `d` (of model `m`, without tendons or
  //! actuators): the bodies' velocities and the dofs' rates (mj_comVel), the passive forces
  //! (mj_passive's springs and dampers; MuJoCo's own with a fluid or a callback) and the bias
  //! forces (mj_rne without accelerations) by the chain, the constraints' reference by MuJoCo;
  //! the same numbers, bit for bit.
  void velocity(const mjModel_* m, mjData_* d) const noexcept;

  //! What MuJoCo 2.2's mj_sensorAcc writes into `d` for the model's force and torque sensors:
  //! mj_rnePostConstraint's body accelerations and forces (cacc, cfrc_ext, cfrc_int) and the
  //! sensors' readings, by the chain (MuJoCo's own when contacts or equality constraints act).
  void sensors(const mjModel_* m, mjData_* d) const noexcept;

  //! What MuJoCo 2.2's mj_crb and mj_factorM write into `d`: the composite inertias, the joint-space
  //! inertia and its L'DL factorisation, by the chain.
  void inertia(const mjModel_* m, mjData_* d) const noexcept;

  //! What MuJoCo 2.2's mj_fwdAcceleration writes into `d`: the smooth forces (applied body wrenches
  //! through their Jacobians) and the unconstrained acceleration, by the chain.
  void acceleration(const mjModel_* m, mjData_* d) const noexcept;

  //! MuJoCo 2.2's mj_Euler on `d`: the damping implicit, then velocities, positions and time.
  void euler(const mjModel_* m, mjData_* d) const noexcept;

  //! MuJoCo 2.2's mj_step2 on `d` call by call (Euler integration), its acceleration, sensors and
  //! integration by the chain, the actuation and constraint solver without actuators or constraints
  //! too.
  void step2(const mjModel_* m, mjData_* d) const noexcept;

  //! MuJoCo 2.2's mj_step1 on `d` (of model `m`, the one this was built from), call by call, with
  //! mj_kinematics and mj_comPos (a fifth of a physics step) by forward() and the calls with nothing
  //! to do left out: the same state, bit for bit, constraints and sensors included. With q and out,
  //! also evaluate(*q, *out) alongside.
  void step1(const mjModel_* m, mjData_* d, const PandaVector* q = nullptr, SiteKinematics* out = nullptr) const noexcept;

 private:
  using Vec3 = std::array<double, 3>;
  using Quat = std::array<double, 4>;
  using Mat3 = std::array<double, 9>;
  //! One body: its frame in the parent's, its inertia, its hinge (if any).
  struct Body {
    Vec3 pos{};             //!< position in the parent's frame [m]
    Quat quat{};            //!< orientation in the parent's frame (w, x, y, z)
    Vec3 ipos{};            //!< centre of mass in the body's frame [m]
    Quat iquat{};           //!< principal axes of inertia in the body's frame
    Vec3 inertia{};         //!< principal moments of inertia [kg*m^2]
    bool sameframe{false};  //!< the inertial frame is the body frame
    double mass{0.0};       //!< [kg]
    int joint{-1};          //!< the hinge's index, or -1 for a fixed body
    Vec3 axis{};            //!< the hinge's axis in the body's frame
    Vec3 anchor{};          //!< the hinge's position in the body's frame [m]
    double qpos0{0.0};      //!< the hinge's reference position [rad]
  };
  //! A geom or a site: its place on its body.
  struct Attached {
    int body{0};            //!< the body it rides on
    Vec3 pos{};             //!< position in the body's frame [m]
    Quat quat{};            //!< orientation in the body's frame
    bool sameframe{false};  //!< its frame is the body frame
  };
  //! The frames of one configuration, index 0 the world.
  struct Frames {
    std::array<Vec3, kBodies + 1> xpos;         //!< bodies' positions [m]
    std::array<Quat, kBodies + 1> xquat;        //!< bodies' orientations
    std::array<Mat3, kBodies + 1> xmat;         //!< bodies' orientations, row-major
    std::array<Vec3, kBodies + 1> xipos;        //!< bodies' centres of mass [m]
    std::array<Vec3, kBodies + 1> subtree_com;  //!< centres of mass of the bodies and all beyond [m]
    std::array<Vec3, kPandaJoints> xaxis;       //!< hinges' axes
    std::array<Vec3, kPandaJoints> xanchor;     //!< hinges' anchors [m]
  };
  //! The frames at N joint configurations q[n] into f[n] (every element written: no clearing needed).
  template <std::size_t N>
  void frames(const std::array<const PandaVector*, N>& q, const std::array<Frames*, N>& f) const noexcept;
  //! The IK site's frame and Jacobian from a configuration's frames.
  void site_jacobian(const Frames& f, SiteKinematics& out) const noexcept;
  //! What mj_kinematics and mj_comPos write, from a configuration's frames.
  void write(const Frames& f, mjData_* d) const noexcept;
  //! An attached frame's position and orientation in the base (mj_local2Global).
  static void place(const Attached& a, const Frames& f, Vec3& pos, Mat3& mat) noexcept;
  //! What mj_collision and mj_makeConstraint write: the chain's counts when no contact or
  //! constraint can arise, MuJoCo's calls otherwise.
  static void constraints(const mjModel_* m, mjData_* d) noexcept;

  std::array<Body, kBodies> bodies_{};
  double world_mass_{0.0};                     //!< the world body's mass [kg]
  std::array<Attached, kMaxAttached> geom_{};  //!< the geoms
  int geoms_{0};                               //!< how many geoms
  std::array<Attached, kMaxAttached> site_{};  //!< the sites
  int sites_{0};                               //!< how many sites
  int ik_site_{0};                             //!< the site evaluate() reports
  bool acc_sensors_only_{true};                //!< every sensor is read at the acceleration stage
};

}  // namespace grindforce::sim
