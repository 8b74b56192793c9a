// `grindforce identify --trace`, run as a real process: a run-format trace of the identification
// experiment gives a cell.yaml that simulate and stability load; what cannot be identified is
// refused, and nothing is written then.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "grindforce/identify/experiment.hpp"
#include "grindforce/sim/scenario.hpp"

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

}  // namespace
