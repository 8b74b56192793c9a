#pragma once
//! \file tune_output.hpp
//! \brief What `grindforce tune` writes: the override file, every candidate as CSV, and a report.

#include <string>

#include "grindforce/sim/scenario.hpp"
#include "grindforce/tune/tuner.hpp"

namespace grindforce::tune {

//! tuned.yaml: one `controllers.<name>.<key>: value` line per tuned parameter (full precision), which
//! `simulate --set-file` and `compare --set-file` read as overrides; comments say where it came from.
//! Throws std::invalid_argument when the result has no feasible candidate (no set to write).
std::string tuned_yaml(const sim::Scenario& scenario, const TuneResult& result);

//! tune.csv: one row per candidate in order of evaluation: index, stage, the parameters, the
//! verdict's worst spectral radius, feasible (0/1), the cost, the worst plant's overshoot [%],
//! settling [s], max and RMS error [N] and ISE [N^2*s], and the best cost so far.
std::string tune_csv(const TuneResult& result);

//! tune.md: the start's and the tuned parameters side by side, their figures on the nominal plant
//! and at the ends of the ranges, the verdict's ranges, the cost's weights and the search's figures.
std::string tune_report_markdown(const sim::Scenario& scenario, const TuneOptions& options, const TuneResult& result);

}  // namespace grindforce::tune
