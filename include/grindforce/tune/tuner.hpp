#pragma once
//! \file tuner.hpp
//! \brief `grindforce tune`: a controller's parameters for a scenario's cell, robust over a range of
//! contact stiffness and command delay.
//!
//! The search, deterministic for a seed and independent of the number of jobs:
//! 1. the scenario's own parameters are evaluated (the start, reported beside the result);
//! 2. a seeded uniform sample of the search box (on a log scale for every parameter; a fifth of the
//!    evaluations, at most 1000) is evaluated, candidates in parallel;
//! 3. NLopt's subplex (LN_SBPLX, a derivative-free local method that tolerates the kinks a worst case
//!    over plants makes) runs four searches, one per job at a time, each with a fixed share of the
//!    evaluations: search k from the k-th of the start and the best feasible sample points, and,
//!    each time it converges before its share is spent, again from the (k + 4)-th, (k + 8)-th, ...,
//!    and when those run out, from its own best so far for as long as a restart improves on it.
//! Each candidate first passes the exact stability verdict (core/stability.hpp) with a margin at every
//! stiffness of a log-spaced grid over the range and at every command delay of the range; only then
//! is it simulated, on the nominal plant and at the corners of the ranges, and its cost is the worst
//! of those runs. On the arm (`plant.model: panda`) a run whose joint torque saturates or whose joint
//! speed exceeds the Panda's limit rejects the candidate. A time budget stops the search with the
//! best candidate so far (the result then depends on the machine's speed).

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "grindforce/core/impedance_params.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/tune/tune_options.hpp"

namespace grindforce::tune {

//! One searched parameter.
struct SearchDimension {
  std::string key;  //!< its scenario key under the controller (b, sigma, kp, ...)
  double lo{0.0};   //!< lower end of the search [the parameter's unit]; > 0
  double hi{0.0};   //!< upper end of the search [the parameter's unit]; > lo
};

//! A plant of the robust set: the scenario with another contact stiffness and command delay.
struct RobustPlant {
  std::string label;      //!< "nominal", "k_lo, delay 2", ...
  double stiffness{0.0};  //!< contact stiffness k_e [N/m]
  int delay{0};           //!< robot command delay [samples] (the 1-D plant's; the arm keeps its own)
};

//! What one candidate did on one plant (on f_e, the scenario's first desired-force step).
struct PlantOutcome {
  double overshoot_pct{0.0};    //!< overshoot [%]
  double settling_time{0.0};    //!< settling time into the band [s]; NaN if it never settles
  double max_error{0.0};        //!< steady max |f_e - f_d| [N]
  double rms_error{0.0};        //!< steady RMS of f_e - f_d [N]
  double ise{0.0};              //!< integral of (f_e - f_d)^2 from the step to the end [N^2*s]
  double cost{0.0};             //!< the weighted cost (tune_options.hpp, CostWeights)
  bool limits_exceeded{false};  //!< the arm saturated a joint torque or exceeded a joint speed
};

//! One evaluated candidate.
struct Candidate {
  std::size_t index{0};                //!< its place in the deterministic order of evaluation
  std::string stage;                   //!< "start", "sample" or "local N"
  std::vector<double> values;          //!< the parameters, in the order of the search dimensions
  double spectral_radius{0.0};         //!< the largest spectral radius over the verdict's grid [-]
  bool feasible{false};                //!< passed the verdict with the margin and stayed within the arm's limits
  std::string rejection;               //!< why it is not feasible; empty if it is
  std::vector<PlantOutcome> outcomes;  //!< one per robust plant; empty when the verdict rejected it
  double cost{0.0};  //!< worst cost over the plants; for an infeasible candidate a penalty above every feasible cost
  //! The outcome that set the cost (the worst plant); nullptr when there is none.
  const PlantOutcome* worst() const noexcept;
};

//! The result of a tuning run.
struct TuneResult {
  std::string controller;                 //!< the tuned controller's name
  std::vector<SearchDimension> space;     //!< what was searched
  std::vector<RobustPlant> plants;        //!< the plants each feasible candidate ran on
  std::vector<double> verdict_stiffness;  //!< the stiffnesses the verdict checked [N/m]
  std::vector<int> verdict_delays;        //!< the command delays the verdict checked [samples]
  std::vector<Candidate> candidates;      //!< every candidate, in order of index; [0] is the start
  std::size_t best{0};                    //!< index of the best candidate (lowest cost, then lowest index)
  bool stopped_by_budget{false};          //!< the time budget ended the search
  double elapsed_s{0.0};                  //!< wall-clock time of the search [s]
  int jobs{1};                            //!< worker threads used

  //! The start candidate (the scenario's own parameters).
  const Candidate& start() const { return candidates.front(); }
  //! The best candidate.
  const Candidate& tuned() const { return candidates.at(best); }
};

//! Progress of a search: candidates evaluated, the planned total, the best feasible cost so far
//! (infinity while there is none) and the elapsed time [s]. Called from worker threads, serialised.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total, double best_cost, double elapsed_s)>;

//! The parameters a law is tuned over by default, with their search intervals: every required
//! parameter the law reads, and contact_threshold when the law adapts from contact.
std::vector<SearchDimension> default_search_space(const sim::Scenario& scenario, const sim::ControllerSpec& controller);

//! The controller's parameters with `values` (in the order of `space`) set.
ImpedanceParams apply(const ImpedanceParams& params, const std::vector<SearchDimension>& space,
                      const std::vector<double>& values);

//! Runs the search. Throws std::invalid_argument for bad options, an unknown controller or
//! parameter, or a start whose parameters are invalid.
TuneResult tune(const sim::Scenario& scenario, const TuneOptions& options, const ProgressCallback& progress = {});

//! Runs the same search over an explicit list of cells instead of the ranges around one scenario:
//! each cell is a plant of the robust set as it is (its own stiffness, delay and everything else), the
//! verdict checks each cell's nominal loop with the margin, and a candidate's cost is its worst over
//! the cells. The controller, its start values, the cost's metrics and the evaluations are the first
//! cell's; the options' stiffness and delay ranges are not used. Throws std::invalid_argument as
//! tune() does, and for an empty list.
TuneResult tune_cells(const std::vector<sim::Scenario>& cells, const TuneOptions& options,
                      const ProgressCallback& progress = {});

//! The scenario on the robust plant `plant`: its contact stiffness, with the stiffness disturbance
//! and the patch scaled by the same factor, and (on the 1-D plant) its command delay.
sim::Scenario scenario_on(const sim::Scenario& scenario, const RobustPlant& plant);

}  // namespace grindforce::tune
