#pragma once
//! \file physical_ranges.hpp
//! \brief The physical range of every physical parameter: what a real grinding cell can have.
//!
//! Validation refuses values outside these ranges, and the stability verdict is checked against
//! simulation at their ends (tests/sim/test_stability_agreement.cpp), so a verdict inside them can
//! be trusted. Each is a closed interval [lo, hi] in SI units; docs/control-law.md lists them.
//! Allowed and ParameterSpec describe one parameter of a schema table (docs/parameters.md).

#include <cstdint>
#include <limits>
#include <string_view>

namespace grindforce::ranges {

//! A closed interval of a physical quantity.
struct Range {
  double lo;  //!< smallest allowed value
  double hi;  //!< largest allowed value
};

//! Contact stiffness [N/m]: from foam (1) to steel on steel (1e9).
inline constexpr Range kStiffness{1.0, 1e9};
//! Contact damping [N*s/m].
inline constexpr Range kContactDamping{0.0, 1e5};
//! Natural frequency of a position loop or a workpiece mode [Hz].
inline constexpr Range kFrequency{0.1, 1e4};
//! Damping ratio of a position loop [-].
inline constexpr Range kDampingRatio{0.01, 10.0};
//! A force: the desired force and its later step [N].
inline constexpr Range kForce{-1e4, 1e4};
//! The sensor's measuring range [N].
inline constexpr Range kSensorRange{1e-3, 1e5};
//! The control period [s]: 10 us to 0.1 s.
inline constexpr Range kSampleTime{1e-5, 0.1};
//! Target mass of an impedance law [kg].
inline constexpr Range kMass{1e-3, 1e4};
//! Target damping of an impedance law [N*s/m].
inline constexpr Range kDamping{1e-3, 1e6};
//! Target stiffness of an impedance law [N/m].
inline constexpr Range kTargetStiffness{0.0, 1e9};
//! A PID gain of the force error (kp [-], kd [s], ki [1/s]).
inline constexpr Range kGain{0.0, 1e4};
//! Feed speed along the surface [m/s].
inline constexpr Range kFeedSpeed{0.0, 10.0};
//! A length: gap, surface amplitude, radius, patch extent [m].
inline constexpr Range kLength{0.0, 1e3};

//! The values a parameter may take, as validate() checks them: a finite value in an interval whose
//! ends are open, closed or absent (infinite), each a number or another field's value.
struct Allowed {
  double lo{-std::numeric_limits<double>::infinity()};  //!< lower end (-infinity: none)
  double hi{std::numeric_limits<double>::infinity()};   //!< upper end (+infinity: none)
  bool lo_open{false};                                  //!< lo itself is refused
  bool hi_open{false};                                  //!< hi itself is refused
  //! when set, the lower end is this field's value instead of lo ("-name": its negative)
  std::string_view lo_ref{};
  //! when set, the upper end is this field's value instead of hi ("-name": its negative)
  std::string_view hi_ref{};
  bool zero_off{false};   //!< 0 is allowed besides the interval and switches the parameter off
  bool unlimited{false};  //!< +infinity is allowed and means "no limit"
};

//! Allowed values lo <= v <= hi.
constexpr Allowed closed(double lo, double hi) noexcept { return Allowed{.lo = lo, .hi = hi}; }
//! Allowed values within the physical range `r`.
constexpr Allowed within(Range r) noexcept { return closed(r.lo, r.hi); }
//! Allowed values lo < v < hi.
constexpr Allowed open(double lo, double hi) noexcept {
  return Allowed{.lo = lo, .hi = hi, .lo_open = true, .hi_open = true};
}
//! Allowed values lo < v <= hi.
constexpr Allowed above_up_to(double lo, double hi) noexcept { return Allowed{.lo = lo, .hi = hi, .lo_open = true}; }
//! Allowed values v >= the value of the field `ref`, finite.
constexpr Allowed at_least_field(std::string_view ref) noexcept { return Allowed{.lo_ref = ref}; }
//! Allowed values v > lo, finite.
constexpr Allowed above(double lo) noexcept { return Allowed{.lo = lo, .lo_open = true}; }
//! Allowed values v >= lo, finite.
constexpr Allowed at_least(double lo) noexcept { return Allowed{.lo = lo}; }
//! Allowed values v > 0, +infinity meaning no limit.
constexpr Allowed limit() noexcept { return Allowed{.lo = 0.0, .lo_open = true, .unlimited = true}; }

//! The search interval of a tunable parameter, as `tune` searches it (log-uniform); hi = 0: not tunable.
struct Tunable {
  double lo{0.0};  //!< smallest value searched [the parameter's unit]
  double hi{0.0};  //!< largest value searched [the parameter's unit]
  //! Whether `tune` searches the parameter.
  constexpr bool tunable() const noexcept { return hi > lo; }
};

//! One parameter of a schema table, as validate(), the docs and the Python docstrings read it.
struct ParameterSpec {
  std::string_view key;          //!< the key under its section, e.g. `noise_std`
  std::string_view unit;         //!< SI unit, e.g. `N*s/m`; empty when dimensionless
  Allowed allowed;               //!< the values validate() accepts
  std::string_view description;  //!< one line, lowercase, no unit
  std::string_view when{};       //!< the case it is read in, e.g. `second_order`; empty: always
};

//! A parameter of the struct S in its schema table: the spec and the member (a double or an int).
template <class S>
struct Field {
  ParameterSpec spec;                            //!< key, unit, allowed values, description
  double S::*real{nullptr};                      //!< the member, when it is a double
  int S::*whole{nullptr};                        //!< the member, when it is an int
  bool (*applies)(const S&) noexcept {nullptr};  //!< whether validate() checks it on this value; null: always

  //! The member's value in `s`.
  constexpr double value(const S& s) const noexcept { return real != nullptr ? s.*real : static_cast<double>(s.*whole); }
  //! The member's in-class default.
  double default_value() const {
    static const S defaults{};
    return value(defaults);
  }
};

}  // namespace grindforce::ranges
