// What `grindforce plot RUN_DIR` makes of a `run`'s directory: the trace's summary against the band,
// the supervisor's changes, the four figures and report.html
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "grindforce/report/figures.hpp"
#include "grindforce/report/run_report.hpp"
#include "grindforce/runtime/run_stats.hpp"
#include "support/test_support.hpp"

namespace grindforce::report {
namespace {

namespace fs = std::filesystem;

// a run of 1000 cycles at 1 kHz: 0 N for 0.1 s, then 5.1 N (in the 0.2 N band around 5 N) with
// every 10th cycle at 5.5 N (out of it), a sensor_timeout hold at cycle 800 and a retract at 850
void write_run(const fs::path& dir) {
  std::string trace =
      "cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,x_measured,dx,gamma,period_ns,"
      "latency_ns,state,fault\n";
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 1e-3;
    const double f = k < 100 ? 0.0 : k % 10 == 0 ? 5.5 : 5.1;
    const char* state = k < 800 ? "active" : k < 850 ? "hold" : "retract";
    const char* fault = k < 800 ? "none" : "sensor_timeout";
    trace += std::to_string(k) + "," + std::to_string(t) + ",5,5," + std::to_string(f) + ",," +
             "-0.002,-0.001,-0.0011,0.001,0," + (k == 0 ? "0" : "1000000") + ",950000," + state + "," + fault + "\n";
  }
  test::write_bytes(dir / "trace.csv", trace);
  runtime::RunStats s;
  s.cycles = 1000;
  s.fault = FaultCause::sensor_timeout;
  s.fault_cycle = 800;
  s.final_state = SafetyState::retract;
  test::write_bytes(dir / "stats.json", runtime::stats_json(s));
}

// the summary counts the active cycles after the band's first entry: 9 in 10 within it, the worst
// 0.5 N off; the two changes of state with their cause
TEST(RunReport, SummaryOfTheForceAndTheSupervisor) {
  test::TempDir dir("gf-run-report-");
  write_run(dir.path());
  EXPECT_TRUE(is_run_directory(dir.path()));
  const RunTraceSummary s = summarize_run_trace(dir.path() / "trace.csv", 0.2);
  EXPECT_EQ(s.cycles, 1000u);
  EXPECT_NEAR(s.first_in_band, 0.101, 1e-9);
  // active cycles 101..799: 699, of which those with k % 10 == 0 (110..790: 69) are out of the band
  EXPECT_NEAR(s.in_band_fraction, 630.0 / 699.0, 1e-12);
  EXPECT_NEAR(s.max_error_after_band, 0.5, 1e-9);
  EXPECT_TRUE(s.has_measured_position);
  EXPECT_FALSE(s.has_contact_force);
  ASSERT_EQ(s.state_changes.size(), 2u);
  EXPECT_EQ(s.state_changes[0].cycle, 800u);
  EXPECT_EQ(s.state_changes[0].state, "hold");
  EXPECT_EQ(s.state_changes[0].fault, "sensor_timeout");
  EXPECT_EQ(s.state_changes[1].state, "retract");
}

// a simulation's directory is not a run's; a trace that is not a run's is refused naming its row
TEST(RunReport, OtherDirectoriesAndBrokenTracesAreNotRuns) {
  test::TempDir dir("gf-run-report-");
  test::write_bytes(dir.path() / "trace.csv", "t,f_desired\n0,5\n");
  test::write_bytes(dir.path() / "stats.json", "{}\n");
  EXPECT_FALSE(is_run_directory(dir.path()));
  test::write_bytes(dir.path() / "trace.csv",
                    "cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma,period_ns,"
                    "latency_ns,state,fault\n0,0,5,5,0,,0,0,0,0,0,-1,active,none\n1,0.001,5\n");
  try {
    summarize_run_trace(dir.path() / "trace.csv");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(test::has_all(e.what(), {"trace.csv", "row 3"})) << e.what();
  }
}

// the figures and the report: four figures as PNG and SVG, report.html with them inline, the fault
// and the statistics
TEST(RunReport, FiguresAndReportOfARun) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  test::TempDir dir("gf-run-report-");
  write_run(dir.path());
  const auto files = plot_run(dir.path());
  EXPECT_EQ(files.size(), 9u);
  for (const char* stem : {"run-force", "run-position", "run-state", "run-timing"})
    for (const char* ext : {".png", ".svg"}) EXPECT_GT(fs::file_size(dir.path() / (std::string(stem) + ext)), 1000u);
  const std::string html = test::read_text(dir.path() / "report.html");
  EXPECT_TRUE(
      test::has_all(html, {"sensor_timeout", "hold", "90.13 %", "data:image/png;base64,", "&quot;received&quot;"}))
      << html.substr(0, 600);
}

}  // namespace
}  // namespace grindforce::report
