#pragma once
//! \file second_order_lag.hpp
//! \brief Exact zero-order-hold discretisation of a second-order lag x'' = wn^2 (u - x) - 2 zeta wn x'.
//!
//! Shared by the simulated robot's position loop and the stability analysis of the loop around it,
//! so both see the same discrete system.

#include <numbers>

namespace grindforce {

//! One sample of the lag: [x; v](k+1) = phi [x; v](k) + gamma u(k), u held over the sample.
struct SecondOrderLagStep {
  double phi[2][2]{{1.0, 0.0}, {0.0, 1.0}};  //!< state transition [-, s; 1/s, -]
  double gamma[2]{0.0, 0.0};                 //!< input gain [-; 1/s]
};

//! The exact discretisation for natural frequency `natural_frequency_hz` [Hz] > 0, damping ratio
//! `damping_ratio` > 0 and sample time `ts` [s] > 0 (matrix exponential of the augmented system).
SecondOrderLagStep discretize_second_order_lag(double natural_frequency_hz, double damping_ratio, double ts);

//! The velocity feed-forward's kick 2 zeta wn beta [1/s]: x'' = wn^2 (u - x) + 2 zeta wn (beta u' - x')
//! with u held over each sample jumps the velocity by it times each step of u.
constexpr double second_order_lag_kick(double natural_frequency_hz, double damping_ratio, double beta) noexcept {
  return 2.0 * damping_ratio * (2.0 * std::numbers::pi * natural_frequency_hz) * beta;
}

}  // namespace grindforce
