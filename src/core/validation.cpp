#include "grindforce/core/validation.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace grindforce::validation {

std::string show(double v) {
  // enough digits to be recognised
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

namespace {

[[noreturn]] void fail(std::string_view field, double value, std::string_view rule) {
  std::string msg;
  msg.append(field).append(" = ").append(show(value)).append(" is out of range: must ");
  msg.append(rule);
  throw std::invalid_argument(msg);
}

std::string name(std::string_view field) {
  // the last dotted component is the symbol used in the rule text
  const auto dot = field.rfind('.');
  return std::string(dot == std::string_view::npos ? field : field.substr(dot + 1));
}

}  // namespace

void require_finite(std::string_view field, double value) {
  if (!std::isfinite(value)) fail(field, value, "be finite");
}

void require_greater(std::string_view field, double value, double lo) {
  if (!std::isfinite(value) || !(value > lo))
    fail(field, value, "be finite and satisfy " + name(field) + " > " + show(lo));
}

void require_at_least(std::string_view field, double value, double lo) {
  if (!std::isfinite(value) || !(value >= lo))
    fail(field, value, "be finite and satisfy " + name(field) + " >= " + show(lo));
}

void require_open_interval(std::string_view field, double value, double lo, double hi) {
  if (!std::isfinite(value) || !(value > lo && value < hi))
    fail(field, value, "satisfy " + show(lo) + " < " + name(field) + " < " + show(hi));
}

void require_closed_interval(std::string_view field, double value, double lo, double hi) {
  if (!std::isfinite(value) || !(value >= lo && value <= hi))
    fail(field, value, "satisfy " + show(lo) + " <= " + name(field) + " <= " + show(hi));
}

void require_in(std::string_view field, double value, ranges::Range r) {
  require_closed_interval(field, value, r.lo, r.hi);
}

void require_positive_limit(std::string_view field, double value) {
  if (std::isnan(value) || !(value > 0.0)) fail(field, value, "be > 0 (use inf for no limit)");
}

std::string rule_text(std::string_view symbol, const ranges::Allowed& a, std::string_view lo, std::string_view hi,
                      std::string_view unit) {
  const bool has_lo = !a.lo_ref.empty() || std::isfinite(a.lo);
  const bool has_hi = !a.hi_ref.empty() || std::isfinite(a.hi);
  std::string u;
  if (!unit.empty()) u.append(" ").append(unit);
  std::string rule;
  // the shape of the interval: a limit, both ends, one end, or none
  if (a.unlimited) {
    rule.append("be > ").append(lo).append(u).append(" (use inf for no limit)");
  } else if (has_lo && has_hi) {
    rule.append("satisfy ").append(lo).append(a.lo_open ? " < " : " <= ").append(symbol);
    rule.append(a.hi_open ? " < " : " <= ").append(hi).append(u);
  } else if (has_lo) {
    rule.append("be finite and satisfy ").append(symbol).append(a.lo_open ? " > " : " >= ").append(lo).append(u);
  } else if (has_hi) {
    rule.append("be finite and satisfy ").append(symbol).append(a.hi_open ? " < " : " <= ").append(hi).append(u);
  } else {
    rule.append("be finite");
  }
  // the value that switches it off
  if (a.zero_off) rule.append(", or be 0 (off)");
  return rule;
}

std::string describe(const ranges::ParameterSpec& spec) {
  // the ends by name where a field sets them, else as numbers
  const ranges::Allowed& a = spec.allowed;
  const std::string lo = a.lo_ref.empty() ? show(a.lo) : std::string(a.lo_ref);
  const std::string hi = a.hi_ref.empty() ? show(a.hi) : std::string(a.hi_ref);
  std::string rule = rule_text(spec.key, a, lo, hi, "");
  // the rule without the verb: "0 < sigma < 1", "> 0 (use inf for no limit)"
  for (const std::string_view verb : {"be finite and satisfy ", "satisfy ", "be "}) {
    if (rule.starts_with(verb)) {
      rule.erase(0, verb.size());
      break;
    }
  }
  return rule;
}

void require_allowed(std::string_view field, double value, const ranges::Allowed& a, double lo, double hi,
                     std::string_view unit) {
  // the value that switches it off, and +infinity for a limit
  if (a.zero_off && value == 0.0) return;
  if (a.unlimited && value == std::numeric_limits<double>::infinity()) return;
  // a finite value within both ends
  const bool above_lo = a.lo_open ? value > lo : value >= lo;
  const bool below_hi = a.hi_open ? value < hi : value <= hi;
  if (std::isfinite(value) && above_lo && below_hi) return;
  fail(field, value, rule_text(name(field), a, show(lo), show(hi), unit));
}

}  // namespace grindforce::validation
