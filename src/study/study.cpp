#include "grindforce/study/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "grindforce/core/random.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "grindforce/tune/tuner.hpp"

namespace grindforce::study {
namespace {

using Clock = std::chrono::steady_clock;

// the tuning's candidates by default on the 1-D plant and on the arm
constexpr int kEvaluations1d = 300;
constexpr int kEvaluationsArm = 40;

// the tuned values as overrides of the controller's keys, exact
std::vector<sim::Override> set_of(const std::string& controller, const std::vector<tune::SearchDimension>& space,
                                  const std::vector<double>& values) {
  std::vector<sim::Override> out;
  for (std::size_t i = 0; i < space.size(); ++i)
    out.push_back({fmt::format("controllers.{}.{}", controller, space[i].key), fmt::format("{:.17g}", values[i]), ""});
  return out;
}

// the exact verdict on the cell's nominal loop, and the run when it passes with the margin
void evaluate(const sim::Scenario& cell, const sim::ControllerSpec& spec, double margin, Outcome& o) {
  ImpedanceParams p = spec.params;
  p.ts = cell.sample_time;
  o.spectral_radius = analyze_stability(p, sim::loop_plant(cell)).spectral_radius;
  o.with_margin = o.spectral_radius <= 1.0 - margin;
  if (!o.with_margin)
    o.reason = fmt::format("spectral radius {:.7f} > 1 - margin {:.7f}", o.spectral_radius, 1.0 - margin);
  // run only a loop that converges
  if (!(o.spectral_radius < 1.0)) return;
  sim::Simulation simulation(cell, spec);
  sim::Trace trace;
  simulation.run(trace);
  o.metrics = sim::evaluate(cell, trace).front();
  o.stable = true;
}

// tune's options for one law of the study
tune::TuneOptions tune_options(const StudyOptions& o, const std::string& controller, int evaluations, int jobs) {
  tune::TuneOptions t;
  t.controller = controller;
  t.evaluations = evaluations;
  t.budget_s = o.budget_s;
  t.jobs = jobs;
  t.seed = o.seed;
  t.stability_margin = o.margin;
  return t;
}

// runs work(i) for i in 0..n-1 on `jobs` threads
template <typename Work>
void parallel_for(std::size_t n, int jobs, const Work& work) {
  std::atomic<std::size_t> next{0};
  const auto run = [&] {
    for (std::size_t i = next++; i < n; i = next++) work(i);
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs && static_cast<std::size_t>(j) < n; ++j) threads.emplace_back(run);
  run();
  for (auto& t : threads) t.join();
}

}  // namespace

std::string protocol_label(Protocol protocol) {
  switch (protocol) {
    case Protocol::given: return "a (given sets)";
    case Protocol::per_cell: return "b (tuned per cell)";
    case Protocol::family: return "c (tuned for the family)";
  }
  return "?";
}

std::string protocol_letter(Protocol protocol) {
  switch (protocol) {
    case Protocol::given: return "a";
    case Protocol::per_cell: return "b";
    case Protocol::family: return "c";
  }
  return "?";
}

void StudyOptions::validate() const {
  if (laws.empty()) throw std::invalid_argument("--laws: empty; name at least one of cic, avic, dpavic, admittance");
  for (std::size_t i = 0; i < laws.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (laws[i] == laws[j]) throw std::invalid_argument(fmt::format("--laws: '{}' is given twice", laws[i]));
  if (protocols.empty()) throw std::invalid_argument("--protocols: empty; name at least one of a, b, c");
  if (cells < 1 || cells > 100000) throw std::invalid_argument(fmt::format("--cells {}: must be 1..100000", cells));
  if (training < 1 || training > 1000) throw std::invalid_argument(fmt::format("--train {}: must be 1..1000", training));
  if (evaluations != 0 && (evaluations < 10 || evaluations > 1000000))
    throw std::invalid_argument(fmt::format("--evaluations {}: must be 0 (the default) or 10..1000000", evaluations));
  if (!(budget_s >= 0.0) || !std::isfinite(budget_s))
    throw std::invalid_argument(fmt::format("--budget {}: must be >= 0 s", budget_s));
  if (jobs < 0 || jobs > 1024) throw std::invalid_argument(fmt::format("--jobs {}: must be 0..1024", jobs));
  if (!(margin >= 0.0 && margin <= 0.5)) throw std::invalid_argument(fmt::format("--margin {}: must be 0..0.5", margin));
  if (resamples < 100 || resamples > 1000000)
    throw std::invalid_argument(fmt::format("--resamples {}: must be 100..1000000", resamples));
}

const Outcome* StudyResult::find(Protocol protocol, std::size_t cell, const std::string& law) const {
  for (const auto& o : outcomes)
    if (o.protocol == protocol && o.cell == cell && o.law == law) return &o;
  return nullptr;
}

Spread spread(std::vector<double> values) {
  Spread s;
  s.n = values.size();
  if (values.empty()) return s;
  // a run that never settles is the worst there is
  for (auto& v : values)
    if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const double frac = pos - static_cast<double>(i);
    if (i + 1 >= values.size() || frac == 0.0) return values[i];
    if (std::isinf(values[i + 1])) return values[i + 1];
    return values[i] + frac * (values[i + 1] - values[i]);
  };
  s.median = at(0.5);
  s.p90 = at(0.9);
  s.worst = values.back();
  return s;
}

std::string Paired::verdict() const {
  if (both == 0 || std::isnan(lo)) return "no difference shown";
  if (hi < 0.0) return "better";
  if (lo > 0.0) return "worse";
  return "no difference shown";
}

Paired paired(const std::vector<std::optional<double>>& a, const std::vector<std::optional<double>>& b, int resamples,
              std::uint64_t seed) {
  Paired p;
  p.cells = std::min(a.size(), b.size());
  std::vector<double> diffs;
  // who wins each cell: the stable one, else the lower value (never settling is the worst)
  for (std::size_t i = 0; i < p.cells; ++i) {
    if (!a[i] && !b[i]) {
      p.ties += 1.0;
      continue;
    }
    if (!b[i]) {
      p.wins += 1.0;
      continue;
    }
    if (!a[i]) {
      p.losses += 1.0;
      continue;
    }
    const double x = std::isnan(*a[i]) ? std::numeric_limits<double>::infinity() : *a[i];
    const double y = std::isnan(*b[i]) ? std::numeric_limits<double>::infinity() : *b[i];
    if (x < y) p.wins += 1.0;
    if (y < x) p.losses += 1.0;
    if (x == y) p.ties += 1.0;
    if (std::isfinite(x) && std::isfinite(y)) diffs.push_back(x - y);
  }
  p.win_rate = p.cells > 0 ? (p.wins + 0.5 * p.ties) / static_cast<double>(p.cells) : 0.0;
  p.both = diffs.size();
  if (diffs.empty()) {
    p.mean_diff = p.lo = p.hi = std::numeric_limits<double>::quiet_NaN();
    return p;
  }
  double sum = 0.0;
  for (const double d : diffs) sum += d;
  p.mean_diff = sum / static_cast<double>(diffs.size());
  // the bootstrap: resampled means of the differences, their 2.5 % and 97.5 % percentiles
  RandomEngine rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (auto& m : means) {
    double s = 0.0;
    for (std::size_t k = 0; k < diffs.size(); ++k) {
      const auto i = std::min(diffs.size() - 1,
                              static_cast<std::size_t>(uniform_open01(rng) * static_cast<double>(diffs.size())));
      s += diffs[i];
    }
    m = s / static_cast<double>(diffs.size());
  }
  std::sort(means.begin(), means.end());
  const auto n = means.size();
  p.lo = means[static_cast<std::size_t>(std::floor(0.025 * static_cast<double>(n)))];
  p.hi = means[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.975 * static_cast<double>(n))) - 1)];
  return p;
}

std::vector<std::string> study_metrics() { return {"overshoot_pct", "settling_time_s", "max_abs_error_N"}; }

std::optional<double> metric_of(const Outcome& outcome, const std::string& metric) {
  if (!outcome.stable) return std::nullopt;
  if (metric == "overshoot_pct") return outcome.metrics.overshoot_pct;
  if (metric == "settling_time_s") return outcome.metrics.settling_time;
  if (metric == "max_abs_error_N") return outcome.metrics.max_abs_error;
  throw std::invalid_argument(
      fmt::format("metric '{}': expected one of overshoot_pct, settling_time_s, "
                  "max_abs_error_N",
                  metric));
}

const sim::ControllerSpec& controller_for(const Family& family, const std::string& law) {
  // a law at all, then the base's controller of it
  if (!law_from_name(law))
    throw std::invalid_argument(fmt::format("--laws {}: '{}' is not a law (laws: {})", law, law, law_names(", ")));
  const auto& controllers = family.base_scenario.controllers;
  if (const sim::ControllerSpec* named = family.base_scenario.find_controller(law);
      named != nullptr && to_string(named->params.law) == law)
    return *named;
  for (const auto& c : controllers)
    if (to_string(c.params.law) == law) return c;
  throw std::invalid_argument(fmt::format(
      "--laws {}: the family {} (base {}) has no {} controller; add one under the family's controllers: (laws: {})", law,
      family.name, family.base, law, law_names(", ")));
}

StudyResult run_study(const Family& family, const StudyOptions& options, const StudyProgress& progress) {
  options.validate();
  const auto begin = Clock::now();
  StudyResult r;
  r.family = family;
  r.options = options;
  const bool arm = !sim::plant_traits(family.base_scenario.plant.model).position_loop;
  if (r.options.evaluations == 0) r.options.evaluations = arm ? kEvaluationsArm : kEvaluations1d;
  r.jobs = options.jobs > 0 ? options.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<const sim::ControllerSpec*> specs;
  for (const auto& law : options.laws) specs.push_back(&controller_for(family, law));
  const bool run_family = std::find(options.protocols.begin(), options.protocols.end(), Protocol::family) !=
                          options.protocols.end();

  // the cells, drawn in parallel, each from its own stream
  r.cells.resize(options.cells);
  parallel_for(options.cells, r.jobs, [&](std::size_t i) { r.cells[i] = draw_cell(family, options.seed, i); });
  if (run_family) {
    r.training.resize(options.training);
    parallel_for(options.training, r.jobs,
                 [&](std::size_t i) { r.training[i] = draw_cell(family, options.seed, i, true); });
  }

  // progress: every outcome, and each family-wide tuning as one unit
  const std::size_t laws = options.laws.size();
  const std::size_t total = options.protocols.size() * options.cells * laws + (run_family ? laws : 0);
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto finished = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress(done, total, what);
  };

  // the family-wide sets first (protocol c): one tuning per law over the training cells
  std::vector<sim::ControllerSpec> family_specs;
  if (run_family) {
    std::vector<sim::Scenario> training;
    for (const auto& c : r.training) training.push_back(c.scenario);
    for (std::size_t l = 0; l < laws; ++l) {
      const tune::TuneResult t = tune::tune_cells(training,
                                                  tune_options(r.options, specs[l]->name, r.options.evaluations, r.jobs));
      const tune::Candidate& best = t.tuned();
      FamilySet set{options.laws[l],     best.feasible, best.cost, set_of(specs[l]->name, t.space, best.values),
                    t.candidates.size(), best.rejection};
      sim::ControllerSpec spec = *specs[l];
      spec.params = tune::apply(spec.params, t.space, best.values);
      family_specs.push_back(spec);
      r.family_sets.push_back(std::move(set));
      finished(fmt::format("{}: the family-wide set", options.laws[l]));
    }
  }

  // every protocol on every cell, cells in parallel, gathered in order
  std::vector<std::vector<Outcome>> per_cell(options.cells);
  parallel_for(options.cells, r.jobs, [&](std::size_t i) {
    const sim::Scenario& cell = r.cells[i].scenario;
    for (const Protocol protocol : options.protocols) {
      for (std::size_t l = 0; l < laws; ++l) {
        Outcome o;
        o.protocol = protocol;
        o.cell = i;
        o.law = options.laws[l];
        o.controller = specs[l]->name;
        const sim::ControllerSpec* own = cell.find_controller(specs[l]->name);
        if (protocol == Protocol::given) {
          evaluate(cell, *own, options.margin, o);
        } else if (protocol == Protocol::per_cell) {
          // tune's engine on this cell alone, one thread (the cells are the parallel work)
          const tune::TuneResult t = tune::tune(cell, tune_options(r.options, own->name, r.options.evaluations, 1));
          const tune::Candidate& best = t.tuned();
          o.evaluations = t.candidates.size();
          o.set = set_of(own->name, t.space, best.values);
          if (!best.feasible) {
            o.reason = fmt::format("no feasible set in {} candidates: {}", t.candidates.size(), best.rejection);
            o.spectral_radius = best.spectral_radius;
          } else {
            sim::ControllerSpec spec = *own;
            spec.params = tune::apply(own->params, t.space, best.values);
            evaluate(cell, spec, options.margin, o);
          }
        } else {
          const FamilySet& set = r.family_sets[l];
          o.set = set.set;
          o.evaluations = set.evaluations;
          evaluate(cell, family_specs[l], options.margin, o);
          if (o.with_margin && !set.feasible) {
            o.with_margin = false;
            o.reason = fmt::format("no family-wide set was feasible on the training cells: {}", set.rejection);
          }
        }
        per_cell[i].push_back(std::move(o));
        finished(fmt::format("cell {} {} {}", i, protocol_letter(protocol), options.laws[l]));
      }
    }
  });
  // protocol by protocol, cell by cell, law by law
  for (const Protocol protocol : options.protocols)
    for (const auto& outcomes : per_cell)
      for (const auto& o : outcomes)
        if (o.protocol == protocol) r.outcomes.push_back(o);
  r.elapsed_s = std::chrono::duration<double>(Clock::now() - begin).count();
  return r;
}

}  // namespace grindforce::study
