// every input a user names, run as a real process: bounded reads, refused devices and
// directories, empty override files, and override-file errors naming the file and line
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using grindforce::test::has_all;
using grindforce::test::Outcome;

// each test in a fresh directory; `grindforce ARGS` runs there
class Inputs : public ::testing::Test {
 protected:
  // runs `grindforce ARGS` in the test's directory
  Outcome grindforce(const std::string& args) const { return grindforce::test::run_grindforce(cwd(), scratch(), args); }
  // a file of the test's directory with exactly these bytes; its path
  fs::path write(const std::string& name, const std::string& text) const {
    grindforce::test::write_bytes(cwd() / name, text);
    return cwd() / name;
  }
  // where grindforce runs
  fs::path cwd() const { return dir_.path() / "cwd"; }
  // nothing was written under OUT
  bool wrote_nothing() const { return !fs::exists(cwd() / "out"); }

 private:
  // the scratch directory for stdout and stderr, beside the working directory
  fs::path scratch() const { return dir_.path(); }
  void SetUp() override { fs::create_directories(cwd()); }

  grindforce::test::TempDir dir_{"grindforce-inputs-"};
};

// `--set-file /dev/zero` read until std::bad_alloc
TEST_F(Inputs, SetFileDevZeroIsRefusedUnread) {
  const Outcome r = grindforce("simulate paper-6.1-flat --set-file /dev/zero --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "grindforce: error: /dev/zero: the override file is a character device, not a regular file\n");
  EXPECT_TRUE(wrote_nothing());
}

// `simulate /dev/zero` read until std::bad_alloc
TEST_F(Inputs, SimulateDevZeroIsRefusedUnread) {
  const Outcome r = grindforce("simulate /dev/zero --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "grindforce: error: /dev/zero: the scenario file is a character device, not a regular file\n");
  EXPECT_TRUE(wrote_nothing());
}

// calibrate's pose CSV and --truth are bounded reads of regular files too
TEST_F(Inputs, CalibrateDevZeroIsRefusedUnread) {
  const Outcome poses = grindforce("calibrate /dev/zero --out out/calib.yaml");
  EXPECT_EQ(poses.code, 1) << poses.err;
  EXPECT_EQ(poses.err, "grindforce: error: /dev/zero: the pose CSV is a character device, not a regular file\n");
  const Outcome truth = grindforce("calibrate --synthesize 10 --truth /dev/zero --out out/poses.csv");
  EXPECT_EQ(truth.code, 1) << truth.err;
  const std::string refused = "/dev/zero: the calibration file is a character device, not a regular file\n";
  EXPECT_EQ(truth.err, "grindforce: error: " + refused);
  EXPECT_TRUE(wrote_nothing());
}

// a FIFO is refused, not waited on
TEST_F(Inputs, SetFileFifoIsRefusedWithoutBlocking) {
  ASSERT_EQ(::mkfifo((cwd() / "pipe.yaml").c_str(), 0600), 0);
  const Outcome r = grindforce("simulate paper-6.1-flat --set-file pipe.yaml --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(has_all(r.err, {"pipe.yaml: the override file is a FIFO (named pipe), not a regular file"})) << r.err;
}

// a 56 MB override file took 49 s and 2.4 GB; above 1 MiB it is refused by its size
TEST_F(Inputs, OversizedSetFileIsRefusedBySize) {
  std::string text;
  for (int i = 0; text.size() <= 2 * 1024 * 1024; ++i) text.append("k").append(std::to_string(i)).append(": 1\n");
  write("big.yaml", text);
  const Outcome r = grindforce("simulate paper-6.1-flat --set-file big.yaml --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "grindforce: error: big.yaml: the override file is " + std::to_string(text.size()) +
                       " bytes, more than the limit of 1048576 bytes (1 MiB)\n");
  EXPECT_TRUE(wrote_nothing());
}

// `--set-file DIR` was ignored silently (exit 0)
TEST_F(Inputs, SetFileDirectoryIsRefused) {
  fs::create_directories(cwd() / "tuned");
  const Outcome r = grindforce("simulate paper-6.1-flat --set-file tuned --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "grindforce: error: tuned: the override file is a directory, not a regular file\n");
  EXPECT_TRUE(wrote_nothing());
}

// an empty override file was taken as no overrides without a word
TEST_F(Inputs, EmptySetFileIsRefused) {
  write("empty.yaml", "");
  write("comments.yaml", "# tuned.yaml\n# (nothing here yet)\n");
  for (const char* name : {"empty.yaml", "comments.yaml"}) {
    const Outcome r = grindforce(std::string("simulate paper-6.1-flat --set-file ") + name + " --out out");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(r.err, std::string("grindforce: error: ") + name +
                         ": has no overrides (the file is empty or only comments; give KEY: VALUE lines)\n");
    EXPECT_TRUE(wrote_nothing());
  }
}

// override-file errors said "--set KEY" instead of the file and the line
TEST_F(Inputs, SetFileErrorsNameTheFileAndLine) {
  write("tuned.yaml", "# by hand\ncontrollers:\n  dpavic:\n    b: soft\n");
  const Outcome r = grindforce("simulate paper-6.1-flat --set-file tuned.yaml --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err, "grindforce: error: tuned.yaml:4: key 'controllers.dpavic.b': expected a number, got 'soft'\n");
  write("range.yaml", "plant:\n  environment:\n    stiffness: -5\n");
  const Outcome range = grindforce("simulate paper-6.1-flat --set-file range.yaml --out out");
  EXPECT_EQ(range.code, 1) << range.err;
  EXPECT_TRUE(has_all(range.err, {"range.yaml:3: key 'plant.environment.stiffness': plant.environment.stiffness = -5"}))
      << range.err;
  EXPECT_EQ(range.err.find("--set"), std::string::npos) << range.err;
  EXPECT_TRUE(wrote_nothing());
}

// a form_cutoff too long for the stroke gave NaN waviness with exit 0 and no reason
TEST_F(Inputs, FormCutoffTooLongForTheStrokeIsRefused) {
  const Outcome r = grindforce("simulate paper-6.4-grinding --set process.form_cutoff=0.03 --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(has_all(r.err, {"--set process.form_cutoff: process.form_cutoff = 0.03 m is too long for the stroke",
                              "so form_cutoff must be < 0.0276 m"}))
      << r.err;
  EXPECT_TRUE(wrote_nothing());
}

// duration=600 with profile_step=1e-7 passed a 2.8 GB profile; refused before the run
TEST_F(Inputs, ProcessProfileAboveTheBoundIsRefusedBeforeTheRun) {
  const Outcome r = grindforce(
      "simulate paper-6.4-grinding --set duration=600 --set process.profile_step=1e-7 --out out");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(has_all(r.err, {"process.profile_step = 1e-07 m gives a centre-line profile of 90500001 points",
                              "more than 10000000"}))
      << r.err;
  EXPECT_TRUE(wrote_nothing());
}

}  // namespace
