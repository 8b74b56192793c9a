#pragma once
//! \file impedance_params.hpp
//! \brief Parameters of the position-based impedance laws CIC, AVIC and DPAVIC.
//!
//! One discrete law covers all three (shared/spec/control-law.md): DPAVIC as written, AVIC with
//! kp = 1, kd = 0, ki = 0, and CIC additionally with sigma = 0 (so Gamma stays 0). The `law` field
//! fixes those gains; the fields a law does not use are ignored and not validated.

#include <cstdint>
#include <limits>
#include <string_view>

namespace grindforce {

//! Which of the paper's impedance laws a controller runs.
enum class ImpedanceLaw : std::uint8_t {
  cic,     //!< conventional impedance control (Eq. 5-11): fixed m, b, k
  avic,    //!< adaptive variable impedance (Eq. 12-17): damping adapted by the force error
  dpavic,  //!< dual PID adaptive variable impedance (Eq. 18-20): PD drive, PID damping update
};

//! How the adapted damping enters the impedance equation.
enum class DampingAdaptation : std::uint8_t {
  //! The project's default: the adaptation adds b*Gamma(k), an integral of the force error. This is
  //! the form the paper's own stability analysis (Eq. 21-26) assumes.
  product,
  //! The paper's Eq. 17/19/20 taken literally, for comparison only. The paper's damping term
  //! Delta b * edot = b*Gamma_p*edot/(edot + lambda), with its edot = -dxdot and Gamma_p = -Gamma,
  //! becomes b*Gamma*dxdot/(dxdot - lambda) in the project's signs. It stops integrating when
  //! |dxdot| << lambda, its effect flips sign with the direction of motion and it is singular when
  //! the tool approaches at dxdot = +lambda (reported as Status::non_finite_state, or a huge term).
  literal_lambda,
};

//! Short lowercase name of a law ("cic", "avic", "dpavic").
constexpr std::string_view to_string(ImpedanceLaw law) noexcept {
  switch (law) {
    case ImpedanceLaw::cic: return "cic";
    case ImpedanceLaw::avic: return "avic";
    case ImpedanceLaw::dpavic: return "dpavic";
  }
  return "unknown";
}

//! Parameters of an impedance controller. Plain values with defaults, checked once by validate().
struct ImpedanceParams {
  ImpedanceLaw law{ImpedanceLaw::dpavic};  //!< which law runs
  double m{1.0};                           //!< target mass [kg]; > 0
  double b{5.0};                           //!< target damping [N*s/m]; > 0
  double k{0.0};                           //!< target stiffness [N/m]; >= 0
  double sigma{0.003};  //!< damping update rate [-]; 0 < sigma < 1 (AVIC, DPAVIC)
  double kp{0.4};       //!< proportional gain on the force error [-]; > 0 (DPAVIC)
  double kd{0.1};       //!< derivative gain on the force error [s]; >= 0 (DPAVIC)
  double ki{0.001};     //!< integral gain of the damping update [1/s]; >= 0 (DPAVIC)
  bool use_ntd{true};   //!< smooth the desired force through the tracking differentiator
  double r{100.0};      //!< NTD acceleration bound [N/s^2]; > 0 (when use_ntd)
  double h{0.01};       //!< NTD filter factor [s]; >= ts (when use_ntd)
  double ts{0.001};     //!< sample time [s]; > 0
  double lambda{0.1};   //!< regulariser of the logged Delta b = b*Gamma/(|dxdot| + lambda) [m/s]; > 0
  DampingAdaptation adaptation{DampingAdaptation::product};  //!< product (default) or the literal form
  //! Anti-windup bound on |Gamma| [m/s]; infinity (the default) means off.
  double gamma_limit{std::numeric_limits<double>::infinity()};
  //! Anti-windup bound on |I|, the integral of the force error [N*s]; infinity (default) means off.
  double integral_limit{std::numeric_limits<double>::infinity()};
  //! A compensation displacement |dx| above this is refused: the step returns
  //! Status::output_out_of_range and holds the last valid command [m]; infinity (default) = off.
  double displacement_limit{std::numeric_limits<double>::infinity()};
  //! A desired or measured force with a magnitude above this is rejected as out of range [N];
  //! infinity (the default) disables the check. Set it to the sensor's measuring range.
  double force_limit{std::numeric_limits<double>::infinity()};

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "ImpedanceParams") const;

  //! CIC with the given impedance; no NTD.
  static ImpedanceParams cic(double m, double b, double k);
  //! AVIC with the given impedance and update rate; no NTD.
  static ImpedanceParams avic(double m, double b, double k, double sigma);
  //! DPAVIC with the given impedance, gains and NTD.
  static ImpedanceParams dpavic(double m, double b, double k, double sigma, double kp, double kd,
                                double ki, double r, double h);
};

}  // namespace grindforce
