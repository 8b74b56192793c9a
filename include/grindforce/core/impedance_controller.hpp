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

#include <cstdint>

#include "grindforce/core/impedance_params.hpp"
#include "grindforce/core/status.hpp"
#include "grindforce/core/tracking_differentiator.hpp"

namespace grindforce {

//! Mutable state of an impedance controller; every value is that of the last valid sample.
struct ImpedanceState {
  double dx{0.0};           //!< compensation displacement delta x(k), pressing-positive [m]
  double feedforward{0.0};  //!< its feed-forward part c_ff f_r(k) (admittance; else 0) [m]
  double dx_rate{0.0};      //!< its rate delta xdot(k) [m/s]
  double dx_accel{0.0};     //!< its acceleration delta xddot(k) [m/s^2]
  double gamma{0.0};        //!< adaptation state Gamma(k) [m/s]
  double integral{0.0};     //!< integral of the force error I(k) [N*s]
  double error{0.0};        //!< force error eps(k) = f_r - f_m [N]
  double error_rate{0.0};   //!< its difference quotient epsdot(k) [N/s]
  double f_reference{0.0};  //!< reference force f_r(k) (NTD output, or f_d without NTD) [N]
  double delta_b{0.0};      //!< logged damping change b*Gamma(k)/(|dx'(k-1)| + lambda) [N*s/m]
  std::uint64_t samples{0};  //!< number of valid samples processed since reset
  Status last_status{Status::ok};  //!< status of the last step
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
