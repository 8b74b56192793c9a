#include "grindforce/sim/thin_wall.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "grindforce/core/validation.hpp"
#include "grindforce/sim/environment.hpp"

namespace grindforce::sim {

namespace v = grindforce::validation;

void ThinWallParams::validate(std::string_view prefix) const { v::require_fields(prefix, *this, kThinWallParameters); }

double ThinWallParams::modal_mass() const noexcept {
  const double omega = 2.0 * std::numbers::pi * frequency_hz;
  return stiffness / (omega * omega);
}

double ThinWallParams::modal_damping() const noexcept {
  return 2.0 * damping_ratio * std::sqrt(stiffness * modal_mass());
}

void ThinWall::configure(const ThinWallParams& params) {
  params.validate();
  params_ = params;
  mass_ = params.modal_mass();
  damping_ = params.modal_damping();
  reset();
}

void ThinWall::reset(double w, double wd) noexcept {
  w_ = params_.enabled ? w : 0.0;
  wd_ = params_.enabled ? wd : 0.0;
}

double ThinWall::contact_force(double ke, double ce, double p, double p_rate) const noexcept {
  // unilateral: the tool pushes on the deflected surface, never pulls
  const double penetration = p - w_;
  if (penetration <= 0.0) return 0.0;
  return std::max(0.0, ke * penetration + ce * (p_rate - wd_));
}

double ThinWall::advance(double ke, double ce, double p, double p_rate, double dt) noexcept {
  // a rigid wall: the force at the step's start, held over the step
  if (!params_.enabled) return contact_force(ke, ce, p, p_rate);
  // inner steps short enough for the stiffest the mode gets (in contact): omega * h <= 0.05
  const double omega = std::sqrt((params_.stiffness + ke) / mass_);
  const int steps = static_cast<int>(std::clamp(std::ceil(omega * dt / 0.05), 1.0, 100000.0));
  const double h = dt / steps;
  double impulse = 0.0;
  for (int i = 0; i < steps; ++i) {
    // contact at the inner step's start decides which springs and dampers act
    const double p_now = p + p_rate * (i * h);
    const double penetration = p_now - w_;
    const bool touching = penetration > 0.0 && ke * penetration + ce * (p_rate - wd_) > 0.0;
    const double k_in = touching ? ke : 0.0;
    const double c_in = touching ? ce : 0.0;
    // semi-implicit Euler: springs explicit, the modal and contact dampers implicit
    const double push = -params_.stiffness * w_ + k_in * penetration + c_in * p_rate;
    wd_ = (wd_ + h * push / mass_) / (1.0 + h * (damping_ + c_in) / mass_);
    w_ += h * wd_;
    // the force the mode received over the inner step, which the tool receives back
    if (touching) impulse += h * std::max(0.0, k_in * penetration + c_in * (p_rate - wd_));
  }
  return impulse / dt;
}

}  // namespace grindforce::sim
