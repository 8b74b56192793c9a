// `grindforce identify`, run as a real process: `--trace` on a run-format trace of the
// identification experiment gives a cell.yaml that simulate and stability load, and what cannot be
// identified is refused, nothing written then; `identify CONFIG` runs the experiment through the
// runtime against `sim-server` on loopback, within its travel and force limits, and its cell.yaml
// goes on through `tune` and `run --set-file`.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "grindforce/identify/experiment.hpp"
#include "grindforce/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace grindforce;

// what one run gave back
struct Result {
  int code{-1};
  std::string out, err;
};

// the whole text of a file ("" when it does not exist)
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// the experiment on a scenario's plant as `run` writes its trace.csv, with the phase column at the end
std::string run_trace(const sim::Scenario& s) {
  const identify::IdentificationData d = identify::simulate_experiment(s, identify::ExperimentParams{});
  std::string out =
      "cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,x_measured,dx,gamma,period_ns,"
      "latency_ns,state,fault,phase\n";
  for (std::size_t k = 0; k < d.size(); ++k)
    out += fmt::format("{},{:.17g},0,0,{:.17g},,{:.17g},{:.17g},{:.17g},0,0,1000000,50000,active,,{}\n", k, d.t[k],
                       d.f_measured[k], d.x_command[0], d.x_command[k], d.x_measured[k],
                       identify::phase_name(d.phase[k]));
  return out;
}

using grindforce::test::free_port;

// a cell config on paper-6.1-flat's plant (x_start -2.371 mm: the gap) on four fresh ports, with a short
// experiment (0.3 s at rest, 1 s free, 1.5 s in contact) and `identify_extra` lines in its identify: section;
// the test process has no real-time priority, so a loaded machine's stall of tens of ms gets room: a deadline
// budget no run here can spend, 100 ms of sensor and 200 ms of robot silence
std::string cell_config(const std::string& identify_extra = "", double duration = 3.0) {
  std::vector<int> ports;
  while (ports.size() < 4) {
    const int p = free_port();
    if (std::find(ports.begin(), ports.end(), p) == ports.end()) ports.push_back(p);
  }
  const auto at = [&](std::size_t i) { return fmt::format("127.0.0.1:{}", ports[i]); };
  return fmt::format(
      "scenario: paper-6.1-flat\n"
      "control:\n  law: dpavic\n  m: 1.0\n  b: 5.0\n  sigma: 0.003\n  kp: 0.4\n  kd: 0.1\n  ki: 0.001\n  r: 100.0\n"
      "  h: 0.01\n  adapt_from_contact: true\n  contact_threshold: 0.1\n  x_start: -0.002371\n"
      "  force: {{desired: 5.0}}\n"
      "duration: {}\noutput: run\nstartup_timeout: 20\n"
      "sensor:\n  protocol: grindforce\n  local: {}\n  remote: {}\n"
      "robot:\n  protocol: grindforce\n  local: {}\n  remote: {}\n"
      "realtime:\n  enabled: true\n  require: false\n"
      "sim_server:\n  idle_timeout: 0.5\n  max_duration: 60\n"
      "safety:\n  displacement_rate_limit: 0.5\n  command_rate_limit: 0.5\n"
      "  deadline_miss_budget: 1000000\n  sensor_timeout_ms: 100\n  robot_timeout_ms: 200\n"
      "identify:\n  rest_time: 0.3\n  free_time: 1.0\n  contact_time: 1.5\n{}",
      duration, at(0), at(1), at(2), at(3), identify_extra);
}

// a trace.csv's column `name`, row by row (NaN for an empty field)
std::vector<double> column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto at = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string field;
    for (std::size_t i = 0; i <= at && std::getline(row, field, ','); ++i) {
    }
    out.push_back(field.empty() ? std::nan("") : std::strtod(field.c_str(), nullptr));
  }
  return out;
}

// each test in a fresh directory; `grindforce ARGS` runs there
class IdentifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("grindforce-identify-") + info->name() + "-" +
                                        std::to_string(std::hash<std::string>{}(fs::current_path().string())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path at(const std::string& name) const { return dir_ / name; }

  // `sim-server CONFIG` in the background, then `grindforce ARGS` against it; the exit code of ARGS,
  // its output in cmd.txt and the server's in server.txt
  int against_server(const std::string& config, const std::string& args) const {
    const char* exe = std::getenv("GRINDFORCE_EXE");
    EXPECT_NE(exe, nullptr) << "GRINDFORCE_EXE is not set (ctest sets it)";
    const std::string e = std::string("'") + (exe ? exe : "false") + "'";
    const std::string cmd = "cd '" + dir_.string() + "' && (" + e + " sim-server " + config +
                            " >server.txt 2>&1 & s=$!; " + e + " " + args + " >cmd.txt 2>&1 </dev/null; r=$?; wait $s; " +
                            "exit $r)";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(at(name), std::ios::binary) << text;
  }

  Result grindforce(const std::string& args) const {
    const char* exe = std::getenv("GRINDFORCE_EXE");
    EXPECT_NE(exe, nullptr) << "GRINDFORCE_EXE is not set (ctest sets it)";
    const std::string cmd = "cd '" + dir_.string() + "' && '" + (exe ? exe : "false") + "' " + args +
                            " >.stdout 2>.stderr </dev/null";
    const int status = std::system(cmd.c_str());
    Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(at(".stdout")), slurp(at(".stderr"))};
    fs::remove(at(".stdout"));
    fs::remove(at(".stderr"));
    return r;
  }

 private:
  fs::path dir_;
};

TEST_F(IdentifyCli, TraceGivesACellThatSimulateAndStabilityLoad) {
  write("trace.csv", run_trace(sim::load_scenario("paper-6.1-flat")));
  const Result r = grindforce("identify --trace trace.csv --out cell");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("contact stiffness"), std::string::npos) << r.out;
  for (const char* file : {"cell/cell.yaml", "cell/identify.json", "cell/identify.md"})
    EXPECT_TRUE(fs::is_regular_file(at(file))) << file;
  // the identified cell: the paper's 298.15 N/m within 10 %, its stiffness interval in the scenario
  const sim::Scenario cell = sim::load_scenario(at("cell/cell.yaml").string());
  EXPECT_NEAR(cell.plant.environment.stiffness, 298.15, 29.8);
  EXPECT_EQ(cell.plant.robot.delay_samples, 1);
  EXPECT_EQ(cell.sensor.delay_samples, 1);
  ASSERT_TRUE(cell.identified.has_value());
  EXPECT_LE(cell.identified->stiffness_lo, cell.plant.environment.stiffness);
  EXPECT_GE(cell.identified->stiffness_hi, cell.plant.environment.stiffness);
  EXPECT_NE(slurp(at("cell/identify.json")).find("\"contact_stiffness\": {\"value\""), std::string::npos);
  // the commands that take a scenario load it as it is
  EXPECT_EQ(grindforce("simulate cell/cell.yaml --out sim").code, 0);
  EXPECT_EQ(grindforce("stability cell/cell.yaml").code, 0);
}

TEST_F(IdentifyCli, RefusesATraceNeverInContact) {
  // the surface 50 mm away, beyond the experiment's 25 mm of travel: the experiment retracts without contact
  write("trace.csv", run_trace(sim::load_scenario("paper-6.1-flat", {{"plant.gap", "0.05"}})));
  const Result r = grindforce("identify --trace trace.csv --out cell");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("never in contact"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(at("cell/cell.yaml")));
}

TEST_F(IdentifyCli, RefusesATraceWithoutX_measured) {
  write("trace.csv", "cycle,t,f_measured,x_command\n0,0,0,0\n1,0.001,0,0\n");
  const Result r = grindforce("identify --trace trace.csv --out cell");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no column 'x_measured'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(at("cell/cell.yaml")));
}

TEST_F(IdentifyCli, RefusesATraceThatDroppedSamples) {
  std::string trace = run_trace(sim::load_scenario("paper-6.1-flat"));
  // one row removed from the middle: the time axis jumps by two periods
  const auto row = trace.find("\n3000,");
  trace.erase(row, trace.find('\n', row + 1) - row);
  write("trace.csv", trace);
  const Result r = grindforce("identify --trace trace.csv --out cell");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("misses samples"), std::string::npos) << r.err;
}

// the whole workflow on loopback: identify paper-6.1-flat's plant through the runtime, tune DPAVIC on
// the identified cell, run the tuned set on the true plant; the identified values
// within the targets, the tuned run without a fault and at 5 N; the tuned.yaml with a key
// the config does not have is refused, naming it
TEST_F(IdentifyCli, IdentifyTuneRunOnLoopback) {
  write("cell.yaml", cell_config());
  ASSERT_EQ(against_server("cell.yaml", "identify cell.yaml --out id"), 0)
      << slurp(at("cmd.txt")) << slurp(at("server.txt"));
  const sim::Scenario cell = sim::load_scenario(at("id/cell.yaml").string());
  EXPECT_NEAR(cell.plant.robot.natural_frequency_hz, 196.46, 0.05 * 196.46);
  EXPECT_NEAR(cell.plant.robot.damping_ratio, 0.524, 0.05 * 0.524);
  EXPECT_EQ(cell.plant.robot.delay_samples, 1);
  EXPECT_EQ(cell.sensor.delay_samples, 1);
  EXPECT_NEAR(cell.plant.environment.stiffness, 298.15, 29.8);
  EXPECT_NEAR(cell.plant.gap, 0.002371, 1e-4);
  EXPECT_TRUE(fs::is_regular_file(at("id/identify-trace.csv")));
  // the search on the identified twin (its default 1500 candidates, at most 30 s), within the run's rate limit
  const Result tune = grindforce(
      "tune id/cell.yaml --controller dpavic --budget 30 --displacement-rate-limit 0.5 --out tune");
  ASSERT_EQ(tune.code, 0) << tune.out << tune.err;
  ASSERT_TRUE(fs::is_regular_file(at("tune/tuned.yaml")));
  // the tuned set on the true plant
  ASSERT_EQ(against_server("cell.yaml", "run cell.yaml --set-file tune/tuned.yaml"), 0)
      << slurp(at("cmd.txt")) << slurp(at("server.txt"));
  EXPECT_NE(slurp(at("cmd.txt")).find("fault none"), std::string::npos) << slurp(at("cmd.txt"));
  const std::vector<double> f = column(slurp(at("run/trace.csv")), "f_contact");
  ASSERT_GT(f.size(), 2500u);
  double mean = 0.0;
  for (std::size_t k = f.size() - 500; k < f.size(); ++k) mean += f[k] / 500.0;
  EXPECT_NEAR(mean, 5.0, 0.3);
  // a key the cell's config has no place for: refused before anything moves, named
  write("bad.yaml", slurp(at("tune/tuned.yaml")) + "controllers.dpavic.bogus: 1\n");
  const Result bad = grindforce("run cell.yaml --set-file bad.yaml");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("key 'control.bogus'"), std::string::npos) << bad.err;
}

// identify.travel_limit 2 mm, short of the 2.371 mm gap: the approach stops at the limit, the
// experiment retracts to the start and says "no contact"; exit 2, nothing fitted; no command went
// further than the limit
TEST_F(IdentifyCli, TravelLimitShorterThanTheGapEndsInNoContact) {
  write("cell.yaml", cell_config("  travel_limit: 0.002\n"));
  EXPECT_EQ(against_server("cell.yaml", "identify cell.yaml --out id"), 2) << slurp(at("cmd.txt"));
  const std::string out = slurp(at("cmd.txt"));
  EXPECT_NE(out.find("no contact within the travel limit: retracted; nothing was fitted"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(at("id/cell.yaml")));
  const std::string trace = slurp(at("id/identify-trace.csv"));
  const std::vector<double> x = column(trace, "x_command"), f = column(trace, "f_contact");
  ASSERT_GT(x.size(), 1000u);
  EXPECT_LE(*std::max_element(x.begin(), x.end()), -0.002371 + 0.002 + 1e-9);
  EXPECT_NEAR(x.back(), -0.002371, 1e-6);
  EXPECT_EQ(*std::max_element(f.begin(), f.end()), 0.0);
}

// identify.force_limit 1.1 N over a 1 N press: the press's excitation goes above it, the experiment
// (or the supervisor) retracts out of contact; exit 2, nothing fitted
TEST_F(IdentifyCli, ForceAboveTheLimitDuringIdentificationRetracts) {
  write("cell.yaml", cell_config("  contact_force: 1.0\n  force_limit: 1.1\n"));
  EXPECT_EQ(against_server("cell.yaml", "identify cell.yaml --out id"), 2) << slurp(at("cmd.txt"));
  const std::string out = slurp(at("cmd.txt"));
  EXPECT_NE(out.find("retracted"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing was fitted"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(at("id/cell.yaml")));
  const std::string trace = slurp(at("id/identify-trace.csv"));
  const std::vector<double> x = column(trace, "x_command"), f = column(trace, "f_contact");
  ASSERT_GT(x.size(), 1000u);
  // it pressed above 1.1 N at some point, then ended behind the surface, out of contact
  EXPECT_GT(*std::max_element(f.begin(), f.end()), 1.0);
  EXPECT_LT(x.back(), 0.0);
  EXPECT_EQ(f.back(), 0.0);
}

// the sensor falls silent mid-experiment (the sim-server stops 1 s after its start, before the
// contact): the supervisor latches sensor_timeout, holds, then commands its retract; exit 2,
// nothing fitted
TEST_F(IdentifyCli, SensorThatStopsDuringIdentificationRetracts) {
  std::string config = cell_config();
  config.replace(config.find("max_duration: 60"), 16, "max_duration: 1");
  write("cell.yaml", config);
  EXPECT_EQ(against_server("cell.yaml", "identify cell.yaml --out id"), 2) << slurp(at("cmd.txt"));
  const std::string out = slurp(at("cmd.txt"));
  EXPECT_NE(out.find("latched sensor_timeout"), std::string::npos) << out;
  EXPECT_NE(out.find("retracted; nothing was fitted"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(at("id/cell.yaml")));
  const std::vector<double> x = column(slurp(at("id/identify-trace.csv")), "x_command");
  ASSERT_FALSE(x.empty());
  EXPECT_LT(x.back(), -0.002371 - 0.005);
}

}  // namespace
