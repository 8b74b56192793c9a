#pragma once
//! \file report.hpp
//! \brief The comparison report: a Markdown file and a self-contained HTML page (figures inline)
//! with a summary of where the simulation matches the paper, then one section per scenario.

#include <filesystem>
#include <string>
#include <vector>

#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::report {

//! What the report is made of.
struct ReportInput {
  std::vector<sim::Scenario> scenarios;  //!< the scenarios compared, in order
  std::vector<sim::ComparisonRow> rows;  //!< their comparison rows
  //! the rows of the scenarios whose controllers read the contact transition differently from the
  //! spec's default, run under that default (sim::spec_default_reading); only those of adaptive
  //! controllers with a paper overshoot are read
  std::vector<sim::ComparisonRow> default_rows;
  std::filesystem::path dir;  //!< the output directory the report and figures live in
  bool figures{false};        //!< the figures were drawn (DIR/<scenario>/*.png)
};

//! One finding of the summary: a claim of the paper's and whether our run bears it out.
struct Finding {
  std::string scenario;  //!< the scenario it concerns
  std::string claim;     //!< what the paper reports
  bool holds{false};     //!< whether our simulation agrees
  std::string detail;    //!< our figures behind the verdict
};

//! The paper's qualitative claims checked against our rows: DPAVIC overshoots least, the overshoot
//! ordering CIC > AVIC > DPAVIC, DPAVIC within the band once settled, the NTD reduces overshoot.
std::vector<Finding> summarize(const ReportInput& input);

//! report.md: links to the figures relative to `input.dir`.
std::string report_markdown(const ReportInput& input);

//! report.html: the same content in one file, every figure embedded as a data: URI.
std::string report_html(const ReportInput& input);

//! The files `compare` writes at the top of its output directory, beside the scenarios' folders.
inline constexpr std::string_view kCompareFiles[] = {"compare.csv", "compare.md", "report.md", "report.html"};

//! Throws std::invalid_argument when a scenario is named like one of kCompareFiles, ignoring case:
//! its folder would stand in the place of a file the report writes. (A controller cannot be named
//! like a figure: its name is a YAML key, and keys hold no '.'.)
void check_output_names(const std::vector<sim::Scenario>& scenarios);

//! Standard base64 (RFC 4648) of bytes, for data: URIs.
std::string base64(std::string_view bytes);

}  // namespace grindforce::report
