#pragma once
//! \file thin_wall.hpp
//! \brief A thin-walled workpiece: the surface under the tool carried by one vibration mode.
//!
//! The paper's Section 6 part is a thin-walled 7050 aluminium plate: it gives under the tool and
//! rings. Here the surface point under the tool is the modal coordinate w of one mode (modal mass
//! m, modal stiffness k_w, damping ratio zeta; w > 0 moves the surface away from the tool, in the
//! pressing direction), in series with the contact spring-damper k_e, c_e:
//!
//!   m w'' + c_w w' + k_w w = f,   f = max(0, k_e (p - w) + c_e (p' - w'))  while p - w > 0, else 0,
//!
//! with p the tool's penetration of the undeformed surface and c_w = 2 zeta sqrt(k_w m). The mode is
//! given by its stiffness and its resonance frequency f_w, so m = k_w / (2 pi f_w)^2 (a compliance
//! comparable to the soft contact and a few hundred hertz give a modal mass of a fraction of a gram).
//!
//! Why an explicit mode and not a MuJoCo body on a slide joint: with that modal mass the mode's
//! in-contact frequency sqrt((k_w + k_e)/m) times the 0.5 ms physics step is about 1.3, where
//! MuJoCo's Euler integrator (spring stiffness explicit) misplaces the resonance by several per cent
//! and the penalty contact, applied explicitly between two bodies, approaches its stability limit.
//! advance() instead sub-steps the mode inside each physics step (semi-implicit Euler, the springs
//! explicit and both dampers implicit) with enough inner steps that omega * h <= 0.05, which puts
//! the resonance within 0.1 % at any physics rate; the tool's penetration moves linearly over the
//! step at the rate it had at its start.

#include <string_view>

namespace grindforce::sim {

//! The thin wall's mode (`plant.environment.thin_wall.*`); off by default (a rigid workpiece).
struct ThinWallParams {
  bool enabled{false};         //!< the workpiece gives under the tool (true) or is rigid
  double stiffness{600.0};     //!< modal stiffness k_w at the tool [N/m]; > 0
  double frequency_hz{300.0};  //!< undamped resonance f_w of the mode [Hz]; 1..10000
  double damping_ratio{0.02};  //!< modal damping ratio zeta [-]; 0..1

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "plant.environment.thin_wall") const;
  //! The modal mass m = k_w / (2 pi f_w)^2 [kg].
  double modal_mass() const noexcept;
  //! The modal damping c_w = 2 zeta sqrt(k_w m) [N*s/m].
  double modal_damping() const noexcept;
};

//! The mode's state and its integration; every member is real-time safe.
class ThinWall {
 public:
  //! Validates and stores the parameters and rests the mode; throws on bad params.
  void configure(const ThinWallParams& params);
  //! Puts the mode at deflection w [m] with velocity wd [m/s].
  void reset(double w = 0.0, double wd = 0.0) noexcept;
  //! The contact force [N] at the mode's current state for penetration p [m] (of the undeformed
  //! surface) growing at p_rate [m/s], with contact stiffness ke [N/m] and damping ce [N*s/m].
  //! A disabled wall is rigid: w = 0.
  double contact_force(double ke, double ce, double p, double p_rate) const noexcept;
  //! Integrates the mode over dt [s] while the penetration moves as p + p_rate * tau; returns the
  //! contact force averaged over dt [N] (the impulse the tool receives, divided by dt).
  double advance(double ke, double ce, double p, double p_rate, double dt) noexcept;
  //! The surface's deflection under the tool w [m], pressing-positive.
  double deflection() const noexcept { return w_; }
  //! The deflection's rate w' [m/s].
  double velocity() const noexcept { return wd_; }
  //! The configured parameters.
  const ThinWallParams& params() const noexcept { return params_; }

 private:
  ThinWallParams params_{};
  double mass_{1.0};
  double damping_{0.0};
  double w_{0.0};
  double wd_{0.0};
};

}  // namespace grindforce::sim
