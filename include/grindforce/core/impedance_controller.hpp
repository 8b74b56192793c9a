#pragma once
//! \file impedance_controller.hpp
//! \brief The impedance controller: one step function for every law of impedance_law.hpp.
//!
//! Per sample k (spec, "DPAVIC"), with eps = f_r - f_m (pressing-positive):
//! ```
//! u(k)     = kp*eps(k) + kd*epsdot(k)            epsdot(k) = (eps(k) - eps(k-1))/ts, epsdot(0) = 0
//! I(k)     = I(k-1) + ts*eps(k)
//! Gamma(k) = Gamma(k-1) - sigma*[kp*eps(k-1) + kd*epsdot(k-1) + ki*I(k-1)]/b
//! ddx(k)   = [u(k) - b*dx'(k-1) - b*Gamma(k) - k*dx(k-1)]/m
//! dx'(k)   = dx'(k-1) + ts*ddx(k);   dx(k) = dx(k-1) + ts*dx'(k)
//! ```
//! The command to the position controller is x_c(k) = x_r(k) + dx(k). The admittance law adds the
//! feed-forward c_ff f_r(k) to dx(k) (the impedance integrates dx(k) - c_ff f_r(k), its own part).
//!
//! The contact transition (every law): the phase is free space until the measured force first
//! exceeds `contact_threshold`; that sample is the contact sample k_c, every later one force control
//! (contact is latched until reset). With `adapt_from_contact`, the adaptation runs as the law above
//! started at k_c: I(k) = Gamma(k) = 0 for k < k_c, I(k_c) = ts eps(k_c), Gamma(k_c) = 0, and the
//! first update after it, Gamma(k_c + 1), takes eps(k_c), no derivative (as at k = 0) and I(k_c); the
//! PD drive of the impedance runs throughout. With `approach_speed` > 0 (a guarded approach) the
//! free-space command offset moves at that speed, dx(k) = dx(k-1) + ts v, dx'(k) = v, and at k_c the
//! NTD restarts from the measured force and the impedance takes over from the moving tool.

#include <cstdint>
#include <string_view>

#include "grindforce/core/impedance_params.hpp"
#include "grindforce/core/status.hpp"
#include "grindforce/core/tracking_differentiator.hpp"

namespace grindforce {

//! Where the tool is in the contact transition.
enum class ContactPhase : std::uint8_t {
  free_space,     //!< the measured force has not yet exceeded the contact threshold
  contact,        //!< this is the first sample above it (k_c)
  force_control,  //!< a later sample
};

//! A short lowercase name ("free_space", "contact", "force_control").
constexpr std::string_view to_string(ContactPhase p) noexcept {
  switch (p) {
    case ContactPhase::free_space: return "free_space";
    case ContactPhase::contact: return "contact";
    case ContactPhase::force_control: return "force_control";
  }
  return "unknown";
}

//! Mutable state of an impedance controller; every value is that of the last valid sample.
struct ImpedanceState {
  double dx{0.0};                                //!< compensation displacement delta x(k), pressing-positive [m]
  double feedforward{0.0};                       //!< its feed-forward part c_ff f_r(k) (admittance; else 0) [m]
  double dx_rate{0.0};                           //!< its rate delta xdot(k) [m/s]
  double dx_accel{0.0};                          //!< its acceleration delta xddot(k) [m/s^2]
  double gamma{0.0};                             //!< adaptation state Gamma(k) [m/s]
  double integral{0.0};                          //!< integral of the force error I(k) [N*s]
  double error{0.0};                             //!< force error eps(k) = f_r - f_m [N]
  double error_rate{0.0};                        //!< its difference quotient epsdot(k) [N/s]
  double f_reference{0.0};                       //!< reference force f_r(k) (NTD output, or f_d without NTD) [N]
  double delta_b{0.0};                           //!< logged damping change b*Gamma(k)/(|dx'(k-1)| + lambda) [N*s/m]
  std::uint64_t samples{0};                      //!< number of valid samples processed since reset
  ContactPhase phase{ContactPhase::free_space};  //!< the contact transition's phase
  std::uint64_t contact_sample{0};               //!< k_c, the sample (0-based since reset) contact was detected at
  Status last_status{Status::ok};                //!< status of the last step
};

//! An impedance force controller (CIC, AVIC, DPAVIC or admittance by its parameters).
//!
//! configure() validates and may throw; step() is real-time safe: no heap allocation, no
//! exceptions, no I/O, no locks. On a faulty sample step() returns a non-ok status and leaves the
//! whole state, and so the command offset, at its last valid value.
class ImpedanceController {
 public:
  //! Validates and stores the parameters, then resets. Throws std::invalid_argument on bad params.
  void configure(const ImpedanceParams& params);
  //! Restarts from rest with the NTD at `f_initial` (the force at start; 0 before contact).
  void reset(double f_initial = 0.0) noexcept;
  //! One control sample: desired force f_d(k) and measured force f_m(k) in [N].
  //! Returns Status::ok, or a fault (non-finite or out-of-range input, non-finite result, not
  //! configured) with the previous command offset held.
  Status step(double f_desired, double f_measured) noexcept;

  //! The command offset delta x(k) to add to the reference trajectory [m].
  double command_offset() const noexcept { return state_.dx; }
  //! The controller's state after the last step.
  const ImpedanceState& state() const noexcept { return state_; }
  //! The configured parameters.
  const ImpedanceParams& params() const noexcept { return params_; }
  //! True after a successful configure().
  bool configured() const noexcept { return configured_; }

 private:
  ImpedanceParams params_{};
  // gains implied by the law (law_gains)
  LawGains gains_{};
  // 1/ts, 1/m and sigma/b, precomputed at configure
  double inv_ts_{1000.0}, inv_m_{1.0}, sigma_over_b_{0.0};
  TrackingDifferentiator ntd_{};
  ImpedanceState state_{};
  bool configured_{false};
};

}  // namespace grindforce
