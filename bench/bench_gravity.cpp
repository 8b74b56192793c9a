// Benchmarks of the per-sample gravity and zero-drift compensation.
#include <benchmark/benchmark.h>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"

namespace {

// one compensation of a raw wrench at a changing orientation (the paper's tool)
void BM_GravityCompensate(benchmark::State& state) {
  grindforce::GravityCompensator comp;
  comp.configure(grindforce::GravityParams::paper());
  // orientations and raw wrenches made beforehand, so the loop times the compensation alone
  const auto orientations = grindforce::suggest_poses(64, 60.0);
  grindforce::RandomEngine rng(1);
  const auto poses = grindforce::synthesize_poses(grindforce::GravityParams::paper(), orientations, 0.05, 0.002, rng);
  grindforce::Wrench out;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& pose = poses[k++ & 63];
    benchmark::DoNotOptimize(comp.compensate(pose.orientation, pose.wrench, out));
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_GravityCompensate);

// the identification from ten poses, as a calibration would run it
void BM_GravityIdentify(benchmark::State& state) {
  const auto orientations = grindforce::suggest_poses(10, 60.0);
  grindforce::RandomEngine rng(1);
  const auto poses = grindforce::synthesize_poses(grindforce::GravityParams::paper(), orientations, 0.05, 0.002, rng);
  for (auto _ : state) benchmark::DoNotOptimize(grindforce::identify_gravity(poses));
}
BENCHMARK(BM_GravityIdentify)->Unit(benchmark::kMicrosecond);

}  // namespace
