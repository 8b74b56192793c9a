#pragma once
//! \file output.hpp
//! \brief What runs leave behind: trace CSV, metrics JSON, comparison tables, written atomically.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/core/metrics.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

//! A JSON number, or null for NaN and the infinities.
std::string json_number(double v);
//! A JSON string literal, quoted, with the characters JSON requires escaped.
std::string json_string(std::string_view s);

//! The exact header line of trace.csv (without the newline).
inline constexpr std::string_view kTraceCsvHeader =
    "t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma";

//! Appends the trace as CSV (header, then one row per sample; shortest round-trip decimals) to `out`.
void append_trace_csv(const Trace& trace, std::string& out);

//! Appends the arm's samples as joints.csv: `t,q1..q7,qd1..qd7,tau1..tau7,tool_x,tool_y,tool_z,
//! tool_qw,tool_qx,tool_qy,tool_qz` (SI units, the tool's disc centre and orientation in the base);
//! only the header when the trace has no arm samples.
void append_joints_csv(const Trace& trace, std::string& out);

//! Reads a trace.csv written by append_trace_csv (delta_b, not in the file, is left at 0). Throws
//! std::runtime_error naming the file, the row and the column on a malformed file.
Trace read_trace_csv(const std::filesystem::path& path);

//! The metrics of one run as a JSON object: scenario, controller, law, the first step's
//! overshoot_pct, settling_time_s (null if never settled), max_abs_error_N, rms_error_N,
//! mean_error_N, faults, and a `steps` array with the metrics of every step.
std::string metrics_json(const Scenario& scenario, const ControllerSpec& controller,
                         const std::vector<StepMetrics>& steps, std::size_t faults);

//! One row of a comparison: one controller on one step of one scenario.
struct ComparisonRow {
  std::string scenario;    //!< scenario name
  std::string controller;  //!< controller name; "name@Ts" for a later step at T seconds
  StepMetrics metrics{};   //!< what we measured
  std::size_t faults{0};   //!< faulty control samples in the run
  std::optional<double> paper_overshoot_pct;  //!< what the paper reports [%], if it does
  std::optional<double> paper_error_N;        //!< what the paper reports [N], if it does
};

//! Called after each controller's run of a comparison, with its trace and step metrics.
using RunObserver = std::function<void(const ControllerSpec&, const Trace&, const std::vector<StepMetrics>&)>;

//! Runs every controller of a scenario and returns one row per controller and step; `on_run`, if
//! given, sees each run as it finishes.
std::vector<ComparisonRow> compare_scenario(const Scenario& scenario, const RunObserver& on_run = {});

//! compare.csv: header `scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,
//! rms_error_N,paper_overshoot_pct,paper_error_N`, then the rows; empty cells where there is nothing.
std::string comparison_csv(const std::vector<ComparisonRow>& rows);

//! One Markdown table per scenario (in the order of the rows), ours beside the paper's figures.
std::string comparison_markdown(const std::vector<ComparisonRow>& rows);

//! Files written all together or not at all: each is staged beside its target, then all are
//! renamed into place. A failure before commit() leaves no file behind.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  //! Removes staged files that were never committed.
  ~OutputBatch();
  //! Stages `content` for `path`; throws std::runtime_error naming the path if it cannot be written
  //! or is already staged in this batch.
  void add(const std::filesystem::path& path, std::string_view content);
  //! Renames every staged file into place; throws std::runtime_error naming the path on failure.
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // temp, target
};

}  // namespace grindforce::sim
