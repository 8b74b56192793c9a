#pragma once
//! \file process_params.hpp
//! \brief The grinding process of a scenario (`process:`): tool, abrasive, Preston coefficient,
//! raster passes, the removal grid and the profile filter's cut-offs.
//!
//! Defaults are the paper's Table 4 (Ø50 mm tool, grit 100, 3000 rpm) with the Preston coefficient
//! estimated in docs/process.md (no measured value for 7050-T6 under grit 100 is published that we
//! could find); every result is also given relative to the mean removal, which does not depend on it.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::process {

//! What the grinding is: the tool on its pad, the abrasive and how the plate is covered.
struct ProcessParams {
  double tool_diameter{0.05};           //!< the disc's diameter [m]; 1e-3..1
  double contact_diameter{0.05};        //!< the uniform-pressure patch's diameter [m]; (0, tool_diameter]
  double spindle_rpm{3000.0};           //!< the disc's speed [rpm]; 0..1e5
  int grit{100};                        //!< the abrasive's grit number (FEPA P), recorded only; 16..5000
  double preston_coefficient{6.7e-12};  //!< Preston's K_p [1/Pa = m^2/N]; 1e-18..1e-6
  int passes{1};                        //!< parallel strokes of the raster; 1..1000
  double step_over{0.02};               //!< distance between neighbouring strokes [m]; 1e-6..1
  double grid{5e-4};                    //!< cell of the removal map [m]; 1e-6..1e-2
  double profile_step{1e-4};            //!< sampling of the centre-line profile [m]; 1e-7..1e-3
  double cutoff{0.8e-3};                //!< the Gaussian filter's cut-off lambda_c [m]; 1e-6..1
  double form_cutoff{8e-3};             //!< the long-wave (form) cut-off lambda_f [m]; > cutoff, <= 10

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "process") const;
  //! The patch's radius a [m].
  double contact_radius() const noexcept { return 0.5 * contact_diameter; }
  //! The patch's area A = pi a^2 [m^2].
  double contact_area() const noexcept;
};

//! The schema of `process.*`: what validate() checks and docs/parameters.md lists. validate() also
//! keeps profile_step <= cutoff / 4 (a few points per cut-off).
inline constexpr std::array<ranges::Field<ProcessParams>, 11> kProcessParameters{{
    {{"tool_diameter", "m", ranges::closed(1e-3, 1.0), "the disc's diameter"}, &ProcessParams::tool_diameter},
    {{"contact_diameter",
      "m",
      {.lo = 0.0, .lo_open = true, .hi_ref = "tool_diameter"},
      "the uniform-pressure patch's diameter, under the disc"},
     &ProcessParams::contact_diameter},
    {{"spindle_rpm", "rpm", ranges::closed(0.0, 1e5), "the disc's speed"}, &ProcessParams::spindle_rpm},
    {{"grit", "", ranges::closed(16.0, 5000.0), "the abrasive's grit number (FEPA P), recorded only"},
     nullptr,
     &ProcessParams::grit},
    {{"preston_coefficient", "1/Pa", ranges::closed(1e-18, 1e-6), "Preston's coefficient K_p"},
     &ProcessParams::preston_coefficient},
    {{"passes", "", ranges::closed(1.0, 1000.0), "parallel strokes of the raster"}, nullptr, &ProcessParams::passes},
    {{"step_over", "m", ranges::closed(1e-6, 1.0), "distance between neighbouring strokes"}, &ProcessParams::step_over},
    {{"grid", "m", ranges::closed(1e-6, 1e-2), "cell of the removal map"}, &ProcessParams::grid},
    {{"profile_step", "m", ranges::closed(1e-7, 1e-3), "sampling of the centre-line profile"},
     &ProcessParams::profile_step},
    {{"cutoff", "m", ranges::closed(1e-6, 1.0), "the Gaussian filter's cut-off lambda_c"}, &ProcessParams::cutoff},
    {{"form_cutoff", "m", {.hi = 10.0, .lo_open = true, .lo_ref = "cutoff"}, "the long-wave (form) cut-off lambda_f"},
     &ProcessParams::form_cutoff},
}};

//! Most cells a removal map may have (2.5e7 doubles, 200 MB).
inline constexpr double kMaxRemovalCells = 2.5e7;

//! Most points the centre-line profile may have: 10^7 (its half-dozen arrays of doubles about 0.5 GB).
inline constexpr double kMaxProfilePoints = 1e7;

//! Most multiply-adds the two Gaussian mean lines of the waviness may cost: 10^10 (seconds, not hours).
inline constexpr double kMaxFilterOperations = 1e10;

//! What a run's process evaluation will allocate and compute, from the parameters alone: known
//! before anything is allocated (process_plan()), checked by require_process_fits().
struct ProcessPlan {
  double stroke_length{0.0};      //!< L = feed_speed * samples * sample_time [m]
  double eval_begin{0.0};         //!< first x of the evaluated part [m]
  double eval_end{0.0};           //!< last x of the evaluated part [m]
  double profile_points{0.0};     //!< points of the centre-line profile, -a to L + a every profile_step
  std::size_t first{0};           //!< first profile point of the evaluated part (when it fits)
  std::size_t evaluated{0};       //!< profile points of the evaluated part (when it fits)
  double cutoff_half{0.0};        //!< the roughness kernel's half-width floor(cutoff / profile_step) [points]
  double form_half{0.0};          //!< the form kernel's half-width floor(form_cutoff / profile_step) [points]
  double filter_operations{0.0};  //!< multiply-adds of both mean lines over the evaluated part
  double map_cells{0.0};          //!< cells of the removal map
  //! The longest form_cutoff the evaluated part allows [m] (the filter needs form_cutoff of it
  //! at each end and a point between): form_cutoff must be below it; 0 when nothing is evaluated.
  double form_cutoff_limit(double profile_step) const noexcept;
};

//! The plan of a run of `samples` samples of `sample_time` [s] at `feed_speed` [m/s], evaluated
//! from `steady_after` [s] (NaN: from t = 0); the evaluated part is counted only when the profile
//! is within kMaxProfilePoints. Allocates nothing that grows with the parameters.
ProcessPlan process_plan(const ProcessParams& params, double feed_speed, double sample_time, std::size_t samples,
                         double steady_after) noexcept;

//! Throws std::invalid_argument naming the fields, their values and the bound when the plan's
//! removal map is above kMaxRemovalCells, its profile above kMaxProfilePoints, its evaluated part
//! empty, form_cutoff too long for the evaluated part (naming the longest it allows), or the
//! filter above kMaxFilterOperations.
void require_process_fits(const ProcessParams& params, const ProcessPlan& plan);

//! The scenario's `process:` section, read and checked, or std::nullopt when it has none. Throws
//! std::invalid_argument naming the file's line (or the `--set`), the key, the value and the range,
//! for an unknown key, a value of the wrong type or out of range, when the scenario has no feed
//! (plant.environment.surface.feed_speed must be > 0: the stroke is the feed), and when the run's
//! process evaluation would not fit (require_process_fits(): too many cells or points, no
//! evaluated part, a form_cutoff too long for the stroke, a filter too costly).
std::optional<ProcessParams> read_process_params(const sim::Scenario& scenario);

}  // namespace grindforce::process
