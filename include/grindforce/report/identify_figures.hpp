#pragma once
//! \file identify_figures.hpp
//! \brief The figure of a cell identification: the measured data against the identified model,
//! phase by phase, rendered by gnuplot like the report's other figures.

#include <filesystem>
#include <string>
#include <vector>

namespace grindforce::report {

//! Draws `identify.png` and `.svg` into `out_dir` from a CSV with columns t, phase (0..4: rest,
//! free, approach, contact, retract), x_command, x_measured, x_model, f_measured, f_model
//! (identify::model_csv): a panel per phase, the force (or in free space the position) measured
//! against the model. Needs gnuplot; returns the files written.
std::vector<std::filesystem::path> plot_identification(const std::filesystem::path& csv,
                                                       const std::filesystem::path& out_dir, const std::string& title);

}  // namespace grindforce::report
