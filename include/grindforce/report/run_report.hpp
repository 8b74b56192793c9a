#pragma once
//! \file run_report.hpp
//! \brief What a `grindforce run` did, from its directory: figures of its trace and report.html.
//!
//! A run's directory holds trace.csv (one row per cycle: the columns of runtime/trace_writer.hpp,
//! read by name, so a trace without `x_measured` or `f_contact` values still draws) and stats.json.
//! The figures: the measured force against f_d and the band, the commanded and measured position,
//! the supervisor's state over time with the fault marked, and the histograms of the period and of
//! the robot link's latency. report.html holds the figures inline, the trace's force figures, the
//! faults and the statistics (packet counts, timing).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace grindforce::report {

//! One change of the supervisor's state in a run's trace.
struct StateChange {
  std::uint64_t cycle{0};  //!< the cycle it happened in
  double t{0.0};           //!< its time [s]
  std::string state;       //!< the new state: active, hold or retract
  std::string fault;       //!< the latched cause then (none while active)
};

//! Figures of a run's force, read from its trace.
struct RunTraceSummary {
  std::uint64_t cycles{0};                   //!< rows of the trace
  double duration{0.0};                      //!< time of the last row [s]
  double band{0.2};                          //!< half-width of the force band [N]
  double first_in_band{-1.0};                //!< first time |f_m - f_d| <= band [s]; -1 never
  double in_band_fraction{0.0};              //!< of the active cycles from first_in_band on, those within the band
  double max_error_after_band{0.0};          //!< the largest |f_m - f_d| of those cycles [N]
  double rms_error_after_band{0.0};          //!< their RMS error [N]
  bool has_measured_position{false};         //!< the trace has the x_measured column
  bool has_contact_force{false};             //!< some row has the true contact force (simulated hardware)
  std::vector<StateChange> state_changes{};  //!< every change of state, in order
};

//! Reads DIR/trace.csv of a run (regular file, at most io::kMaxTraceBytes) and summarises its
//! force against the band; throws std::runtime_error naming the file and the row when it is not a
//! run's trace.
RunTraceSummary summarize_run_trace(const std::filesystem::path& trace_csv, double band = 0.2);

//! True when DIR holds a `run`'s output (stats.json and a trace.csv whose header starts with `cycle,`).
bool is_run_directory(const std::filesystem::path& dir);

//! Draws the run's figures into DIR (run-force, run-position, run-state, run-timing; .png and .svg)
//! and writes DIR/report.html with them inline, the summary, the faults and stats.json's figures.
//! Needs gnuplot; returns the files written.
std::vector<std::filesystem::path> plot_run(const std::filesystem::path& dir, double band = 0.2);

}  // namespace grindforce::report
