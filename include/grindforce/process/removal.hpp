#pragma once
//! \file removal.hpp
//! \brief Material removal by Preston's law, integrated over the tool's footprint along the stroke.
//!
//! Preston: dh/dt = K_p p v_rel. The pressure is uniform over a circular patch of radius a under
//! the disc, p = F / (pi a^2) while F > 0 (a flat disc parallel to the plate on a compliant pad: a
//! Winkler pad compresses evenly, so the pressure is uniform and the patch is the pad's face, for
//! any force and pad stiffness; a smaller patch, from a tilted or crowned pad, is given as
//! `contact_diameter`). v_rel is the relative speed of abrasive and plate averaged over the patch,
//! |v_f e_x + omega e_z x rho| over rho in the patch (about 2 omega a / 3). The force holds over
//! each sample (zero-order hold, as the controller sees it) while the tool's centre feeds at v_f
//! along x from x = 0, so a point (x, y) of a stroke at y_j is under the patch while the centre is
//! within the chord half-length c = sqrt(a^2 - (y - y_j)^2) of x, and its depth is exactly
//!
//!   h(x, y) = K_p v_rel / v_f * (Q(x + c) - Q(x - c)),   Q(s) = integral_0^s p(s') ds',
//!
//! Q piecewise linear over the samples: each point costs two look-ups, whatever the patch's size.
//! A raster repeats the run's force on `passes` strokes `step_over` apart, centred on y = 0; depths
//! add.

#include <cstddef>
#include <span>
#include <vector>

#include "grindforce/process/process_params.hpp"

namespace grindforce::process {

//! Depth of material removed per cell of a regular grid.
struct RemovalMap {
  double x0{0.0};             //!< x of the first column's cell centres [m]
  double y0{0.0};             //!< y of the first row's cell centres [m]
  double dx{0.0};             //!< cell size, both directions [m]
  std::size_t nx{0};          //!< columns (along the feed)
  std::size_t ny{0};          //!< rows (across the feed)
  std::vector<double> depth;  //!< depth at each cell centre, row-major (iy * nx + ix) [m]

  //! The depth at column ix, row iy [m].
  double at(std::size_t ix, std::size_t iy) const noexcept { return depth[iy * nx + ix]; }
};

//! The removal of one run's force over a raster of strokes.
class RemovalModel {
 public:
  //! Validates the parameters, feed v_f [m/s] (> 0) and sample time [s]; throws std::invalid_argument.
  RemovalModel(const ProcessParams& params, double feed_speed, double sample_time);
  //! Takes the run's normal contact force per sample [N] (negative: no contact, no removal);
  //! throws std::invalid_argument naming the first sample that is NaN or infinite.
  void set_force(std::span<const double> force);
  //! The relative speed v_rel averaged over the patch [m/s].
  double relative_speed() const noexcept { return v_rel_; }
  //! The stroke's length L = v_f * samples * sample_time [m].
  double stroke_length() const noexcept;
  //! The centre line's y of pass j [m]: (j - (passes - 1)/2) * step_over.
  double pass_y(int j) const noexcept;
  //! The depth of one pass at (x, y) [m].
  double pass_depth(int j, double x, double y) const noexcept;
  //! The depth of all passes at (x, y) [m].
  double depth(double x, double y) const noexcept;
  //! The map on the params' grid: x from -a to L + a, y over every pass's footprint, cells centred
  //! on multiples of the grid (x = 0 and y = 0 are cell centres). Throws std::invalid_argument
  //! when it would have more than kMaxRemovalCells cells.
  RemovalMap map() const;
  //! The parameters.
  const ProcessParams& params() const noexcept { return params_; }

 private:
  double swept(double s0, double s1) const noexcept;  // Q(s1) - Q(s0)

  ProcessParams params_{};
  double feed_{0.0};
  double ts_{0.0};
  double v_rel_{0.0};
  double scale_{0.0};      // K_p v_rel / v_f
  std::vector<double> q_;  // Q at each sample boundary s_k = k v_f ts [Pa m]
  std::vector<double> p_;  // pressure per sample [Pa]
};

//! The cells of the removal map of a stroke of `stroke_length` [m] on the params' grid (what
//! RemovalModel::map() allocates), computed without allocating.
double removal_map_cells(const ProcessParams& params, double stroke_length) noexcept;

//! The mean of |v_f e_x + omega e_z x rho| over a disc of radius a [m] (omega from rpm), by a
//! 256 x 256 polar midpoint rule [m/s].
double mean_relative_speed(double radius, double rpm, double feed_speed);

}  // namespace grindforce::process
