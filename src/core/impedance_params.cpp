#include "grindforce/core/impedance_params.hpp"

#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce {

void ImpedanceParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  // the sample time, which every law runs at, and h's lower end
  const LawParameter& t = kSampleTimeParameter;
  validation::require_allowed(p + std::string(t.key), ts, t.allowed, t.allowed.lo, t.allowed.hi, t.unit);
  // every field of a group the law reads, and those checked whatever the law
  for (const LawParameter& f : kImpedanceParameters) {
    if (!f.checked_always && !law_reads(law, f.group, use_ntd)) continue;
    const double lo = f.allowed.lo_ref == t.key ? ts : f.allowed.lo;
    validation::require_allowed(p + std::string(f.key), this->*f.field, f.allowed, lo, f.allowed.hi, f.unit);
  }
}

ImpedanceParams ImpedanceParams::cic(double m, double b, double k) {
  ImpedanceParams p;
  p.law = ImpedanceLaw::cic;
  p.m = m;
  p.b = b;
  p.k = k;
  p.use_ntd = false;
  return p;
}

ImpedanceParams ImpedanceParams::avic(double m, double b, double k, double sigma) {
  ImpedanceParams p = cic(m, b, k);
  p.law = ImpedanceLaw::avic;
  p.sigma = sigma;
  return p;
}

ImpedanceParams ImpedanceParams::dpavic(double m, double b, double k, double sigma, double kp, double kd, double ki,
                                        double r, double h) {
  ImpedanceParams p = avic(m, b, k, sigma);
  p.law = ImpedanceLaw::dpavic;
  p.kp = kp;
  p.kd = kd;
  p.ki = ki;
  p.use_ntd = true;
  p.r = r;
  p.h = h;
  return p;
}

ImpedanceParams ImpedanceParams::admittance(double m, double b, double k, double compliance, double r, double h) {
  ImpedanceParams p = cic(m, b, k);
  p.law = ImpedanceLaw::admittance;
  p.feedforward_compliance = compliance;
  p.use_ntd = true;
  p.r = r;
  p.h = h;
  return p;
}

std::string law_names(std::string_view separator) {
  std::string out;
  for (const LawTraits& t : kImpedanceLaws) {
    if (!out.empty()) out += separator;
    out += t.name;
  }
  return out;
}

}  // namespace grindforce
