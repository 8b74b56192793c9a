// `grindforce calibrate`, run as a real process: synthesize, identify, suggest, and every bad file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "grindforce/io/calibration_io.hpp"

namespace {

namespace fs = std::filesystem;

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

// each test in a fresh directory; `grindforce ARGS` runs there
class Calibrate : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("grindforce-calibrate-") + info->name() + "-" +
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

  // the pose CSV of `n` synthetic poses (seed 3, default noise)
  std::string synthetic(int n) const {
    const Result r = grindforce("calibrate --synthesize " + std::to_string(n) + " --seed 3 --out syn.csv");
    EXPECT_EQ(r.code, 0) << r.err;
    return slurp(at("syn.csv"));
  }

  // the files in the directory
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    return names;
  }

 private:
  fs::path dir_;
};

// the help names the three modes and their options
TEST_F(Calibrate, HelpNamesEveryMode) {
  const Result r = grindforce("calibrate --help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* word : {"--synthesize", "--suggest-poses", "--max-tilt", "--seed", "--force-noise", "--torque-noise",
                           "--out", "weight_N", "outliers"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

// synthesize ten noisy poses, identify them: the YAML has every key and the paper's tool
TEST_F(Calibrate, SynthesizeThenCalibrateRecoversThePapersTool) {
  const std::string csv = synthetic(10);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), grindforce::io::kPoseCsvHeader);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11);
  const Result r = grindforce("calibrate syn.csv --out calib.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string yaml = slurp(at("calib.yaml"));
  for (const char* key :
       {"weight_N:", "com_m:", "tilt_deg:", "force_bias_N:", "torque_bias_Nm:", "residual_rms:", "force_N:", "torque_Nm:",
        "condition:", "torque_step:", "force_step:", "poses: 10", "outliers: []"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key;
  const auto p = grindforce::io::parse_calibration_yaml(yaml, "calib.yaml");
  EXPECT_NEAR(p.weight, 8.956, 0.05);
  EXPECT_NEAR(p.com.z(), 0.0455, 1e-3);
  for (const char* word : {"weight G", "8.9", "condition", "outliers             none", "wrote calib.yaml"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
}

// noiseless poses of a truth file: that truth back to 1e-9, through CSV and YAML text
TEST_F(Calibrate, NoiselessRoundTripThroughATruthFile) {
  write("truth.yaml",
        "weight_N: 12.5\ncom_m: [0.01, -0.02, 0.08]\ntilt_deg: [-1.5, 2.5]\n"
        "force_bias_N: [1, 2, -3]\ntorque_bias_Nm: [0.1, -0.05, 0.02]\n");
  ASSERT_EQ(grindforce("calibrate --synthesize 8 --truth truth.yaml --force-noise 0 --torque-noise 0 --out p.csv").code,
            0);
  const Result r = grindforce("calibrate p.csv --out back.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto p = grindforce::io::parse_calibration_yaml(slurp(at("back.yaml")), "back.yaml");
  EXPECT_NEAR(p.weight, 12.5, 1e-9);
  EXPECT_NEAR(p.com.y(), -0.02, 1e-9);
  EXPECT_NEAR(p.tilt_x * 180.0 / std::numbers::pi, -1.5, 1e-9);
  EXPECT_NEAR(p.tilt_y * 180.0 / std::numbers::pi, 2.5, 1e-9);
  EXPECT_NEAR(p.force_bias.z(), -3.0, 1e-9);
  EXPECT_NEAR(p.torque_bias.x(), 0.1, 1e-9);
}

// suggested orientations: N unit quaternions on stdout, the conditioning on stderr
TEST_F(Calibrate, SuggestPosesPrintsUnitQuaternions) {
  const Result r = grindforce("calibrate --suggest-poses 7 --max-tilt 40");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, grindforce::io::kOrientationCsvHeader);
  int rows = 0;
  while (std::getline(in, line)) {
    double w, x, y, z;
    char c1, c2, c3;
    std::istringstream cells(line);
    ASSERT_TRUE(cells >> w >> c1 >> x >> c2 >> y >> c3 >> z) << line;
    EXPECT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-12);
    ++rows;
  }
  EXPECT_EQ(rows, 7);
  EXPECT_NE(r.err.find("condition"), std::string::npos) << r.err;
}

// every kind of bad file: non-zero, the row and column named, nothing written
TEST_F(Calibrate, BadFilesNameRowAndColumnAndWriteNothing) {
  const std::string good = synthetic(6);
  const auto nl = good.find('\n');
  const std::string header = good.substr(0, nl + 1), body = good.substr(nl + 1);
  const std::string row1 = body.substr(0, body.find('\n'));
  struct Case {
    std::string text;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"qw,qx,qy,qz,fx,fy,fz,mx,my\n" + body, {"header", "column 10 'mz'", "missing"}},
      {"qw,qx,qy,qz,fx,fy,fz,mx,my,mz,extra\n" + body, {"header", "column 11", "extra"}},
      {header + body + row1 + ",5\n", {"row 7", "column 11", "extra"}},
      {header + body + row1.substr(0, row1.rfind(',')) + "\n", {"row 7", "column 10 'mz'", "missing"}},
      {header + row1 + "\n" + row1 + "\n1,0,0,0,1,2,x3,4,5,6\n", {"row 3 (line 4)", "column 7 'fz'", "not a number"}},
      {header + body + "1,0,0,0,1,2,3,nan,5,6\n", {"row 7", "column 8 'mx'", "not finite"}},
      {header + body + "1.002,0,0,0,1,2,3,4,5,6\n", {"row 7", "'qw'..'qz'", "norm"}},
      {header + row1 + "\n" + row1 + "\n", {"2 data row", "at least 3"}},
  };
  for (const auto& c : cases) {
    write("bad.csv", c.text);
    const Result r = grindforce("calibrate bad.csv --out calib.yaml");
    EXPECT_NE(r.code, 0) << c.text;
    for (const auto& s : c.says) EXPECT_NE(r.err.find(s), std::string::npos) << s << " not in: " << r.err;
    EXPECT_FALSE(fs::exists(at("calib.yaml"))) << r.err;
  }
}

// poses that cannot determine the tool are refused with the reason, and nothing is written
TEST_F(Calibrate, RankDeficientPosesAreRefused) {
  const std::string good = synthetic(4);
  const auto nl = good.find('\n');
  const std::string row1 = good.substr(nl + 1, good.find('\n', nl + 1) - nl - 1);
  write("same.csv", good.substr(0, nl + 1) + row1 + "\n" + row1 + "\n" + row1 + "\n" + row1 + "\n");
  const Result r = grindforce("calibrate same.csv --out calib.yaml");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("distinct orientation"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(at("calib.yaml")));
}

// a pose with a gross error is named, in the summary and in the YAML
TEST_F(Calibrate, AnOutlierIsNamed) {
  std::string csv = synthetic(10);
  // row 5: add 2 N to fx (the fifth cell) of the sixth line
  std::size_t line = 0;
  for (int i = 0; i < 5; ++i) line = csv.find('\n', line) + 1;
  std::size_t cell = line;
  for (int i = 0; i < 4; ++i) cell = csv.find(',', cell) + 1;
  const std::size_t end = csv.find(',', cell);
  csv.replace(cell, end - cell, std::to_string(std::stod(csv.substr(cell, end - cell)) + 2.0));
  write("outlier.csv", csv);
  const Result r = grindforce("calibrate outlier.csv --out calib.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("pose 5 (row 5)"), std::string::npos) << r.out;
  EXPECT_NE(slurp(at("calib.yaml")).find("outliers: [5]"), std::string::npos);
}

// exactly one mode: none, or two, is an error that writes nothing
TEST_F(Calibrate, ExactlyOneModeIsRequired) {
  synthetic(5);
  fs::remove(at("syn.csv"));
  EXPECT_NE(grindforce("calibrate").code, 0);
  write("x.csv", "");
  const Result r = grindforce("calibrate x.csv --synthesize 5 --out y.csv");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("exactly one"), std::string::npos) << r.err;
  EXPECT_EQ(files(), std::vector<std::string>{"x.csv"});
}

// the simulator's opt-in gravity section through the command line: tared vs compensated on 6.3
TEST_F(Calibrate, CurvatureWithTheWeightTaredAndCompensated) {
  const std::string base = "simulate paper-6.3-curvature --controller dpavic --set sensor.gravity.enabled=true ";
  const Result tare = grindforce(base + "--set sensor.gravity.compensation=tare --out tare");
  const Result comp = grindforce(base + "--set sensor.gravity.compensation=identified --out comp");
  ASSERT_EQ(tare.code, 0) << tare.err;
  ASSERT_EQ(comp.code, 0) << comp.err;
  // "max |error| X N" from each summary
  const auto max_error = [](const std::string& out) {
    const auto at = out.find("max |error| ");
    return at == std::string::npos ? -1.0 : std::stod(out.substr(at + 12));
  };
  EXPECT_GT(max_error(tare.out), 1.0) << tare.out;
  EXPECT_LT(max_error(comp.out), 0.2) << comp.out;
  EXPECT_GE(max_error(comp.out), 0.0) << comp.out;
}

// counts within a range, spreadsheet exports, a garbage header echoed short
// a negative count wrapped to 2^64 and an unbounded one grew by gigabytes: both refused with the range
TEST_F(Calibrate, CountsOutsideTheirRangeAreRefused) {
  for (const char* args : {"--suggest-poses -3", "--synthesize -1", "--synthesize 1e9", "--synthesize 1000001",
                           "--suggest-poses 2", "--synthesize 18446744073709551613"}) {
    const Result r = grindforce(std::string("calibrate ") + args + " --out poses.csv");
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find("3 to 1000000"), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(at("poses.csv"))) << args;
  }
}

// what spreadsheets export: a UTF-8 byte order mark before the header, blank lines after the rows
TEST_F(Calibrate, ByteOrderMarkAndTrailingBlankLinesAreAccepted) {
  const std::string good = synthetic(6);
  for (const std::string& text : {"\xEF\xBB\xBF" + good, good + "\n", good + "\r\n\r\n", "\xEF\xBB\xBF" + good + "\n"}) {
    write("export.csv", text);
    const Result r = grindforce("calibrate export.csv --out calib.yaml");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("6 poses"), std::string::npos) << r.out;
    fs::remove(at("calib.yaml"));
  }
}

// a garbage header is echoed cut to 40 characters, its unprintable bytes as '?', with its length
TEST_F(Calibrate, GarbageHeaderIsEchoedCutShort) {
  const std::string good = synthetic(6);
  const std::string garbage = std::string(5000, 'z') + std::string("\x01\x02", 2);
  write("garbage.csv", garbage + "\n" + good.substr(good.find('\n') + 1));
  const Result r = grindforce("calibrate garbage.csv --out calib.yaml");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("got '" + std::string(40, 'z') + "... (5002 characters)'"), std::string::npos) << r.err;
  EXPECT_LT(r.err.size(), 400u) << r.err;
  EXPECT_FALSE(fs::exists(at("calib.yaml")));
}

}  // namespace
