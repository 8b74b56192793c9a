#include "grindforce/process/profile_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace grindforce::process {
namespace {

void require_positive(const char* what, double v) {
  if (!std::isfinite(v) || !(v > 0.0))
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(v) + " must be positive and finite");
}

}  // namespace

double gaussian_weight(double x, double cutoff) noexcept {
  const double w = kGaussianAlpha * cutoff;
  const double u = x / w;
  return std::exp(-std::numbers::pi * u * u) / w;
}

double gaussian_transmission(double wavelength, double cutoff) noexcept {
  const double u = kGaussianAlpha * cutoff / wavelength;
  return std::exp(-std::numbers::pi * u * u);
}

std::vector<double> gaussian_weights(double dx, double cutoff) {
  require_positive("the profile's spacing", dx);
  require_positive("the cut-off", cutoff);
  // s(i dx) dx out to one cut-off each side, normalised; counted before it is allocated
  const double half = std::floor(cutoff / dx);
  if (!(2.0 * half + 1.0 <= kMaxFilterWeights))
    throw std::invalid_argument("the cut-off " + std::to_string(cutoff) + " m at the spacing " + std::to_string(dx) +
                                " m needs " + std::to_string(2.0 * half + 1.0) + " weights, more than " +
                                std::to_string(static_cast<long long>(kMaxFilterWeights)));
  const auto n = static_cast<std::size_t>(half);
  std::vector<double> w(2 * n + 1);
  double sum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double x = (static_cast<double>(i) - static_cast<double>(n)) * dx;
    w[i] = gaussian_weight(x, cutoff) * dx;
    sum += w[i];
  }
  for (double& v : w) v /= sum;
  return w;
}

std::vector<double> gaussian_mean_line(std::span<const double> z, double dx, double cutoff) {
  // a profile no longer than the kernel has no point to compute: no kernel is built
  require_positive("the profile's spacing", dx);
  require_positive("the cut-off", cutoff);
  std::vector<double> out(z.size(), std::numeric_limits<double>::quiet_NaN());
  if (!(static_cast<double>(z.size()) > 2.0 * std::floor(cutoff / dx))) return out;
  const std::vector<double> w = gaussian_weights(dx, cutoff);
  const std::size_t n = w.size() / 2;
  // the convolution where the kernel lies inside the profile
  for (std::size_t i = n; i + n < z.size(); ++i) {
    double m = 0.0;
    for (std::size_t j = 0; j < w.size(); ++j) m += w[j] * z[i + j - n];
    out[i] = m;
  }
  return out;
}

Waviness waviness(std::span<const double> z, double dx, double cutoff, double form_cutoff) {
  require_positive("the profile's spacing", dx);
  require_positive("the cut-off", cutoff);
  if (!std::isfinite(form_cutoff) || !(form_cutoff > cutoff))
    throw std::invalid_argument("the form cut-off " + std::to_string(form_cutoff) +
                                " must be finite and longer than the cut-off " + std::to_string(cutoff));
  // nothing evaluated, and no filter run, when the profile is too short for the form filter
  Waviness out;
  out.w.assign(z.size(), std::numeric_limits<double>::quiet_NaN());
  const double edge_points = std::floor(form_cutoff / dx);
  if (!(static_cast<double>(z.size()) > 2.0 * edge_points)) return out;
  const auto edge = static_cast<std::size_t>(edge_points);
  // the band between the two mean lines, where both are defined
  const std::vector<double> mean_c = gaussian_mean_line(z, dx, cutoff);
  const std::vector<double> mean_f = gaussian_mean_line(z, dx, form_cutoff);
  out.first = edge;
  out.count = z.size() - 2 * edge;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  double abs_sum = 0.0;
  double sq_sum = 0.0;
  for (std::size_t i = out.first; i < out.first + out.count; ++i) {
    const double w = mean_c[i] - mean_f[i];
    out.w[i] = w;
    abs_sum += std::abs(w);
    sq_sum += w * w;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  // Wa, Wq and Wt over the evaluated points
  const auto count = static_cast<double>(out.count);
  out.wa = abs_sum / count;
  out.wq = std::sqrt(sq_sum / count);
  out.wt = hi - lo;
  return out;
}

}  // namespace grindforce::process
