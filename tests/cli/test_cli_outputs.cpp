// what the commands write, and only there: no output that is not a regular file is replaced, no
// symbolic link is followed, the output directory is checked before the long work, and a signal
// during a write leaves no staged temporary, run as real processes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.hpp"

extern char** environ;

namespace grindforce {
namespace {

namespace fs = std::filesystem;
using test::has_all;
using test::read_text;
using test::run_grindforce;
using test::TempDir;
using test::write_bytes;

// the bytes a victim file holds, which no command may change
constexpr const char* kVictim = "not grindforce's: keep\n";

// the names under `dir` (recursively) that are staged temporaries or probes
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos || name.find(".grindforce-probe") != std::string::npos)
      out.push_back(e.path().string());
  }
  return out;
}

using test::free_port;

// a runtime config on four fresh ports whose start-up gives up after 0.3 s (no sim-server answers)
std::string run_config() {
  std::vector<int> ports;
  while (ports.size() < 4) {
    const int p = free_port();
    if (std::find(ports.begin(), ports.end(), p) == ports.end()) ports.push_back(p);
  }
  const auto at = [&](std::size_t i) { return "127.0.0.1:" + std::to_string(ports[i]); };
  const std::string links = "sensor:\n  protocol: grindforce\n  local: " + at(0) + "\n  remote: " + at(1) +
                            "\nrobot:\n  protocol: grindforce\n  local: " + at(2) + "\n  remote: " + at(3) + "\n";
  return "scenario: paper-6.1-flat\ncontroller: dpavic\nduration: 1.0\noutput: out\nstartup_timeout: 0.3\n" + links +
         "realtime:\n  enabled: false\n";
}

// starts `grindforce ARGS` in `cwd` with stdout and stderr to files there; its pid
pid_t spawn_grindforce(const fs::path& cwd, const std::vector<std::string>& args) {
  const std::string exe = test::exe();
  std::vector<std::string> words{exe};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string out = (cwd / "child.out").string(), err = (cwd / "child.err").string();
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// waits until a staged temporary shows under `dir` or the child ends; true when one showed first
bool wait_for_staging(const fs::path& dir, pid_t pid) {
  for (;;) {
    std::error_code ec;
    if (fs::is_directory(dir, ec))
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    if (::waitpid(pid, nullptr, WNOHANG) == pid) return false;
  }
}

// `calibrate --out` at a FIFO, at a character device (as root: /dev/null's numbers, in the temp
// dir) and at a symbolic link: each refused by name; the FIFO and the device stay what they were, the
// link stays a link and its target keeps its bytes; nothing is staged
TEST(Calibrate, RefusesToReplaceADeviceAFifoOrASymlink) {
  const TempDir dir("gf-cli-outputs-");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo").c_str(), 0644), 0);
  std::vector<std::string> targets{"fifo", "link.csv"};
  write_bytes(dir.path() / "victim.csv", kVictim);
  fs::create_symlink(dir.path() / "victim.csv", dir.path() / "link.csv");
  if (::geteuid() == 0 && ::mknod((dir.path() / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0)
    targets.push_back("null");
  for (const auto& target : targets) {
    SCOPED_TRACE(target);
    const auto r = run_grindforce(dir.path(), dir.path(), "calibrate --synthesize 6 --out " + target);
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(has_all(r.err, {target + ": not a regular file; refusing to replace it"})) << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::lstat((dir.path() / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  if (targets.size() == 3) {
    ASSERT_EQ(::lstat((dir.path() / "null").c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
  }
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link.csv"));
  EXPECT_EQ(read_text(dir.path() / "victim.csv"), kVictim);
  EXPECT_TRUE(leftovers(dir.path()).empty());
}

// `run` with OUTPUT/trace.csv, then OUTPUT/run.lock, a symbolic link to a file outside: refused by
// name before start-up (which would fail here too: no hardware answers), the target untouched
TEST(Run, RefusesSymlinkedTraceAndLock) {
  for (const char* name : {"trace.csv", "run.lock", "stats.json"}) {
    SCOPED_TRACE(name);
    const TempDir dir("gf-cli-outputs-");
    write_bytes(dir.path() / "run.yaml", run_config());
    fs::create_directories(dir.path() / "out");
    write_bytes(dir.path() / "victim.txt", kVictim);
    fs::create_symlink(dir.path() / "victim.txt", dir.path() / "out" / name);
    const auto r = run_grindforce(dir.path(), dir.path(), "run run.yaml");
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(has_all(r.err, {std::string("out/") + name + ": not a regular file; refusing to replace it"})) << r.err;
    EXPECT_EQ(read_text(dir.path() / "victim.txt"), kVictim);
    EXPECT_TRUE(fs::is_symlink(dir.path() / "out" / name));
  }
}

// `run` with a FIFO at OUTPUT/trace.csv: refused at once (opening it never waits for a reader)
TEST(Run, RefusesAFifoAsTrace) {
  const TempDir dir("gf-cli-outputs-");
  write_bytes(dir.path() / "run.yaml", run_config());
  fs::create_directories(dir.path() / "out");
  ASSERT_EQ(::mkfifo((dir.path() / "out" / "trace.csv").c_str(), 0644), 0);
  const auto r = run_grindforce(dir.path(), dir.path(), "run run.yaml", "timeout 60 ");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has_all(r.err, {"out/trace.csv: not a regular file; refusing to replace it"})) << r.err;
}

// `compare` into a directory where an earlier run's scenario folder is now a symbolic link to a
// folder outside: the clean-up of that run's files leaves the outside files alone, and a run of
// that scenario is refused rather than written through the link
TEST(Compare, CleanupDoesNotFollowASymlinkedFolder) {
  const TempDir dir("gf-cli-outputs-");
  ASSERT_EQ(run_grindforce(dir.path(), dir.path(), "compare paper-2-ntd --out c").code, 0);
  fs::rename(dir.path() / "c" / "paper-2-ntd", dir.path() / "outside");
  fs::create_directory_symlink(dir.path() / "outside", dir.path() / "c" / "paper-2-ntd");
  const std::string trace = read_text(dir.path() / "outside" / "cic" / "trace.csv");
  ASSERT_FALSE(trace.empty());
  write_bytes(dir.path() / "other.yaml",
              test::replaced(test::builtin_text("paper-2-ntd"), "name: paper-2-ntd", "name: other"));
  const auto other = run_grindforce(dir.path(), dir.path(), "compare other.yaml --out c");
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_TRUE(fs::exists(dir.path() / "c" / "other" / "cic" / "trace.csv"));
  EXPECT_TRUE(fs::is_symlink(dir.path() / "c" / "paper-2-ntd"));
  for (const char* run : {"cic", "cic_ntd"})
    for (const char* file : {"trace.csv", "metrics.json"})
      EXPECT_TRUE(fs::exists(dir.path() / "outside" / run / file)) << run << "/" << file;
  const auto again = run_grindforce(dir.path(), dir.path(), "compare paper-2-ntd --out c");
  EXPECT_EQ(again.code, 1);
  EXPECT_TRUE(has_all(again.err, {"c/paper-2-ntd: a symbolic link; refusing to write through it"})) << again.err;
  EXPECT_EQ(read_text(dir.path() / "outside" / "cic" / "trace.csv"), trace);
}

// `tune --out` where no directory can be made (under a regular file), or where tuned.yaml is a
// FIFO: refused before the search, which here would take hours (10^7 candidates, no budget;
// `timeout` ends a regression after a minute)
TEST(Tune, ChecksTheOutputDirectoryBeforeTheSearch) {
  const TempDir dir("gf-cli-outputs-");
  write_bytes(dir.path() / "blocker", kVictim);
  fs::create_directories(dir.path() / "t");
  ASSERT_EQ(::mkfifo((dir.path() / "t" / "tuned.yaml").c_str(), 0644), 0);
  const std::string search = "tune paper-6.1-flat --controller dpavic --evaluations 10000000 --jobs 1 --out ";
  const auto blocked = run_grindforce(dir.path(), dir.path(), search + "blocker/sub", "timeout 60 ");
  EXPECT_EQ(blocked.code, 1) << blocked.out;
  EXPECT_TRUE(has_all(blocked.err, {"blocker/sub: cannot create the output directory"})) << blocked.err;
  const auto fifo = run_grindforce(dir.path(), dir.path(), search + "t", "timeout 60 ");
  EXPECT_EQ(fifo.code, 1) << fifo.out;
  EXPECT_TRUE(has_all(fifo.err, {"t/tuned.yaml: not a regular file; refusing to replace it"})) << fifo.err;
  EXPECT_EQ(blocked.out.find("candidates"), std::string::npos) << blocked.out;
  EXPECT_EQ(read_text(dir.path() / "blocker"), kVictim);
  EXPECT_TRUE(leftovers(dir.path()).empty());
}

// SIGINT, then SIGTERM, to `simulate` while it stages its files (a 400 s run: a 60 MB trace):
// the staged temporaries are removed and the process exits 130 / 143; the batch is whole or absent
TEST(Simulate, SignalWhileWritingLeavesNoTemporaries) {
  for (const auto& [signal, code] : {std::pair{SIGINT, 130}, std::pair{SIGTERM, 143}}) {
    SCOPED_TRACE(signal);
    const TempDir dir("gf-cli-outputs-");
    bool caught = false;
    for (int attempt = 0; attempt < 5 && !caught; ++attempt) {
      const pid_t pid = spawn_grindforce(dir.path(), {"simulate", "paper-6.1-flat", "--controller", "cic", "--set",
                                                      "duration=400", "--out", "s"});
      ASSERT_GT(pid, 0);
      caught = wait_for_staging(dir.path() / "s", pid);
      if (!caught) continue;
      ::kill(pid, signal);
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      ASSERT_TRUE(WIFEXITED(status)) << read_text(dir.path() / "child.err");
      EXPECT_EQ(WEXITSTATUS(status), code);
    }
    ASSERT_TRUE(caught) << "simulate never showed a staged file";
    EXPECT_TRUE(leftovers(dir.path()).empty()) << leftovers(dir.path()).front();
    EXPECT_EQ(fs::exists(dir.path() / "s" / "trace.csv"), fs::exists(dir.path() / "s" / "metrics.json"));
  }
}

// the disk fills while `simulate` writes its trace beside the run (a file-size limit of 2048 blocks:
// 1 MiB in /bin/sh's 512-byte blocks, 2 MiB in bash's; the 40 s trace is about 5 MB): it exits 1
// naming trace.csv and the reason, and an earlier run's trace.csv and metrics.json stay as they
// were, with no temporary left
TEST(Simulate, AFullDiskDuringTheRunKeepsTheEarlierFiles) {
  const TempDir dir("gf-cli-outputs-");
  const auto first = run_grindforce(dir.path(), dir.path(), "simulate paper-6.1-flat --controller cic --out s");
  ASSERT_EQ(first.code, 0) << first.err;
  const std::string trace = read_text(dir.path() / "s" / "trace.csv");
  const std::string metrics = read_text(dir.path() / "s" / "metrics.json");
  ASSERT_LT(trace.size(), 1048576U);
  const auto full = run_grindforce(dir.path(), dir.path(),
                                   "simulate paper-6.1-flat --controller cic --set duration=40 --out s",
                                   "trap '' XFSZ; ulimit -f 2048; ");
  EXPECT_EQ(full.code, 1) << full.err;
  EXPECT_TRUE(has_all(full.err, {"s/trace.csv: write failed: File too large"})) << full.err;
  EXPECT_EQ(full.out.find("wrote"), std::string::npos) << full.out;
  EXPECT_EQ(read_text(dir.path() / "s" / "trace.csv"), trace);
  EXPECT_EQ(read_text(dir.path() / "s" / "metrics.json"), metrics);
  EXPECT_TRUE(leftovers(dir.path()).empty()) << leftovers(dir.path()).front();
}

// `tune` finding no feasible candidate (a margin no loop meets): "no feasible set" with the best
// one's verdict, exit 2, no tuned.yaml (an earlier run's, with margin 0, removed too), only the
// search log tune.csv
TEST(Tune, NoFeasibleSetWritesNoResult) {
  const TempDir dir("gf-cli-outputs-");
  const std::string tune = "tune paper-6.1-flat --controller dpavic --evaluations 10 --jobs 2 --out t";
  const auto good = run_grindforce(dir.path(), dir.path(), tune + " --margin 0");
  ASSERT_EQ(good.code, 0) << good.err;
  ASSERT_TRUE(fs::exists(dir.path() / "t" / "tuned.yaml"));
  const auto r = run_grindforce(dir.path(), dir.path(), tune + " --margin 0.5");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has_all(r.err, {"no feasible set", "the best was rejected: spectral radius", "> 1 - margin 0.500000",
                              "No tuned.yaml was written", "t/tune.csv is the search log"}))
      << r.err;
  EXPECT_EQ(r.out.find("tuned:"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("holds the scenario's own parameters"), std::string::npos) << r.err;
  for (const char* gone : {"tuned.yaml", "tune.md", "trace-tuned.csv", "trace-scenario.csv"})
    EXPECT_FALSE(fs::exists(dir.path() / "t" / gone)) << gone;
  const auto rows = test::lines_of(read_text(dir.path() / "t" / "tune.csv"));
  ASSERT_GE(rows.size(), 2u);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_NE(rows[i].find(",0,"), std::string::npos) << rows[i];
}

// `tune --params m,m`: refused at the command line, naming the repeated parameter; nothing written
TEST(Tune, RefusesARepeatedParameter) {
  const TempDir dir("gf-cli-outputs-");
  const auto r = run_grindforce(dir.path(), dir.path(), "tune paper-6.1-flat --params m,b,m --out t");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has_all(r.err, {"--params m,b,m: 'm' is given twice"})) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "t"));
}

// `tune --stiffness-range 100:1e300`: refused in the flag's terms, its value and the allowed range in N/m
TEST(Tune, StiffnessRangeIsRefusedInTheFlagsTerms) {
  const TempDir dir("gf-cli-outputs-");
  const auto r = run_grindforce(dir.path(), dir.path(), "tune paper-6.1-flat --stiffness-range 100:1e300 --out t");
  EXPECT_EQ(r.code, 1);
  const std::string range = "HI = 1e+300 N/m is out of range: must satisfy k_e <= HI <= 1000 k_e";
  EXPECT_TRUE(has_all(r.err, {"--stiffness-range 100:1e300", range, "N/m (the scenario's contact stiffness"})) << r.err;
  EXPECT_EQ(r.err.find("stiffness_hi_factor"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "t"));
}

}  // namespace
}  // namespace grindforce
