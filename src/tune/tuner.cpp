#include "grindforce/tune/tuner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <nlopt.hpp>
#include <stdexcept>
#include <thread>

#include "grindforce/core/random.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/sim/panda_description.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"

namespace grindforce::tune {
namespace {

using Clock = std::chrono::steady_clock;

// an infeasible candidate costs more than any feasible one; the excess radius guides the search back
constexpr double kInfeasible = 1e6;
// local searches per run: fixed, so the result does not depend on the number of jobs
constexpr std::size_t kLocalSearches = 4;
// the uniform sample's size at most: the rest of a large budget goes to the local searches
constexpr int kMaxSamples = 1000;

double* field_of(ImpedanceParams& p, std::string_view key) {
  for (const auto& f : kImpedanceParameters)
    if (f.key == key) return &(p.*f.field);
  return nullptr;
}

// the interval of `key` on this scenario, from the schema's tunable bounds: h no shorter than a
// sample, the contact threshold above the noise
SearchDimension dimension(const sim::Scenario& scenario, std::string_view key) {
  for (const auto& f : kImpedanceParameters) {
    if (f.key != key || !f.tunable.tunable()) continue;
    SearchDimension d{std::string(key), f.tunable.lo, f.tunable.hi};
    if (key == "h") d.lo = std::max(d.lo, scenario.sample_time);
    if (key == "contact_threshold") d.lo = std::max(d.lo, 3.0 * scenario.sensor.noise_std);
    return d;
  }
  std::string keys;
  for (const auto& f : kImpedanceParameters)
    if (f.tunable.tunable()) keys += (keys.empty() ? "" : ", ") + std::string(f.key);
  throw std::invalid_argument(fmt::format("tune: '{}' is not a tunable parameter (tunable: {})", key, keys));
}

// a point of the unit cube as parameter values: log-uniform over each interval
std::vector<double> values_at(const std::vector<SearchDimension>& space, const std::vector<double>& u) {
  std::vector<double> v(space.size());
  for (std::size_t i = 0; i < space.size(); ++i)
    v[i] = space[i].lo * std::pow(space[i].hi / space[i].lo, std::clamp(u[i], 0.0, 1.0));
  return v;
}

// parameter values as a point of the unit cube
std::vector<double> unit_of(const std::vector<SearchDimension>& space, const std::vector<double>& v) {
  std::vector<double> u(space.size());
  for (std::size_t i = 0; i < space.size(); ++i)
    u[i] = std::clamp(std::log(v[i] / space[i].lo) / std::log(space[i].hi / space[i].lo), 0.0, 1.0);
  return u;
}

// the integral of (f_e - f_d)^2 from the first step on [N^2*s]
double integral_squared_error(const sim::Scenario& s, const sim::Trace& trace, double from) {
  double sum = 0.0;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (trace.t[i] < from) continue;
    const double e = trace.f_contact[i] - trace.f_desired[i];
    sum += e * e;
  }
  return sum * s.sample_time;
}

// whether an arm run left the Panda's torque or speed limits
bool arm_limits_exceeded(const sim::Trace& trace) {
  if (trace.arm.empty()) return false;
  if (trace.saturations > 0) return true;
  const sim::PandaLimits limits = sim::panda_limits();
  for (const auto& a : trace.arm)
    for (std::size_t j = 0; j < a.qd.size(); ++j)
      if (std::abs(a.qd[j]) > limits.qd_max[j]) return true;
  return false;
}

// the largest |dx| of a run [m] and the largest |d dx/dt| [m/s]
std::pair<double, double> displacement_extremes(const sim::Trace& trace, double ts) {
  double largest = 0.0, fastest = 0.0;
  for (std::size_t k = 0; k < trace.dx.size(); ++k) {
    largest = std::max(largest, std::abs(trace.dx[k]));
    if (k > 0) fastest = std::max(fastest, std::abs(trace.dx[k] - trace.dx[k - 1]) / ts);
  }
  return {largest, fastest};
}

// everything a search needs, shared read-only by its threads
struct Problem {
  const sim::Scenario* scenario{nullptr};
  sim::ControllerSpec controller;
  TuneOptions options;
  std::vector<SearchDimension> space;
  std::vector<RobustPlant> plants;
  std::vector<sim::Scenario> plant_scenarios;
  std::vector<double> verdict_stiffness;
  std::vector<int> verdict_delays;
  std::vector<LoopPlant> verdict_loops;  // the loops the verdict checks, in order
  std::size_t planned{0};
  double start_settling{std::numeric_limits<double>::quiet_NaN()};  // the start's on the nominal plant [s]
  Clock::time_point begin{Clock::now()};
  Clock::time_point deadline{Clock::time_point::max()};
  // the runs' simulations, kept per plant scenario and reused by the next candidate (a new controller
  // on the calibrated plant gives a fresh simulation's trace, bit for bit; an arm's setup is a
  // seventh of its run)
  struct SimulationPool {
    std::mutex mutex;
    std::vector<std::unique_ptr<sim::Simulation>> idle;
  };
  mutable std::vector<std::unique_ptr<SimulationPool>> pools;
  // shared progress, serialised
  mutable std::mutex progress_mutex;
  mutable std::size_t done{0};
  mutable double best_cost{std::numeric_limits<double>::infinity()};
  mutable std::atomic<bool> stop{false};
  const ProgressCallback* progress{nullptr};

  double plant_cost(const PlantOutcome& o) const {
    const CostWeights& w = options.weights;
    const sim::Scenario& s = *scenario;
    const double band = s.metrics.band;
    const double settle = std::isnan(o.settling_time) ? s.duration + 1.0 : o.settling_time;
    return w.overshoot * o.overshoot_pct + w.band * (o.max_error / band) * (o.max_error / band) + w.settling * settle +
           w.rms * o.rms_error / band + w.ise * o.ise;
  }

  // a simulation of plant scenario i with `spec`'s controller: an idle one of the pool, else a new one
  std::unique_ptr<sim::Simulation> acquire(std::size_t i, const sim::ControllerSpec& spec) const {
    SimulationPool& pool = *pools[i];
    std::unique_ptr<sim::Simulation> simulation;
    {
      const std::lock_guard<std::mutex> lock(pool.mutex);
      if (!pool.idle.empty()) {
        simulation = std::move(pool.idle.back());
        pool.idle.pop_back();
      }
    }
    if (simulation == nullptr) return std::make_unique<sim::Simulation>(plant_scenarios[i], spec);
    simulation->set_controller(spec);
    return simulation;
  }

  // gives a simulation back to plant scenario i's pool
  void release(std::size_t i, std::unique_ptr<sim::Simulation> simulation) const {
    SimulationPool& pool = *pools[i];
    const std::lock_guard<std::mutex> lock(pool.mutex);
    pool.idle.push_back(std::move(simulation));
  }

  // one candidate: the verdict over the grid, then the runs on the robust plants (the start runs
  // on them even when the verdict rejects it, for the side-by-side report)
  Candidate evaluate(const std::vector<double>& values, bool always_run = false) const {
    Candidate c;
    c.values = values;
    ImpedanceParams p = apply(controller.params, space, values);
    p.ts = scenario->sample_time;
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      c.rejection = e.what();
      c.cost = 3.0 * kInfeasible;
      return c;
    }
    // the exact verdict with the margin on every loop of the ranges (or of the cells)
    for (const LoopPlant& loop : verdict_loops)
      c.spectral_radius = std::max(c.spectral_radius, analyze_stability(p, loop).spectral_radius);
    if (!(c.spectral_radius <= 1.0 - options.stability_margin)) {
      c.rejection = fmt::format("spectral radius {:.6f} > 1 - margin {:.6f}", c.spectral_radius,
                                1.0 - options.stability_margin);
      const double excess = std::isfinite(c.spectral_radius) ? c.spectral_radius - (1.0 - options.stability_margin) : 1.0;
      c.cost = kInfeasible * (1.0 + std::min(excess, 1.0));
      if (!always_run) return c;
    }
    const std::string verdict_rejection = c.rejection;
    // the runs; the cost is the worst plant's
    sim::ControllerSpec spec = controller;
    spec.params = p;
    sim::Trace trace;
    c.feasible = verdict_rejection.empty();
    for (std::size_t i = 0; i < plant_scenarios.size(); ++i) {
      const sim::Scenario& s = plant_scenarios[i];
      std::unique_ptr<sim::Simulation> simulation = acquire(i, spec);
      simulation->run(trace);
      release(i, std::move(simulation));
      const StepMetrics m = sim::evaluate(s, trace).front();
      PlantOutcome o;
      o.overshoot_pct = m.overshoot_pct;
      o.settling_time = m.settling_time;
      o.max_error = m.max_abs_error;
      o.rms_error = m.rms_error;
      o.ise = integral_squared_error(s, trace, m.step_time);
      o.limits_exceeded = arm_limits_exceeded(trace);
      o.cost = plant_cost(o);
      if (!std::isfinite(o.cost)) o.cost = kInfeasible;
      if (o.limits_exceeded && c.feasible) {
        c.feasible = false;
        c.rejection = "the arm saturated a joint torque or exceeded a joint speed";
      }
      // what the runtime's supervisor would fault: |dx| or its rate above the runtime's limits
      const auto [largest, fastest] = displacement_extremes(trace, s.sample_time);
      const bool too_far = options.displacement_limit > 0.0 && largest > options.displacement_limit;
      const bool too_fast = options.displacement_rate_limit > 0.0 && fastest > options.displacement_rate_limit;
      if (c.feasible && (too_far || too_fast)) {
        c.feasible = false;
        c.rejection = fmt::format(
            "its compensation displacement reaches {:.4f} m at {:.3f} m/s, beyond the runtime's limits ({} m, {} m/s: "
            "safety.displacement_limit and displacement_rate_limit, tune's --displacement-limit and "
            "--displacement-rate-limit)",
            largest, fastest, options.displacement_limit, options.displacement_rate_limit);
      }
      c.outcomes.push_back(o);
    }
    if (!verdict_rejection.empty()) return c;  // the verdict's penalty stays its cost
    // never slower than the parameters it replaces
    const double settling = c.outcomes.front().settling_time;
    if (c.feasible && options.no_slower_than_start && !std::isnan(start_settling) && !(settling <= start_settling)) {
      c.feasible = false;
      c.rejection = fmt::format("settles in {} on the nominal plant, later than the scenario's parameters ({:.3f} s)",
                                std::isnan(settling) ? std::string("never") : fmt::format("{:.3f} s", settling),
                                start_settling);
    }
    c.cost = 0.0;
    for (const auto& o : c.outcomes) c.cost = std::max(c.cost, o.cost);
    if (!c.feasible) c.cost += 2.0 * kInfeasible;
    return c;
  }

  // counts a finished candidate, reports progress and checks the budget
  void finished(const Candidate& c) const {
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (c.feasible) best_cost = std::min(best_cost, c.cost);
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
    if (progress != nullptr && *progress) (*progress)(done, planned, best_cost, elapsed);
    if (Clock::now() >= deadline) stop = true;
  }
};

// evaluates the points of a batch on `jobs` threads; the result is in the order of the points
std::vector<Candidate> evaluate_batch(const Problem& problem, const std::vector<std::vector<double>>& points, int jobs,
                                      bool always_run = false) {
  std::vector<Candidate> out(points.size());
  std::vector<char> evaluated(points.size(), 0);  // not vector<bool>: threads write neighbours
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < points.size(); i = next++) {
      if (problem.stop) return;
      out[i] = problem.evaluate(points[i], always_run);
      evaluated[i] = 1;
      problem.finished(out[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  // a budget stop leaves some points out
  std::vector<Candidate> done;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (evaluated[i]) done.push_back(std::move(out[i]));
  return done;
}

// one local search from `start` (a point of the unit cube) with at most `evaluations` candidates
std::vector<Candidate> local_search(const Problem& problem, const std::vector<double>& start, int evaluations) {
  std::vector<Candidate> out;
  if (problem.space.empty() || evaluations <= 0) return out;
  nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(problem.space.size()));
  opt.set_lower_bounds(0.0);
  opt.set_upper_bounds(1.0);
  opt.set_maxeval(evaluations);
  opt.set_xtol_abs(1e-4);
  opt.set_initial_step(0.05);
  struct Context {
    const Problem* problem;
    std::vector<Candidate>* out;
    nlopt::opt* opt;
  } context{&problem, &out, &opt};
  opt.set_min_objective(
      [](const std::vector<double>& u, std::vector<double>& /*grad*/, void* data) {
        auto& ctx = *static_cast<Context*>(data);
        if (ctx.problem->stop) ctx.opt->force_stop();
        Candidate c = ctx.problem->evaluate(values_at(ctx.problem->space, u));
        const double cost = c.cost;
        ctx.problem->finished(c);
        ctx.out->push_back(std::move(c));
        return cost;
      },
      &context);
  std::vector<double> u = start;
  double f = 0.0;
  try {
    opt.optimize(u, f);
  } catch (const nlopt::forced_stop&) {
    // the budget ended it; what it evaluated stays
  } catch (const nlopt::roundoff_limited&) {
    // converged as far as rounding allows
  }
  return out;
}

// the space: the law's parameters, or those asked for, widened to hold the start
std::vector<SearchDimension> search_space(const sim::Scenario& scenario, const sim::ControllerSpec& controller,
                                          const TuneOptions& options) {
  std::vector<SearchDimension> space;
  if (options.parameters.empty()) {
    space = default_search_space(scenario, controller);
  } else {
    for (const auto& key : options.parameters) space.push_back(dimension(scenario, key));
  }
  // the start must lie inside the box; widen the box to it when it does not
  ImpedanceParams start = controller.params;
  for (auto& d : space) {
    const double v = *field_of(start, d.key);
    if (v > 0.0) d.lo = std::min(d.lo, v), d.hi = std::max(d.hi, v);
  }
  return space;
}

// the search itself (the start, the sample, the local searches) on a problem whose plants are set
TuneResult search(Problem& problem, int default_evaluations) {
  const TuneOptions& options = problem.options;
  // the budget
  const int evaluations = options.evaluations > 0 ? options.evaluations : default_evaluations;
  problem.planned = static_cast<std::size_t>(evaluations);
  // a pool of simulations for each plant scenario
  problem.pools.clear();
  for (std::size_t i = 0; i < problem.plant_scenarios.size(); ++i)
    problem.pools.push_back(std::make_unique<Problem::SimulationPool>());
  const int jobs = options.jobs > 0 ? options.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (options.budget_s > 0.0)
    problem.deadline = problem.begin +
                       std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.budget_s));

  TuneResult result;
  result.controller = problem.controller.name;
  result.space = problem.space;
  result.plants = problem.plants;
  result.verdict_stiffness = problem.verdict_stiffness;
  result.verdict_delays = problem.verdict_delays;
  result.jobs = jobs;
  const auto keep = [&](std::vector<Candidate>&& batch, const std::string& stage) {
    for (auto& c : batch) {
      c.index = result.candidates.size();
      c.stage = stage;
      result.candidates.push_back(std::move(c));
    }
  };

  // 1. the start
  std::vector<double> start_values;
  for (const auto& dim : problem.space) start_values.push_back(*field_of(problem.controller.params, dim.key));
  keep(evaluate_batch(problem, {start_values}, 1, true), "start");
  if (!result.candidates.front().outcomes.empty())
    problem.start_settling = result.candidates.front().outcomes.front().settling_time;

  // 2. a seeded uniform sample of the box, evaluated in parallel
  const int samples = std::clamp(evaluations / 5, 1, kMaxSamples);
  RandomEngine rng(options.seed);
  std::vector<std::vector<double>> points(static_cast<std::size_t>(samples), std::vector<double>(problem.space.size()));
  for (auto& u : points)
    for (auto& x : u) x = uniform_open01(rng);
  std::vector<std::vector<double>> values;
  for (const auto& u : points) values.push_back(values_at(problem.space, u));
  keep(evaluate_batch(problem, values, jobs), "sample");

  // 3. local searches from the start and the best feasible sample points, one per thread at a time;
  // search k starts from point k, and when it converges early, again from point k + 4, k + 8, ...
  // until its share of the evaluations is spent
  std::vector<std::size_t> order(result.candidates.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return result.candidates[a].cost < result.candidates[b].cost; });
  std::vector<std::vector<double>> starts{unit_of(problem.space, start_values)};
  for (const std::size_t i : order)
    if (i != 0 && result.candidates[i].feasible) starts.push_back(unit_of(problem.space, result.candidates[i].values));
  const int remaining = std::max(0, evaluations - static_cast<int>(result.candidates.size()));
  const int share = remaining / static_cast<int>(kLocalSearches);
  std::vector<std::vector<Candidate>> local(kLocalSearches);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t search = next++; search < kLocalSearches; search = next++) {
      // from its own starts, then restarts from its best so far while they still improve it
      std::vector<Candidate>& mine = local[search];
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t s = search; !problem.stop; s += kLocalSearches) {
        const int left = share - static_cast<int>(mine.size());
        if (left <= 0) break;
        std::vector<double> from;
        if (s < starts.size()) {
          from = starts[s];
        } else {
          const auto it = std::min_element(mine.begin(), mine.end(),
                                           [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
          if (it == mine.end() || !(it->cost < best)) break;
          best = it->cost;
          from = unit_of(problem.space, it->values);
        }
        for (auto& c : local_search(problem, from, left)) mine.push_back(std::move(c));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < std::min<int>(jobs, static_cast<int>(kLocalSearches)); ++j) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < local.size(); ++i) keep(std::move(local[i]), fmt::format("local {}", i + 1));

  // the best: lowest cost, then lowest index
  for (const auto& c : result.candidates)
    if (c.cost < result.candidates[result.best].cost) result.best = c.index;
  result.stopped_by_budget = problem.stop;
  result.elapsed_s = std::chrono::duration<double>(Clock::now() - problem.begin).count();
  return result;
}

}  // namespace

const PlantOutcome* Candidate::worst() const noexcept {
  const PlantOutcome* w = nullptr;
  for (const auto& o : outcomes)
    if (w == nullptr || o.cost > w->cost) w = &o;
  return w;
}

std::vector<SearchDimension> default_search_space(const sim::Scenario& scenario, const sim::ControllerSpec& controller) {
  const ImpedanceParams& p = controller.params;
  std::vector<SearchDimension> space;
  // the required parameters of the groups the law reads
  for (const auto& f : kImpedanceParameters) {
    if (!f.required || !law_reads(p.law, f.group, p.use_ntd)) continue;
    space.push_back(dimension(scenario, f.key));
  }
  // and the contact threshold, where the law adapts from contact
  if (law_traits(p.law).adaptive && p.adapt_from_contact) space.push_back(dimension(scenario, "contact_threshold"));
  return space;
}

ImpedanceParams apply(const ImpedanceParams& params, const std::vector<SearchDimension>& space,
                      const std::vector<double>& values) {
  ImpedanceParams p = params;
  for (std::size_t i = 0; i < space.size() && i < values.size(); ++i) *field_of(p, space[i].key) = values[i];
  return p;
}

sim::Scenario scenario_on(const sim::Scenario& scenario, const RobustPlant& plant) {
  sim::Scenario s = scenario;
  // the whole contact scaled: its disturbance and its patch with it, so a stiffness change stays
  // what it was relative to the contact
  auto& env = s.plant.environment;
  const double factor = plant.stiffness / env.stiffness;
  env.stiffness = plant.stiffness;
  env.disturbance.delta *= factor;
  env.disturbance.amplitude *= factor;
  env.patch.stiffness *= factor;
  if (sim::plant_traits(s.plant.model).position_loop) s.plant.robot.delay_samples = plant.delay;
  return s;
}

TuneResult tune(const sim::Scenario& scenario, const TuneOptions& options, const ProgressCallback& progress) {
  options.validate();
  Problem problem;
  problem.scenario = &scenario;
  problem.options = options;
  problem.progress = &progress;
  // a plant without plant.robot's position loop keeps its own delay
  const sim::PlantTraits& traits = sim::plant_traits(scenario.plant.model);
  const bool fixed_delay = !traits.position_loop;
  const sim::ControllerSpec* found = options.controller.empty() ? &scenario.controllers.back()
                                                                : scenario.find_controller(options.controller);
  if (found == nullptr)
    throw std::invalid_argument(fmt::format("tune: no controller '{}' in {}", options.controller, scenario.name));
  problem.controller = *found;
  problem.space = search_space(scenario, problem.controller, options);
  // the ranges: stiffness log-spaced, every delay
  const double k = scenario.plant.environment.stiffness;
  const double k_lo = k * options.stiffness_lo_factor;
  const double k_hi = k * options.stiffness_hi_factor;
  const int d = scenario.plant.robot.delay_samples;
  const int d_lo = options.delay_lo >= 0 ? options.delay_lo : std::max(0, d - 1);
  const int d_hi = options.delay_hi >= 0 ? options.delay_hi : d + 1;
  for (int i = 0; i < options.stiffness_points; ++i)
    problem.verdict_stiffness.push_back(k_lo * std::pow(k_hi / k_lo, i / (options.stiffness_points - 1.0)));
  problem.verdict_stiffness.push_back(k);
  for (int j = d_lo; j <= d_hi; ++j) problem.verdict_delays.push_back(j);
  if (std::find(problem.verdict_delays.begin(), problem.verdict_delays.end(), d) == problem.verdict_delays.end())
    problem.verdict_delays.push_back(d);
  // the simulated plants: nominal and the corners of the ranges (the arm keeps its own delay)
  const auto add_plant = [&](const std::string& label, double stiffness, int delay) {
    for (const auto& p : problem.plants)
      if (p.stiffness == stiffness && (fixed_delay || p.delay == delay)) return;
    problem.plants.push_back({label, stiffness, fixed_delay ? d : delay});
  };
  add_plant("nominal", k, d);
  for (const int delay : {d_hi, d_lo}) {
    add_plant(fmt::format("k_e x{:.3g}, delay {}", options.stiffness_lo_factor, delay), k_lo, delay);
    add_plant(fmt::format("k_e x{:.3g}, delay {}", options.stiffness_hi_factor, delay), k_hi, delay);
  }
  for (const auto& p : problem.plants) problem.plant_scenarios.push_back(scenario_on(scenario, p));
  for (const double stiffness : problem.verdict_stiffness) {
    for (const int delay : problem.verdict_delays) {
      LoopPlant loop = sim::loop_plant_at(scenario, stiffness);
      loop.robot_delay_samples = delay;
      problem.verdict_loops.push_back(loop);
    }
  }
  return search(problem, traits.tune_evaluations);
}

TuneResult tune_cells(const std::vector<sim::Scenario>& cells, const TuneOptions& options,
                      const ProgressCallback& progress) {
  options.validate();
  if (cells.empty()) throw std::invalid_argument("tune_cells: the list of cells is empty (give at least one)");
  const sim::Scenario& first = cells.front();
  Problem problem;
  problem.scenario = &first;
  problem.options = options;
  problem.progress = &progress;
  const sim::ControllerSpec* found = options.controller.empty() ? &first.controllers.back()
                                                                : first.find_controller(options.controller);
  if (found == nullptr)
    throw std::invalid_argument(fmt::format("tune: no controller '{}' in {}", options.controller, first.name));
  problem.controller = *found;
  problem.space = search_space(first, problem.controller, options);
  // each cell is a plant of its own: its verdict at its own stiffness and delay, its run as it is
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const sim::Scenario& cell = cells[i];
    problem.plants.push_back(
        {fmt::format("cell {}", i + 1), cell.plant.environment.stiffness, cell.plant.robot.delay_samples});
    problem.plant_scenarios.push_back(cell);
    problem.verdict_stiffness.push_back(cell.plant.environment.stiffness);
    problem.verdict_delays.push_back(cell.plant.robot.delay_samples);
    problem.verdict_loops.push_back(sim::loop_plant(cell));
  }
  return search(problem, sim::plant_traits(first.plant.model).tune_evaluations);
}

}  // namespace grindforce::tune
