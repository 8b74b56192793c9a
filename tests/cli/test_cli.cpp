// the grindforce command line, run as a real process: help, simulate, compare, and every kind of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grindforce/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

// the exact header lines of trace.csv and compare.csv
constexpr std::string_view kTraceHeader = "t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma";
constexpr std::string_view kCompareHeader =
    "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,paper_overshoot_pct,paper_error_N";

using grindforce::test::cells_of;
using grindforce::test::count_of;
using grindforce::test::flat_text;
using grindforce::test::has_all;
using grindforce::test::line_of;
using grindforce::test::lines_of;
using grindforce::test::Outcome;
using grindforce::test::quote;
using grindforce::test::read_bytes;
using grindforce::test::replaced;
using grindforce::test::run_grindforce;
using grindforce::test::TempDir;
using grindforce::test::write_bytes;

// a directory is absent, or present and empty
::testing::AssertionResult absent_or_empty(const fs::path& dir) {
  if (!fs::exists(dir)) return ::testing::AssertionSuccess();
  std::string names;
  for (const auto& e : fs::directory_iterator(dir)) names.append(" ").append(e.path().filename().string());
  if (names.empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << dir << " holds:" << names;
}

// a fresh working directory per test under the system temp directory, removed afterwards
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(work()); }

  // the working directory the binary runs in
  fs::path work() const { return dir_.path() / "work"; }
  // a path inside the working directory
  fs::path at(std::string_view name) const { return work() / name; }

  // runs `grindforce ARGS` in the working directory; stdout and stderr go to files outside it
  Outcome run(const std::vector<std::string>& args) const {
    std::string words;
    for (const auto& a : args) words.append(words.empty() ? "" : " ").append(quote(a));
    return run_grindforce(work(), dir_.path(), words);
  }

 private:
  TempDir dir_{"grindforce-cli-"};
};

// one suite name per area, all with the same fresh directory
using CliHelp = CliTest;
using CliSimulate = CliTest;
using CliCompare = CliTest;
using CliErrors = CliTest;
using CliStability = CliTest;
using CliTune = CliTest;

// the app's help names both subcommands
TEST_F(CliHelp, AppHelpPrintsUsage) {
  const Outcome r = run({"--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"Usage:", "simulate", "compare", "--help"}));
}

// the app's help lists every subcommand (all register when none is named), and each one's help
// runs when it is named (it then registers alone: under its own name, or its arguments are refused)
TEST_F(CliHelp, EverySubcommandIsListedAndHasItsHelp) {
  const std::vector<std::string> names{"simulate", "compare", "stability",  "plot",        "calibrate", "tune",
                                       "identify", "run",     "sim-server", "fault-proxy", "study",     "params"};
  const Outcome app = run({"--help"});
  EXPECT_EQ(app.code, 0) << app.err;
  for (const auto& name : names) {
    EXPECT_NE(app.out.find("  " + name + " "), std::string::npos) << name << " is not in the app's help";
    const Outcome help = run({name, "--help"});
    EXPECT_EQ(help.code, 0) << name << ": " << help.err;
    EXPECT_NE(help.out.find(" " + name + " [OPTIONS]"), std::string::npos) << help.out;
  }
}

// simulate's help names its positional and options
TEST_F(CliHelp, SimulateHelpPrintsUsage) {
  const Outcome r = run({"simulate", "--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"Usage:", "simulate", "scenario", "--controller", "--out", "--set", "trace.csv"}));
}

// compare's help names its positionals and options
TEST_F(CliHelp, CompareHelpPrintsUsage) {
  const Outcome r = run({"compare", "--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"Usage:", "compare", "scenarios", "--out", "--set"}));
}

// no subcommand, or an unknown one, is an error
TEST_F(CliHelp, MissingOrUnknownSubcommandFails) {
  const Outcome none = run({});
  EXPECT_NE(none.code, 0);
  EXPECT_FALSE(none.err.empty());
  const Outcome unknown = run({"grind"});
  EXPECT_NE(unknown.code, 0);
  EXPECT_FALSE(unknown.err.empty());
  EXPECT_TRUE(absent_or_empty(work()));
}

// simulate writes the full trace and the metrics
TEST_F(CliSimulate, WritesTraceAndMetrics) {
  const fs::path out = at("run");
  const Outcome r = run({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"paper-6.1-flat / dpavic", "10000 samples", "trace.csv", "metrics.json"}));

  const auto lines = lines_of(read_bytes(out / "trace.csv"));
  ASSERT_EQ(lines.size(), 10001u);
  EXPECT_EQ(lines.front(), kTraceHeader);
  EXPECT_EQ(cells_of(lines[1]).size(), 9u);
  EXPECT_EQ(cells_of(lines[1])[0], "0");
  EXPECT_EQ(cells_of(lines.back()).size(), 9u);
  EXPECT_DOUBLE_EQ(std::stod(cells_of(lines.back())[0]), 9.999);
  EXPECT_EQ(cells_of(lines.back())[1], "5");

  const std::string json = read_bytes(out / "metrics.json");
  EXPECT_TRUE(has_all(json, {"\"scenario\": \"paper-6.1-flat\"", "\"controller\": \"dpavic\"", "\"overshoot_pct\":",
                             "\"settling_time_s\":", "\"max_abs_error_N\":", "\"rms_error_N\":", "\"steps\":"}));
  EXPECT_EQ(json.find("nan"), std::string::npos);

  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{".grindforce-files", "metrics.json", "trace.csv"}));
}

// the same run twice gives byte-identical files
TEST_F(CliSimulate, SameRunTwiceIsByteIdentical) {
  const Outcome a = run({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", at("a").string()});
  const Outcome b = run({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", at("b").string()});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string trace = read_bytes(at("a") / "trace.csv");
  EXPECT_GT(trace.size(), 100000u);
  EXPECT_TRUE(trace == read_bytes(at("b") / "trace.csv"));
  EXPECT_EQ(read_bytes(at("a") / "metrics.json"), read_bytes(at("b") / "metrics.json"));
}

// a --set reaches the run: another seed gives another noisy measurement, same shape
TEST_F(CliSimulate, SetChangesTheRun) {
  const Outcome a = run({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", at("a").string()});
  const Outcome b = run(
      {"simulate", "paper-6.1-flat", "--controller", "dpavic", "--set", "seed=7", "--out", at("b").string()});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto la = lines_of(read_bytes(at("a") / "trace.csv"));
  const auto lb = lines_of(read_bytes(at("b") / "trace.csv"));
  ASSERT_EQ(la.size(), lb.size());
  EXPECT_EQ(la.front(), lb.front());
  std::size_t differing = 0;
  for (std::size_t i = 1; i < la.size(); ++i)
    if (cells_of(la[i])[3] != cells_of(lb[i])[3]) ++differing;
  EXPECT_GT(differing, la.size() / 2);
}

// without --controller the scenario's last controller runs, and a file gives what its built-in gives
TEST_F(CliSimulate, DefaultControllerAndScenarioFromFile) {
  const fs::path file = at("flat.yaml");
  write_bytes(file, flat_text());
  const Outcome a = run({"simulate", "paper-6.1-flat", "--out", at("a").string()});
  const Outcome b = run({"simulate", file.string(), "--out", at("b").string()});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_TRUE(has_all(read_bytes(at("a") / "metrics.json"), {"\"controller\": \"dpavic\""}));
  EXPECT_TRUE(read_bytes(at("a") / "trace.csv") == read_bytes(at("b") / "trace.csv"));
}

// compare writes compare.csv and compare.md and prints one table per scenario
TEST_F(CliCompare, WritesCsvAndMarkdown) {
  const fs::path out = at("cmp");
  const Outcome r = run({"compare", "paper-2-ntd", "paper-6.2-slope", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;

  const auto lines = lines_of(read_bytes(out / "compare.csv"));
  ASSERT_EQ(lines.size(), 1u + 4u + 3u);
  EXPECT_EQ(lines[0], kCompareHeader);
  const std::vector<std::pair<std::string, std::string>> expected{
      {"paper-2-ntd", "cic"},        {"paper-2-ntd", "cic@2s"},  {"paper-2-ntd", "cic_ntd"},
      {"paper-2-ntd", "cic_ntd@2s"}, {"paper-6.2-slope", "cic"}, {"paper-6.2-slope", "avic"},
      {"paper-6.2-slope", "dpavic"}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(lines[i + 1]);
    const auto cells = cells_of(lines[i + 1]);
    ASSERT_EQ(cells.size(), 8u);
    EXPECT_EQ(cells[0], expected[i].first);
    EXPECT_EQ(cells[1], expected[i].second);
    EXPECT_FALSE(cells[2].empty());
    EXPECT_FALSE(cells[5].empty());
  }
  EXPECT_EQ(cells_of(lines[1])[6], "18.57");
  EXPECT_EQ(cells_of(lines[1])[7], "");
  EXPECT_EQ(cells_of(lines[7])[6], "1.02");
  EXPECT_EQ(cells_of(lines[7])[7], "0.2");

  const std::string md = read_bytes(out / "compare.md");
  EXPECT_TRUE(has_all(md, {"## paper-2-ntd", "## paper-6.2-slope", "| cic_ntd@2s |", "| dpavic |"}));
  EXPECT_EQ(count_of(r.out, "| controller |"), 2u);
  EXPECT_TRUE(has_all(r.out, {"## paper-2-ntd", "## paper-6.2-slope", "| cic@2s |", "| avic |", "compare.csv"}));
  EXPECT_LT(r.out.find("## paper-2-ntd"), r.out.find("## paper-6.2-slope"));
}

// one bad scenario among good ones stops compare before any output
TEST_F(CliCompare, BadScenarioAmongGoodOnesWritesNothing) {
  const fs::path bad = at("bad.yaml");
  write_bytes(bad, replaced(flat_text(), "    stiffness: 298.15\n", "    stiffness: -5\n"));
  const fs::path out = at("cmp");
  const Outcome r = run({"compare", "paper-2-ntd", bad.string(), "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {bad.string(), "plant.environment.stiffness", "out of range"}));
  EXPECT_TRUE(absent_or_empty(out));
  EXPECT_EQ(r.out.find("## paper-2-ntd"), std::string::npos);
}

// the same scenario twice would share its output folders: refused before anything is written
TEST_F(CliCompare, SameScenarioTwiceIsRefused) {
  const fs::path out = at("dup");
  const Outcome r = run({"compare", "paper-2-ntd", "paper-2-ntd", "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"paper-2-ntd", "both scenarios are named"}));
  EXPECT_TRUE(absent_or_empty(out));
}

// every kind of bad input fails, names the file, the key and the problem, and writes nothing
TEST_F(CliErrors, BadScenarioFailsWithoutOutput) {
  struct Case {
    std::string what;
    std::optional<std::string> yaml;  // the file's text; none for a file that is not there
    std::vector<std::string> extra;
    std::vector<std::string> parts;
  };
  const std::string syntax = replaced(flat_text(), "duration: 10.0\n", "duration: 10.0: 3\n");
  std::string syntax_line = ":";
  syntax_line += std::to_string(line_of(syntax, "duration: 10.0: 3"));
  syntax_line += ": YAML syntax error";
  const std::vector<Case> cases{
      {"unreadable file", std::nullopt, {}, {"cannot read"}},
      {"syntax error", syntax, {}, {syntax_line}},
      {"missing key", replaced(flat_text(), "duration: 10.0\n", ""), {}, {"'duration'", "missing"}},
      {"wrong type",
       replaced(flat_text(), "duration: 10.0\n", "duration: ten\n"),
       {},
       {"'duration'", "expected a number, got 'ten'"}},
      {"out of range",
       replaced(flat_text(), "    stiffness: 298.15\n", "    stiffness: -5\n"),
       {},
       {"plant.environment.stiffness", "-5", "out of range"}},
      {"non-finite",
       replaced(flat_text(), "    stiffness: 298.15\n", "    stiffness: .nan\n"),
       {},
       {"plant.environment.stiffness", "nan", "out of range"}},
      {"unknown key",
       replaced(flat_text(), "    kp: 0.4\n", "    kp: 0.4\n    integral_limt: 5\n"),
       {},
       {"'controllers.dpavic.integral_limt'", "unknown key"}},
      {"--set to no such key",
       flat_text(),
       {"--set", "plant.environment.stifness=3"},
       {"plant.environment.stifness", "no such key"}},
      {"--set with a bad value",
       flat_text(),
       {"--set", "controllers.dpavic.sigma=high"},
       {"controllers.dpavic.sigma", "expected a number"}},
      {"unknown --controller", flat_text(), {"--controller", "pid"}, {"'pid'", "no controller", "dpavic"}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.what);
    const fs::path file = at("scenario-" + std::to_string(i) + ".yaml");
    if (c.yaml) write_bytes(file, *c.yaml);
    const fs::path out = at("out-" + std::to_string(i));
    std::vector<std::string> args{"simulate", file.string(), "--out", out.string()};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const Outcome r = run(args);
    EXPECT_NE(r.code, 0);
    EXPECT_TRUE(has_all(r.err, {"error", file.string()}));
    for (const auto& part : c.parts) EXPECT_TRUE(has_all(r.err, {part}));
    EXPECT_TRUE(absent_or_empty(out));
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  }
}

// a failing run leaves an existing, empty --out directory empty
TEST_F(CliErrors, ExistingOutDirectoryStaysEmpty) {
  const fs::path out = at("out");
  fs::create_directories(out);
  const Outcome r = run({"simulate", "paper-6.1-flat", "--set", "controllers.dpavic.sigma=1.5", "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"paper-6.1-flat", "controllers.dpavic.sigma", "out of range"}));
  ASSERT_TRUE(fs::is_directory(out));
  EXPECT_TRUE(absent_or_empty(out));
}

// a --set without '=' is refused before anything runs
TEST_F(CliErrors, MalformedSetIsRefused) {
  const Outcome r = run({"compare", "paper-2-ntd", "--set", "seed", "--out", at("cmp").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"--set seed", "KEY=VALUE"}));
  EXPECT_TRUE(absent_or_empty(at("cmp")));
}

// an unknown built-in name is read as a path and named as one
TEST_F(CliErrors, UnknownBuiltinIsNamed) {
  const Outcome r = run({"simulate", "paper-9-nothing", "--out", at("run").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"paper-9-nothing", "cannot read", "paper-6.1-flat"}));
  EXPECT_TRUE(absent_or_empty(at("run")));
}

// stability prints the verdict of every controller of a scenario
TEST_F(CliStability, PrintsTheVerdictOfEveryController) {
  const Outcome r = run({"stability", "paper-6.1-flat"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"cic: STABLE", "avic: STABLE", "dpavic: STABLE", "spectral radius", "stiffness margin",
                              "paper's Routh approximation"}));
  const Outcome help = run({"stability", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_TRUE(has_all(help.out, {"--controller", "--stiffness-range", "--json", "--set"}));
}

// --json: an object per controller with the required keys; the margin of the Section 6.1 set on the
// ideal loop contains 2000 N/m and ends before 20000 N/m
TEST_F(CliStability, JsonHasTheRequiredKeysAndTheMargin) {
  const Outcome r = run({"stability", "paper-6.1-flat", "--controller", "dpavic", "--json", "--set",
                         "plant.robot.model=ideal", "--set", "plant.robot.delay_samples=0", "--set", "sensor.model=ideal",
                         "--set", "plant.environment.damping=0", "--set", "plant.environment.stiffness=2000",
                         "--stiffness-range", "100:1e6"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_of(r.out, "\"controller\":"), 1u);
  EXPECT_TRUE(has_all(r.out, {"\"controller\": \"dpavic\"", "\"stable\": true", "\"spectral_radius\": 0.9",
                              "\"stiffness_margin_N_per_m\": [100, ", "\"routh_stable\": "}));
  const auto at = r.out.find("\"stiffness_margin_N_per_m\": [100, ");
  const double hi = std::stod(r.out.substr(at + std::string("\"stiffness_margin_N_per_m\": [100, ").size()));
  EXPECT_GT(hi, 2000.0);
  EXPECT_LT(hi, 20000.0);
}

// an unstable loop: stability says so; simulate and compare refuse it, unless --allow-unstable
TEST_F(CliStability, UnstableLoopIsRefusedUnlessAllowed) {
  const std::vector<std::string> stiff{"--set", "plant.environment.stiffness=6000"};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), stiff.begin(), stiff.end());
    return run(args);
  };
  const Outcome verdict = with({"stability", "paper-6.1-flat", "--controller", "dpavic", "--json"});
  EXPECT_EQ(verdict.code, 0) << verdict.err;
  EXPECT_TRUE(has_all(verdict.out, {"\"stable\": false", "\"smallest_stable_damping\": 172."}));
  const Outcome refused = with({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", "sim"});
  EXPECT_NE(refused.code, 0);
  EXPECT_TRUE(has_all(refused.err, {"dpavic", "unstable", "spectral radius", "smallest stable b", "--allow-unstable"}));
  EXPECT_TRUE(absent_or_empty(at("sim")));
  const Outcome compare = with({"compare", "paper-6.1-flat", "--out", "cmp"});
  EXPECT_NE(compare.code, 0);
  EXPECT_TRUE(absent_or_empty(at("cmp")));
  const Outcome allowed = with(
      {"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", "sim", "--allow-unstable"});
  EXPECT_EQ(allowed.code, 0) << allowed.err;
  EXPECT_TRUE(fs::exists(at("sim") / "trace.csv"));
}

// a bad stiffness range or controller name is refused
TEST_F(CliStability, BadRangeAndControllerAreRefused) {
  for (const char* range : {"5", "0:10", "10:5", "a:b", "1:inf"}) {
    const Outcome r = run({"stability", "paper-6.1-flat", "--stiffness-range", range});
    EXPECT_NE(r.code, 0) << range;
    EXPECT_TRUE(has_all(r.err, {"--stiffness-range", range})) << range;
  }
  const Outcome r = run({"stability", "paper-6.1-flat", "--controller", "pid"});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"'pid'", "cic, avic, dpavic"}));
}

// an output directory after a run holds exactly that run's files (and the user's own)

// the names in a directory, sorted ("sub/" for a folder)
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string() + (e.is_directory() ? "/" : ""));
  std::sort(names.begin(), names.end());
  return names;
}

// an arm run's joints.csv and a plotted run's figures are gone after a plain run; the user's files stay
TEST_F(CliSimulate, RerunLeavesOnlyItsOwnFiles) {
  const fs::path out = at("run");
  Outcome r = run(
      {"simulate", "panda-6.1-flat", "--set", "duration=0.05", "--set", "metrics.steady_after=0", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "joints.csv"));
  r = run({"simulate", "paper-6.1-flat", "--set", "duration=1", "--set", "metrics.steady_after=0.5", "--plot", "--out",
           out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "force.png"));
  write_bytes(out / "notes.txt", "mine\n");
  fs::create_directories(out / "mine");
  write_bytes(out / "mine" / "force.png", "not the project's\n");
  r = run(
      {"simulate", "paper-6.1-flat", "--set", "duration=1", "--set", "metrics.steady_after=0.5", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(names_in(out),
            (std::vector<std::string>{".grindforce-files", "metrics.json", "mine/", "notes.txt", "trace.csv"}));
  EXPECT_EQ(names_in(out / "mine"), (std::vector<std::string>{"force.png"}));
  EXPECT_EQ(read_bytes(out / ".grindforce-files"), "metrics.json\ntrace.csv\n");
}

// compare leaves no earlier scenario's or controller's folder, so `plot OUT` draws only this run
TEST_F(CliCompare, RerunLeavesOnlyThisRunsFolders) {
  const fs::path out = at("cmp");
  Outcome r = run({"compare", "paper-2-ntd", "paper-6.2-slope", "--set", "duration=4", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "paper-2-ntd" / "cic_ntd" / "trace.csv"));
  // the same scenario without its second controller
  const std::string ntd = grindforce::test::builtin_text("paper-2-ntd");
  write_bytes(at("paper-2-ntd.yaml"), ntd.substr(0, ntd.find("  cic_ntd:")));
  r = run({"compare", at("paper-2-ntd.yaml").string(), "--set", "duration=4", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(names_in(out), (std::vector<std::string>{".grindforce-files", "compare.csv", "compare.md", "paper-2-ntd/",
                                                     "report.html", "report.md"}));
  EXPECT_EQ(names_in(out / "paper-2-ntd"), (std::vector<std::string>{"cic/"}));
  r = run({"plot", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_bytes(out / "paper-2-ntd" / "force.svg").find("cic_ntd"), std::string::npos);
}

// a scenario named like a file of the report, or a controller like a figure, is refused before any output
TEST_F(CliCompare, NamesOfTheReportsOwnFilesAreRefused) {
  const fs::path out = at("cmp");
  write_bytes(at("a.yaml"), replaced(flat_text(), "name: paper-6.1-flat\n", "name: report.md\n"));
  Outcome r = run({"compare", at("a.yaml").string(), "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"a.yaml", "'report.md'", "the name of a file compare writes"})) << r.err;
  EXPECT_TRUE(absent_or_empty(out));
  // a controller's name is a key, which holds no '.', so it cannot be a figure's name either
  write_bytes(at("b.yaml"), replaced(flat_text(), "  cic:\n", "  force.png:\n    law: cic\n"));
  r = run({"compare", at("b.yaml").string(), "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"b.yaml", "'controllers.force.png'", "may not contain '.'"})) << r.err;
  EXPECT_TRUE(absent_or_empty(out));
}

// the 1e300 stiffness the verdict called stable, and the search range that reached it, are refused
TEST_F(CliStability, PhysicalRangesBoundTheVerdict) {
  Outcome r = run({"stability", "paper-6.1-flat", "--set", "plant.environment.stiffness=1e300"});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"plant.environment.stiffness = 1e+300", "1 <= stiffness <= 1000000000"})) << r.err;
  r = run({"stability", "paper-6.1-flat", "--stiffness-range", "1e-300:1e300"});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"--stiffness-range 1e-300:1e300", "1 <= LO < HI <= 1e+09"})) << r.err;
  // over the whole range the margin ends where it does, not at the range's end
  r = run({"stability", "paper-6.1-flat", "--controller", "dpavic", "--stiffness-range", "1:1e9"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"STABLE", "stable for k_e in [1, 5048"})) << r.out;
  r = run({"simulate", "paper-6.1-flat", "--set", "plant.environment.stiffness=1e9", "--out", at("o").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"unstable", "spectral radius"})) << r.err;
}

// a run that cannot fit in memory is refused before it starts, with the estimate and the limit
TEST_F(CliSimulate, RunThatWouldNotFitIsRefused) {
  const Outcome r = run({"simulate", "paper-6.1-flat", "--set", "duration=1e5", "--out", at("o").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has_all(r.err, {"100000000 samples", "GiB in memory", "limit of 2 GiB"})) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos);
  EXPECT_TRUE(absent_or_empty(at("o")));
}

// a scenario with a `process:` section: removal.csv, profile.csv, the process metrics in
// metrics.json, compare.csv and the report; a bad process value writes nothing
TEST_F(CliSimulate, ProcessSectionWritesTheRemovalMapProfileAndMetrics) {
  const fs::path out = at("run");
  const Outcome r = run({"simulate", "paper-6.4-grinding", "--controller", "dpavic", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"removal: mean", "Wq", "removal.csv, profile.csv"}));
  // the map: x from -25 mm to 175 mm and y over three strokes 20 mm apart, on 0.5 mm
  const auto map = lines_of(read_bytes(out / "removal.csv"));
  ASSERT_FALSE(map.empty());
  EXPECT_EQ(map.front(), "x_m,y_m,depth_m");
  EXPECT_EQ(map.size(), 1u + 401u * 181u);
  EXPECT_EQ(cells_of(map[1]), (std::vector<std::string>{"-0.025", "-0.045", "0"}));
  // the profile along y = 0 at 0.1 mm, its waviness only where evaluated
  const auto profile = lines_of(read_bytes(out / "profile.csv"));
  EXPECT_EQ(profile.front(), "x_m,depth_m,waviness_m");
  EXPECT_EQ(profile.size(), 1u + 2001u);
  EXPECT_EQ(cells_of(profile[1]).size(), 3u);
  EXPECT_EQ(cells_of(profile[1])[2], "");
  EXPECT_NE(cells_of(profile[1100])[2], "");  // x = 84.9 mm, inside 78..117 mm
  const std::string json = read_bytes(out / "metrics.json");
  EXPECT_TRUE(has_all(json, {"\"process\": {", "\"removal_mean_um\":", "\"wq_um\":", "\"wq_rel_pct\":",
                             "\"cross_pv_pct\":", "\"steps\":"}));
  EXPECT_EQ(json.find("nan"), std::string::npos);
}

TEST_F(CliCompare, ProcessSectionAddsTheMetricsAndChecksTheWavinessClaim) {
  const fs::path out = at("cmp");
  const Outcome r = run({"compare", "paper-6.4-grinding", "paper-6.1-flat", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto csv = lines_of(read_bytes(out / "compare.csv"));
  EXPECT_EQ(csv.front(),
            "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,paper_overshoot_pct,"
            "paper_error_N,removal_mean_um,removal_pv_um,wa_um,wq_um,wt_um,wa_rel_pct,wq_rel_pct,wt_rel_pct,"
            "pv_rel_pct,cross_pv_pct");
  // the grinding rows fill the process columns, the flat scenario's leave them empty
  for (const auto& line : csv) {
    const auto cells = cells_of(line);
    ASSERT_EQ(cells.size(), 18u) << line;
    if (cells[0] == "paper-6.4-grinding") {
      EXPECT_GT(std::stod(cells[8]), 0.0) << line;
    } else if (cells[0] == "paper-6.1-flat") {
      EXPECT_EQ(cells[8], "") << line;
    }
  }
  EXPECT_TRUE(fs::exists(out / "paper-6.4-grinding" / "cic" / "removal.csv"));
  EXPECT_FALSE(fs::exists(out / "paper-6.1-flat" / "cic" / "removal.csv"));
  const std::string report = read_bytes(out / "report.md");
  EXPECT_TRUE(has_all(report, {"surface waviness CIC > AVIC > DPAVIC", "What the grinding leaves",
                               "Roughness (Ra) is not modelled"}));
}

TEST_F(CliErrors, ProcessSectionBadValueIsRefusedBeforeAnyOutput) {
  const fs::path out = at("bad");
  const Outcome r = run({"simulate", "paper-6.4-grinding", "--set", "process.step_over=0", "--out", out.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has_all(r.err, {"process.step_over", "1e-06 <= step_over <= 1"})) << r.err;
  EXPECT_TRUE(absent_or_empty(out));
}

}  // namespace

namespace {

// tune writes its files, and simulate reads the tuned values back with --set-file
TEST_F(CliTune, WritesTheOverrideFileThatSimulateReads) {
  const Outcome r = run(
      {"tune", "paper-6.1-flat", "--controller", "dpavic", "--evaluations", "300", "--jobs", "2", "--out", "t"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has_all(r.out, {"candidates", "scenario's parameters", "tuned:", "wrote t/tuned.yaml"})) << r.out;
  for (const char* f : {"tuned.yaml", "tune.csv", "tune.md", "trace-scenario.csv", "trace-tuned.csv"})
    EXPECT_TRUE(fs::exists(at("t") / f)) << f;
  // one row per candidate below the header, and the tuned values full precision in the override file
  const auto rows = lines_of(read_bytes(at("t") / "tune.csv"));
  EXPECT_GE(rows.size(), 11u);
  EXPECT_EQ(rows.front().rfind("index,stage,m,b,sigma,kp,kd,ki,r,h,contact_threshold,spectral_radius,feasible,", 0), 0u)
      << rows.front();
  const std::string yaml = read_bytes(at("t") / "tuned.yaml");
  EXPECT_TRUE(has_all(yaml, {"controllers.dpavic.b: ", "controllers.dpavic.kp: "})) << yaml;
  const Outcome sim = run(
      {"simulate", "paper-6.1-flat", "--controller", "dpavic", "--set-file", "t/tuned.yaml", "--out", "s"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const Outcome plain = run({"simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", "p"});
  EXPECT_NE(read_bytes(at("s") / "trace.csv"), read_bytes(at("p") / "trace.csv"));
  // and the nominal trace tune wrote is the one simulate gives with those values
  EXPECT_EQ(read_bytes(at("s") / "trace.csv"), read_bytes(at("t") / "trace-tuned.csv"));
}

// bad options name themselves and write nothing
TEST_F(CliTune, BadOptionsAreRefusedNamingThem) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--stiffness-range", "10:20"}, "must contain the scenario's contact stiffness"},
      {{"--stiffness-range", "abc"}, "--stiffness-range abc"},
      {{"--delay-range", "3:1"}, "--delay-range 3:1"},
      {{"--weight", "speed=1"}, "--weight speed=1"},
      {{"--params", "b,zeta"}, "'zeta' is not a tunable parameter"},
      {{"--margin", "0.9"}, "stability_margin = 0.9"},
      {{"--evaluations", "3"}, "evaluations = 3"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args{"tune", "paper-6.1-flat", "--controller", "dpavic", "--out", "bad"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome r = run(args);
    EXPECT_EQ(r.code, 1) << extra.front();
    EXPECT_TRUE(has_all(r.err, {message})) << r.err;
    EXPECT_TRUE(absent_or_empty(at("bad")));
  }
}

// a --set-file key that the scenario does not have is refused like a --set
TEST_F(CliTune, SetFileWithAnUnknownKeyIsRefused) {
  write_bytes(at("o.yaml"), "controllers.dpavic.zeta: 1\n");
  const Outcome r = run({"simulate", "paper-6.1-flat", "--set-file", "o.yaml", "--out", "s"});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has_all(r.err, {"controllers.dpavic.zeta"})) << r.err;
  write_bytes(at("dup.yaml"), "seed: 1\nseed: 2\n");
  const Outcome d = run({"simulate", "paper-6.1-flat", "--set-file", "dup.yaml", "--out", "s"});
  EXPECT_EQ(d.code, 1);
  EXPECT_TRUE(has_all(d.err, {"dup.yaml:2", "given twice"})) << d.err;
}

}  // namespace
