#pragma once
//! \file impedance_params.hpp
//! \brief Parameters of the position-based impedance laws (impedance_law.hpp).
//!
//! One discrete law covers them all (docs/control-law.md): DPAVIC as written, AVIC with
//! kp = 1, kd = 0, ki = 0, CIC additionally with sigma = 0 (so Gamma stays 0), and admittance as CIC
//! plus the feed-forward displacement c_ff f_r. The `law` field fixes those gains (law_gains()); the
//! fields a law does not read (kImpedanceParameters, law_reads()) are ignored and not validated.
//!
//! The struct is an aggregate, so C++20 designated initializers name what they set:
//! `ImpedanceParams{.law = ImpedanceLaw::cic, .m = 1.0, .b = 10.0, .use_ntd = false}`.

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include "grindforce/core/impedance_law.hpp"
#include "grindforce/core/physical_ranges.hpp"

namespace grindforce {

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

//! Parameters of an impedance controller. Plain values with defaults, checked once by validate(); each
//! numeric field's unit, allowed range, description and tunable bounds are in kImpedanceParameters.
struct ImpedanceParams {
  ImpedanceLaw law{ImpedanceLaw::dpavic};  //!< which law runs
  double m{1.0};                           //!< target mass [kg]
  double b{5.0};                           //!< target damping [N*s/m]
  double k{0.0};                           //!< target stiffness [N/m]
  double sigma{0.003};                     //!< damping update rate [-] (AVIC, DPAVIC)
  double kp{0.4};                          //!< proportional gain on the force error [-] (DPAVIC)
  double kd{0.1};                          //!< derivative gain on the force error [s] (DPAVIC)
  double ki{0.001};                        //!< integral gain of the damping update [1/s] (DPAVIC)
  bool use_ntd{true};                      //!< smooth the desired force through the tracking differentiator
  double r{100.0};                         //!< NTD acceleration bound [N/s^2] (when use_ntd)
  double h{0.01};                          //!< NTD filter factor [s] (when use_ntd)
  //! admittance: feed-forward compliance c_ff, the estimated 1/k_e of the contact [m/N]
  double feedforward_compliance{0.0};
  //! sample time [s]. The one sample time of the law: the stability analysis of these
  //! parameters runs at it too.
  double ts{0.001};
  double lambda{0.1};  //!< regulariser of the logged Delta b = b*Gamma/(|dxdot| + lambda) [m/s]
  DampingAdaptation adaptation{DampingAdaptation::product};  //!< product (default) or the literal form
  //! The contact transition's gate (adaptive laws): hold Gamma, the integral I and the PID memory
  //! that feeds Gamma at 0 until contact, then run the adaptation as from its own first sample.
  bool adapt_from_contact{false};
  //! The measured force that marks contact: the first sample above it ends free space [N]
  double contact_threshold{0.05};
  //! Guarded approach: in free space the command offset moves toward the surface at this speed,
  //! and the NTD restarts from the measured force at contact [m/s]; 0 (default) = off
  double approach_speed{0.0};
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
  static ImpedanceParams dpavic(double m, double b, double k, double sigma, double kp, double kd, double ki, double r,
                                double h);
  //! Admittance with feed-forward compliance c_ff [m/N], with the NTD (r, h) on the reference.
  static ImpedanceParams admittance(double m, double b, double k, double compliance, double r, double h);
};

//! The gains a law implies: what the step and the stability analysis actually run on.
struct LawGains {
  double kp{1.0};           //!< proportional gain on the force error [-]
  double kd{0.0};           //!< derivative gain [s]
  double ki{0.0};           //!< integral gain of the damping update [1/s]
  double sigma{0.0};        //!< damping update rate [-]; 0: Gamma stays 0
  double feedforward{0.0};  //!< feed-forward compliance c_ff [m/N]; 0: none
};

//! The gains of `p.law` from `p` (CIC: kp = 1, the rest 0; AVIC: kp = 1 and sigma; DPAVIC: all
//! but the feed-forward; admittance: kp = 1 and c_ff).
constexpr LawGains law_gains(const ImpedanceParams& p) noexcept {
  const LawTraits& t = law_traits(p.law);
  LawGains g;
  if (t.pid) g.kp = p.kp, g.kd = p.kd, g.ki = p.ki;
  if (t.adaptive) g.sigma = p.sigma;
  if (t.feedforward) g.feedforward = p.feedforward_compliance;
  return g;
}

//! One numeric field of ImpedanceParams as a scenario names it (`controllers.<name>.<key>`), and its
//! schema: validate(), the tuner, the Python docstrings and docs/parameters.md read it from here.
struct LawParameter {
  std::string_view key;            //!< the YAML key, which is the field's name
  double ImpedanceParams::*field;  //!< the field
  LawParameterGroup group;         //!< read by the laws that read this group
  bool required;                   //!< a scenario must give it when the group is read
  std::string_view unit{};         //!< SI unit; empty when dimensionless
  ranges::Allowed allowed{};       //!< the values validate() accepts
  std::string_view description{};  //!< one line, lowercase, no unit
  ranges::Tunable tunable{};       //!< what `tune` searches, where it searches this parameter
  bool checked_always{false};      //!< validate() checks it whatever the law, not only where the group is read

  //! The ImpedanceParams in-class default.
  constexpr double default_value() const noexcept { return ImpedanceParams{}.*field; }
};

//! Every numeric field a scenario sets, in the order a scenario lists them.
inline constexpr std::array<LawParameter, 17> kImpedanceParameters{{
    {"m", &ImpedanceParams::m, LawParameterGroup::impedance, true, "kg", ranges::within(ranges::kMass), "target mass",
     ranges::Tunable{0.05, 20.0}},
    {"b", &ImpedanceParams::b, LawParameterGroup::impedance, true, "N*s/m", ranges::within(ranges::kDamping),
     "target damping", ranges::Tunable{0.2, 200.0}},
    {"k", &ImpedanceParams::k, LawParameterGroup::impedance, false, "N/m", ranges::within(ranges::kTargetStiffness),
     "target stiffness"},
    {"sigma", &ImpedanceParams::sigma, LawParameterGroup::adaptation, true, "", ranges::open(0.0, 1.0),
     "damping update rate", ranges::Tunable{1e-4, 0.5}},
    {"gamma_limit", &ImpedanceParams::gamma_limit, LawParameterGroup::adaptation, false, "m/s", ranges::limit(),
     "anti-windup bound on |Gamma|", ranges::Tunable{}, true},
    {"kp", &ImpedanceParams::kp, LawParameterGroup::pid, true, "", ranges::above_up_to(0.0, ranges::kGain.hi),
     "proportional gain on the force error", ranges::Tunable{0.01, 5.0}},
    {"kd", &ImpedanceParams::kd, LawParameterGroup::pid, true, "s", ranges::within(ranges::kGain),
     "derivative gain on the force error", ranges::Tunable{1e-4, 1.0}},
    {"ki", &ImpedanceParams::ki, LawParameterGroup::pid, true, "1/s", ranges::within(ranges::kGain),
     "integral gain of the damping update", ranges::Tunable{1e-5, 0.1}},
    {"integral_limit", &ImpedanceParams::integral_limit, LawParameterGroup::pid, false, "N*s", ranges::limit(),
     "anti-windup bound on |I|, the integral of the force error", ranges::Tunable{}, true},
    {"feedforward_compliance", &ImpedanceParams::feedforward_compliance, LawParameterGroup::feedforward, true, "m/N",
     ranges::at_least(0.0), "feed-forward compliance c_ff, the estimated 1/k_e of the contact",
     ranges::Tunable{1e-5, 0.1}},
    {"r", &ImpedanceParams::r, LawParameterGroup::ntd, true, "N/s^2", ranges::above(0.0),
     "acceleration bound of the tracking differentiator", ranges::Tunable{1.0, 2000.0}},
    {"h", &ImpedanceParams::h, LawParameterGroup::ntd, true, "s", ranges::at_least_field("ts"),
     "filter factor of the tracking differentiator", ranges::Tunable{0.001, 0.1}},
    {"lambda", &ImpedanceParams::lambda, LawParameterGroup::common, false, "m/s", ranges::above(0.0),
     "regulariser of the logged Delta b = b*Gamma/(|dxdot| + lambda)"},
    {"force_limit", &ImpedanceParams::force_limit, LawParameterGroup::common, false, "N", ranges::limit(),
     "largest accepted |f_d| and |f_m| (the sensor's measuring range)"},
    {"displacement_limit", &ImpedanceParams::displacement_limit, LawParameterGroup::common, false, "m", ranges::limit(),
     "largest accepted |dx| (above it the step holds the last valid command)"},
    {"contact_threshold", &ImpedanceParams::contact_threshold, LawParameterGroup::common, false, "N", ranges::above(0.0),
     "measured force that marks contact", ranges::Tunable{0.05, 1.0}},
    {"approach_speed", &ImpedanceParams::approach_speed, LawParameterGroup::common, false, "m/s",
     ranges::closed(0.0, 1.0), "guarded approach speed toward the surface in free space (0: off)"},
}};

//! The sample time ts, which a scenario sets as `sample_time`, not in the law's block; h's lower end.
inline constexpr LawParameter kSampleTimeParameter{
    "ts",
    &ImpedanceParams::ts,
    LawParameterGroup::common,
    false,
    "s",
    ranges::within(ranges::kSampleTime),
    "sample time of the law, and of the stability analysis of its parameters"};

}  // namespace grindforce
