#pragma once
//! \file stability_report.hpp
//! \brief Stability of a scenario's controllers on its plant: the exact verdict, the paper's Routh
//! approximation, the stiffness margin and, for an unstable loop, the nearest stable change.

#include <optional>
#include <string>
#include <vector>

#include "grindforce/core/stability.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

//! The loop a scenario's plant and sensor make around a controller, at the nominal stiffness.
LoopPlant loop_plant(const Scenario& scenario);
//! The same loop with the workpiece's stiffness `stiffness` [N/m], as the plant's row reads it (the
//! tool-pad plant: the pad in series with it).
LoopPlant loop_plant_at(const Scenario& scenario, double stiffness);

//! Everything `grindforce stability` reports for one controller.
struct StabilityReport {
  std::string controller;  //!< controller name
  //! the adaptation form; the verdict is exact for the product form, approximate for literal_lambda
  DampingAdaptation adaptation{DampingAdaptation::product};
  StabilityVerdict verdict{};                     //!< the exact discrete verdict at the nominal stiffness
  RouthVerdict routh{};                           //!< the paper's approximation at the nominal stiffness
  double stiffness{0.0};                          //!< the nominal stiffness [N/m]
  double search_lo{0.0};                          //!< low end of the stiffness searched [N/m]
  double search_hi{0.0};                          //!< high end of the stiffness searched [N/m]
  std::optional<StiffnessInterval> margin;        //!< the stable stiffness interval found
  std::optional<double> largest_stable_sigma;     //!< for an unstable adaptive law
  std::optional<double> smallest_stable_damping;  //!< for an unstable loop
};

//! The report for one controller, searching the stiffness margin over [lo, hi] N/m.
StabilityReport stability_report(const Scenario& scenario, const ControllerSpec& controller, double lo, double hi);

//! The lowest and the highest contact stiffness the scenario reaches [N/m]: its disturbance over
//! time, its patch, and (the lowest) a thin wall in series, statically k k_w / (k + k_w).
std::pair<double, double> stiffness_extremes(const Scenario& scenario);

//! std::nullopt when the loop is stable at the nominal stiffness and at the extremes a stiffness
//! disturbance reaches; otherwise the message that refuses to run it, with the spectral radius and
//! the nearest stable change. A loop too large to analyse is refused as unchecked; the
//! literal-lambda form, whose linearisation at rest decides nothing, is never refused.
std::optional<std::string> stability_refusal(const Scenario& scenario, const ControllerSpec& controller);

//! A human-readable block per report.
std::string stability_text(const Scenario& scenario, const std::vector<StabilityReport>& reports);

//! A JSON array with an object per report: scenario, controller, stable, exact (false for the
//! literal-lambda form), spectral_radius, states,
//! dominant_damping_ratio, dominant_frequency_hz, least_damping_ratio, least_damped_frequency_hz,
//! slowest_time_constant_s,
//! stiffness_margin_N_per_m ([lo, hi] or null), routh_stable, largest_stable_sigma,
//! smallest_stable_damping.
std::string stability_json(const Scenario& scenario, const std::vector<StabilityReport>& reports);

}  // namespace grindforce::sim
