#pragma once
//! \file study_figures.hpp
//! \brief The study's figures (gnuplot, through the report part's driver): a box plot per metric
//! and a map per protocol of where each law fails.

#include <filesystem>
#include <vector>

#include "grindforce/study/study.hpp"

namespace grindforce::study {

//! Draws study-<metric>.png/.svg (a box per law and protocol over the cells it is stable on) and
//! study-failures-<protocol>.png/.svg (each cell at its contact stiffness [N/m] and loop delay, robot's
//! plus sensor's [samples], marked stable or not, a panel per law) into `dir`; returns the files
//! written. Throws std::runtime_error, saying what to install, when gnuplot is missing.
std::vector<std::filesystem::path> plot_study(const StudyResult& result, const std::filesystem::path& dir);

}  // namespace grindforce::study
