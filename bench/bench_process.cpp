// The removal map of a 10 s run at 1 kHz: paper-6.4-grinding's DPAVIC force on Table 4's
// Ø50 mm face, one stroke of 150 mm, on a 0.1 mm grid (2001 x 501 cells); and the whole process
// evaluation of that run as `simulate` does it (0.5 mm map, 0.1 mm profile, the Gaussian filters).
#include <benchmark/benchmark.h>

#include "grindforce/process/process_result.hpp"
#include "grindforce/process/removal.hpp"
#include "grindforce/sim/simulation.hpp"

namespace {

using namespace grindforce;

// the scenario's DPAVIC run, once
const sim::Trace& grinding_trace() {
  static const sim::Trace trace = [] {
    const sim::Scenario s = sim::load_scenario("paper-6.4-grinding");
    sim::Simulation run(s, *s.find_controller("dpavic"));
    sim::Trace t;
    run.run(t);
    return t;
  }();
  return trace;
}

void BM_RemovalMap10sOn01mmGrid(benchmark::State& state) {
  process::ProcessParams p;
  p.passes = 1;
  p.grid = 1e-4;
  const sim::Trace& trace = grinding_trace();
  process::RemovalModel model(p, 0.015, 0.001);
  std::size_t cells = 0;
  for (auto _ : state) {
    model.set_force(trace.f_contact);
    const process::RemovalMap map = model.map();
    cells = map.depth.size();
    benchmark::DoNotOptimize(map.depth.data());
  }
  state.counters["samples"] = static_cast<double>(trace.size());
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["ns_per_cell"] = benchmark::Counter(
      static_cast<double>(cells), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RemovalMap10sOn01mmGrid)->Unit(benchmark::kMillisecond);

void BM_EvaluateProcessPaper64(benchmark::State& state) {
  const sim::Scenario s = sim::load_scenario("paper-6.4-grinding");
  const process::ProcessParams p = *process::read_process_params(s);
  const sim::Trace& trace = grinding_trace();
  for (auto _ : state) {
    const process::ProcessResult r = process::evaluate_process(p, s, trace);
    benchmark::DoNotOptimize(r.waviness.wq);
  }
}
BENCHMARK(BM_EvaluateProcessPaper64)->Unit(benchmark::kMillisecond);

}  // namespace
