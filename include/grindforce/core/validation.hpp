#pragma once
//! \file validation.hpp
//! \brief Range checks used by the validate() functions of parameter structs.
//!
//! Each check throws std::invalid_argument whose message names the field, the value and the
//! allowed range, e.g. `ImpedanceParams.sigma = 1.5 is out of range: must satisfy 0 < sigma < 1`.
//! These run at configuration time only, never inside a step. require_fields() checks a struct
//! against its schema table (ranges::Field), each message with the parameter's unit.

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"

namespace grindforce::validation {

//! Throws unless `value` is finite.
void require_finite(std::string_view field, double value);
//! Throws unless `value` is finite and `value > lo`.
void require_greater(std::string_view field, double value, double lo);
//! Throws unless `value` is finite and `value >= lo`.
void require_at_least(std::string_view field, double value, double lo);
//! Throws unless `value` is finite and `lo < value < hi`.
void require_open_interval(std::string_view field, double value, double lo, double hi);
//! Throws unless `value` is finite and `lo <= value <= hi`.
void require_closed_interval(std::string_view field, double value, double lo, double hi);
//! Throws unless `value` is finite and within the physical range `r` (physical_ranges.hpp).
void require_in(std::string_view field, double value, ranges::Range r);
//! Throws unless `value > 0` (positive infinity allowed: it means "no limit"); NaN is rejected.
void require_positive_limit(std::string_view field, double value);

//! A number as the messages write it: ten significant digits, "nan" and "inf" spelled out.
std::string show(double value);
//! The rule `allowed` sets on `symbol`, its ends written as `lo` and `hi` (numbers or field names),
//! with `unit` after the range, e.g. `satisfy 0.001 <= m <= 10000 kg`; what follows "must" in a message.
std::string rule_text(std::string_view symbol, const ranges::Allowed& allowed, std::string_view lo, std::string_view hi,
                      std::string_view unit);
//! The rule of `spec` as the docs write it, its field ends by name: `0 < sigma < 1`, `h >= ts`.
std::string describe(const ranges::ParameterSpec& spec);
//! Throws unless `allowed` accepts `value` with the ends `lo` and `hi` (allowed's own, or the values
//! of the fields it names); the message names `field`, the value, the range and `unit`.
void require_allowed(std::string_view field, double value, const ranges::Allowed& allowed, double lo, double hi,
                     std::string_view unit);

//! The end `ref` of a range in `table` on `s`: `fallback` when `ref` is empty, else the value of the
//! field it names (negated for "-name"); throws std::logic_error when the table has no such field.
template <class S, std::size_t N>
double end_of(const std::array<ranges::Field<S>, N>& table, const S& s, std::string_view ref, double fallback) {
  // a plain end, or the named field's value, negated for a leading '-'
  if (ref.empty()) return fallback;
  const bool negate = ref.front() == '-';
  const std::string_view name = negate ? ref.substr(1) : ref;
  for (const auto& f : table)
    if (f.spec.key == name) return negate ? -f.value(s) : f.value(s);
  throw std::logic_error("schema: no field '" + std::string(name) + "' for a range's end");
}

//! Checks every field of `table` that applies to `s`, in table order: throws std::invalid_argument
//! naming `prefix.key`, the value, the allowed range and the unit of the first one out of range.
template <class S, std::size_t N>
void require_fields(std::string_view prefix, const S& s, const std::array<ranges::Field<S>, N>& table) {
  // each field that applies, its ends resolved on the same struct
  for (const auto& f : table) {
    if (f.applies != nullptr && !f.applies(s)) continue;
    const ranges::Allowed& a = f.spec.allowed;
    require_allowed(std::string(prefix) + "." + std::string(f.spec.key), f.value(s), a, end_of(table, s, a.lo_ref, a.lo),
                    end_of(table, s, a.hi_ref, a.hi), f.spec.unit);
  }
}

}  // namespace grindforce::validation
