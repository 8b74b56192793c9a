#pragma once
//! \file impedance_law.hpp
//! \brief The table of force-control laws: one entry per law, read by every consumer.
//!
//! The controller, its validation, the stability analysis, the paper's Routh approximation, the
//! scenario reader and the report all learn what a law is from this table (which parameter groups it
//! reads, whether it adapts, its name, whether the NTD is on by default) and from law_gains(), never
//! from comparisons against a particular law. Adding a law means one enumerator, one row of
//! kImpedanceLaws, one case in law_traits() (a `switch` without `default`, so the compiler warns of a
//! forgotten one) and, if it brings a term of its own, that term in the controller's step.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace grindforce {

//! Which impedance law a controller runs.
enum class ImpedanceLaw : std::uint8_t {
  cic,     //!< conventional impedance control (Eq. 5-11): fixed m, b, k
  avic,    //!< adaptive variable impedance (Eq. 12-17): damping adapted by the force error
  dpavic,  //!< dual PID adaptive variable impedance (Eq. 18-20): PD drive, PID damping update
  //! admittance with force feed-forward: CIC's fixed m, b, k on the force error plus the displacement
  //! c_ff f_r that the reference force needs on a spring of compliance c_ff (a baseline, not the paper's)
  admittance,
};

//! The groups of ImpedanceParams fields; a law reads some of them.
enum class LawParameterGroup : std::uint8_t {
  impedance,    //!< m, b, k: every law
  adaptation,   //!< sigma, adaptation, gamma_limit: the adaptive laws
  pid,          //!< kp, kd, ki, integral_limit: DPAVIC
  feedforward,  //!< feedforward_compliance: admittance
  ntd,          //!< r, h: when the tracking differentiator is on
  common,       //!< lambda, force_limit, displacement_limit: every law
};

//! What a law is, as its consumers need to know it.
struct LawTraits {
  ImpedanceLaw law{ImpedanceLaw::cic};  //!< the law
  std::string_view name;                //!< short lowercase name, the scenario's `law:` value
  std::string_view title;               //!< a few words for reports
  bool adaptive{false};                 //!< adapts the damping (Gamma): reads sigma and the adaptation form
  bool pid{false};                      //!< PD drive and PID damping update: reads kp, kd, ki
  bool feedforward{false};              //!< adds the feed-forward displacement c_ff f_r: reads feedforward_compliance
  bool ntd_by_default{false};           //!< the tracking differentiator is on unless a scenario says otherwise
};

//! Every law, in enumerator order.
inline constexpr std::array<LawTraits, 4> kImpedanceLaws{{
    {ImpedanceLaw::cic, "cic", "conventional impedance", false, false, false, false},
    {ImpedanceLaw::avic, "avic", "adaptive variable impedance", true, false, false, false},
    {ImpedanceLaw::dpavic, "dpavic", "dual PID adaptive variable impedance", true, true, false, true},
    {ImpedanceLaw::admittance, "admittance", "admittance with force feed-forward", false, false, true, true},
}};

//! The table's entry of `law`.
constexpr const LawTraits& law_traits(ImpedanceLaw law) noexcept {
  switch (law) {
    case ImpedanceLaw::cic: return kImpedanceLaws[0];
    case ImpedanceLaw::avic: return kImpedanceLaws[1];
    case ImpedanceLaw::dpavic: return kImpedanceLaws[2];
    case ImpedanceLaw::admittance: return kImpedanceLaws[3];
  }
  return kImpedanceLaws[0];  // unreachable for a valid enumerator
}

//! Whether `law` reads the fields of `group` (the NTD group: when `use_ntd`).
constexpr bool law_reads(ImpedanceLaw law, LawParameterGroup group, bool use_ntd) noexcept {
  const LawTraits& t = law_traits(law);
  switch (group) {
    case LawParameterGroup::impedance: return true;
    case LawParameterGroup::adaptation: return t.adaptive;
    case LawParameterGroup::pid: return t.pid;
    case LawParameterGroup::feedforward: return t.feedforward;
    case LawParameterGroup::ntd: return use_ntd;
    case LawParameterGroup::common: return true;
  }
  return false;
}

//! Short lowercase name of a law ("cic", "avic", "dpavic", "admittance").
constexpr std::string_view to_string(ImpedanceLaw law) noexcept { return law_traits(law).name; }

//! The law called `name`, or std::nullopt.
constexpr std::optional<ImpedanceLaw> law_from_name(std::string_view name) noexcept {
  for (const LawTraits& t : kImpedanceLaws)
    if (t.name == name) return t.law;
  return std::nullopt;
}

//! Every law's name joined by `separator` ("cic | avic | dpavic | admittance"), for messages.
std::string law_names(std::string_view separator = " | ");

}  // namespace grindforce
