#pragma once
//! \file study.hpp
//! \brief `grindforce study`: the laws compared over a family of cells, each tuned, in three
//! protocols, with paired statistics.
//!
//! (a) `given`: each law's set from the base scenario on every cell (what `compare` does, per cell);
//! (b) `per-cell`: each law tuned on each cell by `tune`'s engine with the same evaluations, cost,
//!     ranges and margin (the ceiling of each law);
//! (c) `family`: one set per law tuned for the worst case over a training sample of cells
//!     (tune::tune_cells), then evaluated on the study's cells, which the training never saw.
//! A law is "stable with margin" on a cell when the exact verdict (core/stability.hpp) gives a
//! spectral radius <= 1 - margin on the cell's nominal loop (for (b): the tuned set passed tune's
//! robust verdict); it is simulated and measured whenever the radius is below 1 (as `compare` would
//! run it), so a set refused only by the margin (a slow adaptation mode) is still measured. Each
//! cell's work is seeded by its index and gathered in order, so the result does not depend on the
//! number of jobs (unless a time budget stops a tuning).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "grindforce/core/metrics.hpp"
#include "grindforce/study/family.hpp"

namespace grindforce::study {

//! One of the study's protocols.
enum class Protocol {
  given,     //!< (a) the base scenario's sets
  per_cell,  //!< (b) tuned on each cell
  family,    //!< (c) tuned once for the family's training sample, evaluated on held-out cells
};

//! "a (given)", "b (tuned per cell)", "c (tuned for the family)".
std::string protocol_label(Protocol protocol);
//! "a", "b" or "c".
std::string protocol_letter(Protocol protocol);

//! Options of a study.
struct StudyOptions {
  std::vector<std::string> laws{"cic", "avic", "dpavic", "admittance"};  //!< the laws compared, each once
  std::vector<Protocol> protocols{Protocol::given, Protocol::per_cell, Protocol::family};  //!< run, each once
  std::size_t cells{50};    //!< cells of the study; 1..100000
  std::size_t training{8};  //!< cells of protocol (c)'s training sample; 1..1000
  int evaluations{0};       //!< candidates per tuning; 0: 300 on the 1-D plant, 40 on the arm; else 10..10^6
  double budget_s{0.0};     //!< wall-clock limit of each tuning [s]; 0: none (else results depend on speed)
  int jobs{0};              //!< worker threads; 0: every core. The result does not depend on it
  std::uint64_t seed{1};    //!< seed of the cells, the tunings and the bootstrap
  double margin{1e-5};      //!< stability margin: spectral radius <= 1 - margin [-]; 0..0.5 (tune's default)
  int resamples{2000};      //!< bootstrap resamples of each paired interval; 100..10^6

  //! Throws std::invalid_argument naming the option, the value and the allowed range.
  void validate() const;
};

//! What one law did on one cell under one protocol.
struct Outcome {
  Protocol protocol{Protocol::given};  //!< the protocol
  std::size_t cell{0};                 //!< the study cell's index
  std::string law;                     //!< the law's name
  std::string controller;              //!< the base scenario's controller for it
  //! the set it ran with, as overrides (`controllers.<name>.<key>`, exact); empty for the base's own
  std::vector<sim::Override> set;
  //! stable (spectral radius < 1 on the cell's nominal loop, tuned: a feasible set was found): run and
  //! measured, as `compare` runs it
  bool stable{false};
  //! stable with the margin (spectral radius <= 1 - margin; for (c) the set was also feasible on every
  //! training cell): the fraction the study reports
  bool with_margin{false};
  double spectral_radius{0.0};  //!< the verdict's radius on the cell's nominal loop [-]
  std::string reason;           //!< why it is not stable with margin; empty when it is
  StepMetrics metrics{};        //!< the first step's metrics on f_e; meaningful only when stable
  std::size_t evaluations{0};   //!< candidates its tuning evaluated (0 for (a))
};

//! Median, 90th percentile and worst of a metric over the cells a law is stable on.
struct Spread {
  std::size_t n{0};    //!< values
  double median{0.0};  //!< linear interpolation between order statistics; +inf for "never"
  double p90{0.0};     //!< likewise at 0.9
  double worst{0.0};   //!< the largest
};

//! The quantiles of `values` (NaN counted as +inf: a run that never settles); n = 0 when empty.
Spread spread(std::vector<double> values);

//! A paired comparison of law A with law B on one metric (lower is better) over the same cells.
struct Paired {
  std::size_t cells{0};   //!< cells compared
  double wins{0.0};       //!< A better: stable where B is not, or both stable and A's value lower
  double losses{0.0};     //!< B better likewise
  double ties{0.0};       //!< neither (both unstable, or equal values)
  double win_rate{0.0};   //!< (wins + ties / 2) / cells [-]
  std::size_t both{0};    //!< cells where both are stable with finite values: the differences' sample
  double mean_diff{0.0};  //!< mean of A - B over those [the metric's unit]; NaN when both = 0
  double lo{0.0};         //!< the bootstrap 95 % interval's low end (2.5 % percentile); NaN when both = 0
  double hi{0.0};         //!< its high end (97.5 %); NaN when both = 0
  //! "better" (hi < 0), "worse" (lo > 0) or "no difference shown"
  std::string verdict() const;
};

//! The paired comparison of `a` with `b` (one value per cell; std::nullopt: unstable there), with
//! `resamples` bootstrap means of the differences drawn by `seed`.
Paired paired(const std::vector<std::optional<double>>& a, const std::vector<std::optional<double>>& b, int resamples,
              std::uint64_t seed);

//! The family-wide set of one law (protocol c).
struct FamilySet {
  std::string law;                 //!< the law
  bool feasible{false};            //!< tune_cells found a set stable with margin on every training cell
  double cost{0.0};                //!< its worst cost over the training cells
  std::vector<sim::Override> set;  //!< its values, as overrides
  std::size_t evaluations{0};      //!< candidates evaluated
  std::string rejection;           //!< why the best is not feasible; empty when it is
};

//! A study's result.
struct StudyResult {
  Family family;                       //!< the family
  StudyOptions options;                //!< the options, the defaults resolved
  std::vector<Cell> cells;             //!< the study's cells
  std::vector<Cell> training;          //!< protocol (c)'s training cells (never among `cells`)
  std::vector<FamilySet> family_sets;  //!< one per law when protocol (c) ran
  //! every outcome, protocol by protocol (in the options' order), cell by cell, law by law
  std::vector<Outcome> outcomes;
  double elapsed_s{0.0};  //!< wall-clock time [s]
  int jobs{1};            //!< worker threads used

  //! The outcome of `law` on `cell` under `protocol`, or nullptr.
  const Outcome* find(Protocol protocol, std::size_t cell, const std::string& law) const;
};

//! Progress: units done, the total, and what just finished. Called from worker threads, serialised.
using StudyProgress = std::function<void(std::size_t done, std::size_t total, const std::string& what)>;

//! The base scenario's controller for `law`: the one named as the law, else the first of that law;
//! throws std::invalid_argument naming the law and the family when there is none.
const sim::ControllerSpec& controller_for(const Family& family, const std::string& law);

//! Runs the study. Throws std::invalid_argument for bad options or a law the family has no set for.
StudyResult run_study(const Family& family, const StudyOptions& options, const StudyProgress& progress = {});

//! study.csv: one row per cell x law x protocol: protocol, cell, law, controller, every drawn
//! parameter by its scenario key, stable_with_margin, stable, spectral_radius, overshoot_pct,
//! settling_time_s (empty when it never settles), max_abs_error_N, rms_error_N, evaluations, set
//! (the tuned values as `KEY=VALUE` separated by spaces), reason.
std::string study_csv(const StudyResult& result);

//! study.md: the family, the protocols, per law and protocol the fraction stable and the spread of
//! each metric, the paired comparisons with their intervals, and how to reproduce a row.
std::string study_markdown(const StudyResult& result);

//! study.html: study.md as one HTML page (headings, lists, tables; text escaped) and, when `figures`,
//! the --plot figures (study-<metric>.svg, study-failures-<protocol>.svg) inline after it.
std::string study_html(const StudyResult& result, bool figures);

//! The metrics the study compares: overshoot_pct [%], settling_time_s [s], max_abs_error_N [N].
std::vector<std::string> study_metrics();

//! A metric of an outcome by its name in study_metrics(); std::nullopt when it is not stable.
std::optional<double> metric_of(const Outcome& outcome, const std::string& metric);

}  // namespace grindforce::study
