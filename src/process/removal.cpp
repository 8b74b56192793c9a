#include "grindforce/process/removal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::process {

double mean_relative_speed(double radius, double rpm, double feed_speed) {
  // the midpoint rule in r and theta, each ring weighted by its area
  constexpr int kRings = 256;
  constexpr int kSectors = 256;
  const double omega = rpm * 2.0 * std::numbers::pi / 60.0;
  double sum = 0.0;
  double area = 0.0;
  for (int i = 0; i < kRings; ++i) {
    const double r = radius * (i + 0.5) / kRings;
    for (int j = 0; j < kSectors; ++j) {
      const double theta = 2.0 * std::numbers::pi * (j + 0.5) / kSectors;
      // v = v_f e_x + omega e_z x (r cos, r sin) = (v_f - omega r sin, omega r cos)
      const double vx = feed_speed - omega * r * std::sin(theta);
      const double vy = omega * r * std::cos(theta);
      sum += r * std::hypot(vx, vy);
      area += r;
    }
  }
  return sum / area;
}

RemovalModel::RemovalModel(const ProcessParams& params, double feed_speed, double sample_time)
    : params_(params), feed_(feed_speed), ts_(sample_time) {
  params_.validate();
  validation::require_closed_interval("feed_speed", feed_speed, 1e-9, 10.0);
  validation::require_closed_interval("sample_time", sample_time, 1e-7, 1.0);
  v_rel_ = mean_relative_speed(params_.contact_radius(), params_.spindle_rpm, feed_);
  scale_ = params_.preston_coefficient * v_rel_ / feed_;
  q_.assign(1, 0.0);
}

void RemovalModel::set_force(std::span<const double> force) {
  // the pressure per sample and its running integral along the stroke, Q(s_k)
  const double area = params_.contact_area();
  const double step = feed_ * ts_;
  p_.resize(force.size());
  q_.resize(force.size() + 1);
  q_[0] = 0.0;
  for (std::size_t k = 0; k < force.size(); ++k) {
    if (!std::isfinite(force[k]))
      throw std::invalid_argument("the contact force at sample " + std::to_string(k) + " is " + std::to_string(force[k]) +
                                  ": removal needs a finite force");
    p_[k] = std::max(force[k], 0.0) / area;
    q_[k + 1] = q_[k] + p_[k] * step;
  }
}

double RemovalModel::stroke_length() const noexcept { return feed_ * ts_ * static_cast<double>(p_.size()); }

double RemovalModel::pass_y(int j) const noexcept { return (j - 0.5 * (params_.passes - 1)) * params_.step_over; }

double RemovalModel::swept(double s0, double s1) const noexcept {
  // Q(s): linear within a sample, 0 before the stroke and Q_N after it
  const double step = feed_ * ts_;
  const std::size_t n = p_.size();
  auto q = [&](double s) {
    if (s <= 0.0) return 0.0;
    const double u = s / step;
    if (u >= static_cast<double>(n)) return q_[n];
    const auto k = static_cast<std::size_t>(u);
    return q_[k] + p_[k] * (s - static_cast<double>(k) * step);
  };
  return q(s1) - q(s0);
}

double RemovalModel::pass_depth(int j, double x, double y) const noexcept {
  // the point is under the patch while the centre is within the chord's half-length of x
  const double a = params_.contact_radius();
  const double dy = y - pass_y(j);
  if (std::abs(dy) >= a) return 0.0;
  const double c = std::sqrt(a * a - dy * dy);
  return scale_ * swept(x - c, x + c);
}

double RemovalModel::depth(double x, double y) const noexcept {
  // the passes add
  double h = 0.0;
  for (int j = 0; j < params_.passes; ++j) h += pass_depth(j, x, y);
  return h;
}

namespace {

// the map's columns left of x = 0, right of it, and rows each side of y = 0
struct MapExtent {
  double left;
  double right;
  double side;
};

// cells centred on multiples of the grid, over the stroke and every pass's footprint
MapExtent map_extent(const ProcessParams& p, double stroke_length) noexcept {
  const double a = p.contact_radius();
  const double g = p.grid;
  const double half_width = 0.5 * (p.passes - 1) * p.step_over + a;
  return {std::ceil(a / g), std::ceil((stroke_length + a) / g), std::ceil(half_width / g)};
}

}  // namespace

double removal_map_cells(const ProcessParams& params, double stroke_length) noexcept {
  const MapExtent e = map_extent(params, stroke_length);
  return (e.left + e.right + 1.0) * (2.0 * e.side + 1.0);
}

RemovalMap RemovalModel::map() const {
  // the map's extent, refused before it is allocated when too large
  const double g = params_.grid;
  const double a = params_.contact_radius();
  RemovalMap m;
  m.dx = g;
  const MapExtent e = map_extent(params_, stroke_length());
  const auto left = static_cast<long long>(e.left);
  const auto right = static_cast<long long>(e.right);
  const auto side = static_cast<long long>(e.side);
  const double cells = removal_map_cells(params_, stroke_length());
  if (cells > kMaxRemovalCells)
    throw std::invalid_argument("process.grid = " + std::to_string(g) + " gives a removal map of " +
                                std::to_string(static_cast<long long>(cells)) + " cells, more than " +
                                std::to_string(static_cast<long long>(kMaxRemovalCells)) + ": use a coarser grid");
  m.nx = static_cast<std::size_t>(left + right + 1);
  m.ny = static_cast<std::size_t>(2 * side + 1);
  m.x0 = -static_cast<double>(left) * g;
  m.y0 = -static_cast<double>(side) * g;
  m.depth.assign(m.nx * m.ny, 0.0);
  // each pass over the rows its patch reaches, each row's chord computed once
  for (int j = 0; j < params_.passes; ++j) {
    for (std::size_t iy = 0; iy < m.ny; ++iy) {
      const double dy = m.y0 + static_cast<double>(iy) * g - pass_y(j);
      if (std::abs(dy) >= a) continue;
      const double c = std::sqrt(a * a - dy * dy);
      double* row = m.depth.data() + iy * m.nx;
      for (std::size_t ix = 0; ix < m.nx; ++ix) {
        const double x = m.x0 + static_cast<double>(ix) * g;
        row[ix] += scale_ * swept(x - c, x + c);
      }
    }
  }
  return m;
}

}  // namespace grindforce::process
