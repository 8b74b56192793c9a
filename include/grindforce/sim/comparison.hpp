#pragma once
//! \file comparison.hpp
//! \brief A comparison of a scenario's controllers: each run's metrics.json, the rows of compare.csv
//! and compare.md, and the runner that produces them.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grindforce/core/metrics.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

//! The metrics of one run as a JSON object: scenario, controller, law, the first step's
//! overshoot_pct, settling_time_s (null if never settled), max_abs_error_N, rms_error_N,
//! mean_error_N, disturbance_peak_pct (null without a disturbance), band_N, faults, and a `steps`
//! array with the metrics of every step. `extra_member`, when not empty, is one more member
//! (`"name": value`, e.g. the process metrics) put before `steps`.
std::string metrics_json(const Scenario& scenario, const ControllerSpec& controller,
                         const std::vector<StepMetrics>& steps, std::size_t faults, std::string_view extra_member = {});

//! One row of a comparison: one controller on one step of one scenario.
struct ComparisonRow {
  std::string scenario;                       //!< scenario name
  std::string controller;                     //!< controller name; "name@Ts" for a later step at T seconds
  StepMetrics metrics{};                      //!< what we measured
  std::size_t faults{0};                      //!< faulty control samples in the run
  std::optional<double> paper_overshoot_pct;  //!< what the paper reports [%], if it does
  std::optional<double> paper_error_N;        //!< what the paper reports [N], if it does
  //! further measured columns, name and value (the process metrics of the run's first step)
  std::vector<std::pair<std::string, double>> extra;
};

//! Called after each controller's run of a comparison, with its trace and step metrics.
using RunObserver = std::function<void(const ControllerSpec&, const Trace&, const std::vector<StepMetrics>&)>;

//! Runs every controller of a scenario and returns one row per controller and step; `on_run`, if
//! given, sees each run as it finishes.
std::vector<ComparisonRow> compare_scenario(const Scenario& scenario, const RunObserver& on_run = {});

//! The most runs compare_scenarios() runs at once.
inline constexpr int kMaxJobs = 256;

//! The number of runs at once that `jobs` asks for: itself for 1..kMaxJobs, one per processor for 0;
//! throws std::invalid_argument naming the value and the range otherwise.
int resolve_jobs(int jobs);

//! Called after each run of compare_scenarios(), with the indices of its scenario and its controller.
using IndexedRunObserver =
    std::function<void(std::size_t scenario, std::size_t controller, const Trace&, const std::vector<StepMetrics>&)>;

//! Runs every controller of every scenario, `jobs` runs at once (resolve_jobs(): 0 is one per
//! processor): on the calling thread, where the caller's CancelScope holds, and on jobs - 1 more.
//! Returns, for each scenario, the rows compare_scenario() gives it, the same whatever `jobs` (each
//! run is deterministic and independent of the others). `on_run`, if given,
//! sees each run as it finishes on the thread that ran it: calls for different runs come at once
//! and in any order, so each must touch only what belongs to its run. After a failure no further
//! run starts; once every thread has stopped, the failure of the earliest run is rethrown.
std::vector<std::vector<ComparisonRow>> compare_scenarios(const std::vector<Scenario>& scenarios, int jobs,
                                                          const IndexedRunObserver& on_run = {});

//! compare.csv: header `scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,
//! rms_error_N,paper_overshoot_pct,paper_error_N`, then `disturbance_peak_pct` when any row's plant
//! has a disturbance, then every `extra` column any row has (in the order first seen), then the
//! rows; empty cells where there is nothing.
std::string comparison_csv(const std::vector<ComparisonRow>& rows);

//! One Markdown table per scenario (in the order of the rows), ours beside the paper's figures; a
//! scenario with a disturbance gets a last column with its peak (disturbance_peak_pct).
std::string comparison_markdown(const std::vector<ComparisonRow>& rows);

}  // namespace grindforce::sim
