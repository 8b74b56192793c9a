// the 10 s panda-6.1-flat DPAVIC run on the arm in MuJoCo (real time is 10 s per iteration), and
// what building that run costs
#include <benchmark/benchmark.h>

#include "grindforce/sim/simulation.hpp"

namespace {

using grindforce::sim::Simulation;
using grindforce::sim::Trace;

// one whole run, the arm built once (calibration and start pose are configuration)
void BM_PandaFlat10s(benchmark::State& state) {
  const auto scenario = grindforce::sim::load_scenario("panda-6.1-flat");
  Simulation sim(scenario, *scenario.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  for (auto _ : state) {
    sim.run(trace);
    benchmark::DoNotOptimize(trace.f_contact.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(scenario.duration * static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PandaFlat10s)->Unit(benchmark::kMillisecond);

// what a run costs before its first sample: the model compiled, the start pose by IK and the
// calibration's poses (a `simulate` process does this once, `tune` and `study` once per run)
void BM_PandaFlatSetup(benchmark::State& state) {
  const auto scenario = grindforce::sim::load_scenario("panda-6.1-flat");
  const auto& controller = *scenario.find_controller("dpavic");
  for (auto _ : state) {
    Simulation sim(scenario, controller);
    benchmark::DoNotOptimize(&sim);
  }
}
BENCHMARK(BM_PandaFlatSetup)->Unit(benchmark::kMillisecond);

}  // namespace
