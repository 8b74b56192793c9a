// Benchmarks of the per-sample control code.
#include <benchmark/benchmark.h>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/core/tracking_differentiator.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/stability_report.hpp"

#include <array>

namespace {

using grindforce::ImpedanceController;
using grindforce::ImpedanceParams;

// one DPAVIC step with the NTD (the paper's Section 6.1 set) on a noisy measurement
void BM_DpavicStep(benchmark::State& state) {
  ImpedanceController c;
  c.configure(ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01));
  // measurements drawn beforehand, so the loop times the step alone
  grindforce::RandomEngine rng(1);
  grindforce::NormalDistribution noise(5.0, 0.05);
  std::array<double, 1024> fm{};
  for (auto& f : fm) f = noise(rng);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(5.0, fm[k++ & 1023]));
    benchmark::DoNotOptimize(c.command_offset());
  }
}
BENCHMARK(BM_DpavicStep);

// one CIC step, for comparison
void BM_CicStep(benchmark::State& state) {
  ImpedanceController c;
  c.configure(ImpedanceParams::cic(1, 10, 0));
  double fm = 4.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(5.0, fm));
    fm = fm > 6.0 ? 4.0 : fm + 1e-4;
  }
}
BENCHMARK(BM_CicStep);

// one sample of the tracking differentiator
void BM_TrackingDifferentiatorUpdate(benchmark::State& state) {
  grindforce::TrackingDifferentiator ntd;
  ntd.configure({100.0, 0.01, 0.001});
  double v = 5.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ntd.update(v));
    v = -v;
  }
}
BENCHMARK(BM_TrackingDifferentiatorUpdate);

// the exact stability verdict on the paper-6.1-flat plant (second-order robot, delays, sensor
// filter; 12 states), as a tuning loop would call it
void BM_StabilityVerdict(benchmark::State& state) {
  const auto scenario = grindforce::sim::load_scenario("paper-6.1-flat");
  const grindforce::LoopPlant m = grindforce::sim::loop_plant(scenario);
  const auto& p = scenario.find_controller("dpavic")->params;
  for (auto _ : state) benchmark::DoNotOptimize(grindforce::analyze_stability(p, m));
}
BENCHMARK(BM_StabilityVerdict)->Unit(benchmark::kMicrosecond);

}  // namespace
