// Benchmarks of whole runs and of writing their traces.
#include <benchmark/benchmark.h>

#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace {

using namespace grindforce::sim;

// the 10 s paper-6.1-flat scenario with DPAVIC on the 1-D plant, 10^4 samples kept in memory
void BM_Simulate10s(benchmark::State& state) {
  const Scenario scenario = load_scenario("paper-6.1-flat");
  Simulation sim(scenario, *scenario.find_controller("dpavic"));
  Trace trace;
  for (auto _ : state) {
    sim.run(trace);
    benchmark::DoNotOptimize(trace.f_contact.data());
  }
  state.counters["samples"] = static_cast<double>(trace.size());
}
BENCHMARK(BM_Simulate10s)->Unit(benchmark::kMicrosecond);

// formatting a trace as CSV; the rate counter is rows per second
void BM_WriteTraceCsv(benchmark::State& state) {
  const Scenario scenario = load_scenario("paper-6.1-flat");
  Simulation sim(scenario, *scenario.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  std::string out;
  for (auto _ : state) {
    out.clear();
    append_trace_csv(trace, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(trace.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_WriteTraceCsv)->Unit(benchmark::kMillisecond);

// the same, written to a file through OutputBatch (staged, fsync'd, renamed)
void BM_WriteTraceCsvFile(benchmark::State& state) {
  const Scenario scenario = load_scenario("paper-6.1-flat");
  Simulation sim(scenario, *scenario.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  const auto path = std::filesystem::temp_directory_path() / "grindforce_bench_trace.csv";
  for (auto _ : state) {
    std::string out;
    append_trace_csv(trace, out);
    grindforce::io::OutputBatch batch;
    batch.add(path, out);
    batch.commit();
  }
  std::filesystem::remove(path);
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(trace.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_WriteTraceCsvFile)->Unit(benchmark::kMillisecond);

}  // namespace
