// `grindforce run` against `grindforce sim-server` as two processes on loopback, and the config's checks
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace grindforce {
namespace {

using test::quote;

using test::free_port;

// a config for a short run on four fresh ports, with the protocols given; the safety section is
// last (a test adds its keys to it) and, as the test process has no real-time priority, gives a
// loaded machine's stall of tens of ms room: a deadline budget no run here can spend, 100 ms and
// 200 ms of sensor and robot silence, and 50 unanswered RSI messages (200 ms) before the
// sim-server's robot stops; the timeouts themselves are tested cycle by cycle in test_runtime
std::string config(double duration, const std::string& sensor = "grindforce", const std::string& robot = "grindforce") {
  std::vector<int> ports;
  while (ports.size() < 4) {
    const int p = free_port();
    if (std::find(ports.begin(), ports.end(), p) == ports.end()) ports.push_back(p);
  }
  const auto at = [&](std::size_t i) { return "127.0.0.1:" + std::to_string(ports[i]); };
  return "scenario: paper-6.1-flat\ncontroller: dpavic\nduration: " + std::to_string(duration) +
         "\noutput: out\nstartup_timeout: 20\nsensor:\n  protocol: " + sensor + "\n  local: " + at(0) +
         "\n  remote: " + at(1) + "\nrobot:\n  protocol: " + robot + "\n  local: " + at(2) + "\n  remote: " + at(3) +
         "\nrealtime:\n  enabled: true\n  require: false\nsim_server:\n  idle_timeout: 0.5\n  max_duration: 60\n"
         "  rsi_timeout_count: 50\nsafety:\n  deadline_miss_budget: 1000000\n  sensor_timeout_ms: 100\n"
         "  robot_timeout_ms: 200\n";
}

// the number after `"key": ` in a JSON text
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1e300;
  return std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

// the port of `robot.local` in a config's text ("robot:" then "  local: ADDRESS:PORT"); 0 if none
int robot_local_port(const std::string& yaml) {
  const auto robot = yaml.find("\nrobot:");
  const auto local = robot == std::string::npos ? robot : yaml.find("\n  local: ", robot);
  const auto colon = local == std::string::npos ? local : yaml.find(':', local + 10);
  return colon == std::string::npos ? 0 : std::atoi(yaml.c_str() + colon + 1);
}

// `run RUN` in the background in `dir`, then, once run listens on the robot's port (as the KUKA
// controller does, the sim-server's RSI robot speaks first and stops after its unanswered
// messages: it must not start before run can answer), `sim-server SERVER` (both YAML files
// there); the exit status of the shell, run's output in run.txt and the server's in server.txt
// (`setup` runs first in the subshell; `run_command`, when given, replaces `EXE run RUN`)
int run_against_server(const std::filesystem::path& dir, const std::string& server, const std::string& run,
                       const std::string& setup = "", const std::string& run_command = "") {
  const std::string exe = quote(test::exe());
  // run's robot socket among the kernel's UDP sockets (local address column), for at most 20 s
  char port[8];
  std::snprintf(port, sizeof port, "%04X", static_cast<unsigned>(robot_local_port(test::read_text(dir / server))));
  const std::string bound = "grep -q '^ *[0-9]*: [0-9A-F]*:" + std::string(port) + " ' /proc/net/udp";
  const std::string listening = "i=0; while [ $i -lt 2000 ] && kill -0 $r 2>/dev/null && ! " + bound +
                                "; do sleep 0.01; i=$((i+1)); done; ";
  const std::string run_it = run_command.empty() ? exe + " run " + run : run_command + exe;
  const std::string script = "cd " + quote(dir.string()) + " && (" + setup + run_it + " >run.txt 2>&1 & r=$!; " +
                             listening + exe + " sim-server " + server +
                             " >server.txt 2>&1 & s=$!; wait $r; code=$?; wait $s; exit $code)";
  return std::system(script.c_str());
}

// 2 s of DPAVIC on paper-6.1-flat across two processes: no fault, every cycle logged, and the mean
// measured force over the last 0.5 s within 0.3 N of the desired 5 N (offline it is within 0.02 N;
// the margin is for a loaded machine's late cycles)
TEST(CliRuntime, RunAgainstSimServer) {
  // the grindforce protocols, then ATI RDT and KUKA RSI
  for (const auto& [sensor, robot] : {std::pair{"grindforce", "grindforce"}, std::pair{"ati-rdt", "kuka-rsi"}}) {
    test::TempDir dir("gf-cli-runtime-");
    test::write_bytes(dir.path() / "loop.yaml", config(2.0, sensor, robot));
    const int status = run_against_server(dir.path(), "loop.yaml", "loop.yaml");
    const std::string run = test::read_text(dir.path() / "run.txt");
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << run << test::read_text(dir.path() / "server.txt");
    EXPECT_TRUE(test::has_all(run, {"cycles 2000", "period us: p50", "p99.9", "sensor packets: received",
                                    std::string("(sensor ") + sensor + ", robot " + robot, "fault none"}))
        << run;
    const std::string json = test::read_text(dir.path() / "out" / "stats.json");
    EXPECT_NEAR(json_number(json, "f_measured_final_mean_N"), 5.0, 0.3) << json;
    EXPECT_EQ(json_number(json, "cycles"), 2000.0);
    EXPECT_EQ(json_number(json, "malformed"), 0.0);
    EXPECT_NE(json.find("\"fault\": \"none\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"interrupted\": false"), std::string::npos) << json;
    EXPECT_NE(json.find("\"log_error\": null"), std::string::npos) << json;
    EXPECT_GT(json_number(json, "period_jitter_p99_us"), -1000.0) << json;
    EXPECT_GT(json_number(json, "f_measured_final_samples"), 400.0) << json;
    EXPECT_GE(json_number(json, "last_valid_sample_age_ms"), 0.0) << json;
    EXPECT_LT(json_number(json, "last_valid_sample_age_ms"), 100.0) << json;
    EXPECT_NE(json.find("\"wakeup\": {\"count\": 2000"), std::string::npos) << json;
    EXPECT_EQ(test::lines_of(test::read_text(dir.path() / "out" / "trace.csv")).size(), 2001u);
    EXPECT_NE(test::read_text(dir.path() / "server.txt").find("commands applied"), std::string::npos);
  }
}

// a real cell: `run` takes the law from the config's `control:` section and reads no scenario (the
// one it names does not exist); the sim-server, a simulator, plays paper-6.1-flat's plant
TEST(CliRuntime, RunFromTheConfigsControlSectionReadsNoScenario) {
  test::TempDir dir("gf-cli-runtime-");
  const std::string server = config(2.0);
  std::string cell = test::replaced(server, "scenario: paper-6.1-flat\ncontroller: dpavic\n",
                                    "scenario: no-such-scenario.yaml\ncontrol:\n  law: dpavic\n  m: 1.0\n  b: 5.0\n"
                                    "  sigma: 0.003\n  kp: 0.4\n  kd: 0.1\n  ki: 0.001\n  r: 100.0\n  h: 0.01\n"
                                    "  adapt_from_contact: true\n  contact_threshold: 0.1\n"
                                    "  x_start: -0.002\n  force: {desired: 5.0}\n");
  test::write_bytes(dir.path() / "server.yaml", server);
  test::write_bytes(dir.path() / "cell.yaml", cell);
  const int status = run_against_server(dir.path(), "server.yaml", "cell.yaml");
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << run << test::read_text(dir.path() / "server.txt");
  EXPECT_TRUE(test::has_all(run, {"config / dpavic over UDP", "cycles 2000", "fault none"})) << run;
  const std::string json = test::read_text(dir.path() / "out" / "stats.json");
  EXPECT_NEAR(json_number(json, "f_measured_final_mean_N"), 5.0, 0.3) << json;
}

// `run` killed with SIGKILL in the middle of a run leaves a valid trace.csv up to its last flush
// (every 100 ms): the header, then only whole lines of every column, cycles counting up from 0
TEST(CliRuntime, KilledRunLeavesAValidTrace) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "loop.yaml", config(10.0));
  const std::string exe = quote(test::exe());
  const std::string script = "cd " + quote(dir.path().string()) + " && (" + exe +
                             " sim-server loop.yaml >server.txt 2>&1 & s=$!; " + exe +
                             " run loop.yaml >run.txt 2>&1 & r=$!; sleep 2; kill -9 $r; wait $r; wait $s; exit 0)";
  ASSERT_EQ(std::system(script.c_str()), 0);
  const std::string text = test::read_text(dir.path() / "out" / "trace.csv");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const auto lines = test::lines_of(text);
  EXPECT_EQ(lines[0].rfind("cycle,t,f_desired,f_reference,f_measured,f_contact,", 0), 0u);
  const auto fields = std::count(lines[0].begin(), lines[0].end(), ',');
  ASSERT_GT(lines.size(), 500u);    // about 1.5 s of cycles flushed before the kill
  ASSERT_LT(lines.size(), 10001u);  // the run did not finish
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(std::count(lines[i].begin(), lines[i].end(), ','), fields) << i << ": " << lines[i];
    ASSERT_EQ(lines[i].rfind(std::to_string(i - 1) + ",", 0), 0u) << lines[i];
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "stats.json"));
}

// a config with an unknown key, or a force limit past the sensor's 200 N, is refused by name
TEST(CliRuntime, BadConfigIsRefused) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "a.yaml", config(1.0) + "  force_limt: 10\n");
  auto r = test::run_grindforce(dir.path(), dir.path(), "run a.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("safety.force_limt"), std::string::npos) << r.err;
  test::write_bytes(dir.path() / "b.yaml", config(1.0) + "  force_limit: 500\n");
  r = test::run_grindforce(dir.path(), dir.path(), "sim-server b.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("safety.force_limit"), std::string::npos) << r.err;
  std::string named = test::replaced(config(1.0), "startup_timeout: 20", "startup_timeout: 0.1");
  named.replace(named.find("  remote: 127.0.0.1:"), 20, "  remote: localhost #");
  test::write_bytes(dir.path() / "c.yaml", named);
  r = test::run_grindforce(dir.path(), dir.path(), "run c.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("key 'sensor.remote': 'localhost' is not ADDRESS:PORT"), std::string::npos) << r.err;
  test::write_bytes(dir.path() / "d.yaml", config(1.0, "ati", "grindforce"));
  r = test::run_grindforce(dir.path(), dir.path(), "run d.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("key 'sensor.protocol': 'ati' is not one of grindforce, ati-rdt"), std::string::npos) << r.err;
  test::write_bytes(dir.path() / "e.yaml",
                    test::replaced(config(1.0, "grindforce", "kuka-rsi"), "kuka-rsi", "kuka-rsi\n  command: pose"));
  r = test::run_grindforce(dir.path(), dir.path(), "run e.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("key 'robot.command': pose is not available with kuka-rsi"), std::string::npos) << r.err;
}

// configs/cell.yaml with `x_start: 0.5` once commanded half a metre into the part at once (1074 N
// against the sim-server before force_limit tripped); now `run` refuses it before binding a socket,
// naming the key, the value and the tolerance, and so does a desired force above the force limit
TEST(CliRuntime, CellConfigStartingInsideThePartIsRefused) {
  test::TempDir dir("gf-cli-runtime-");
  const std::string cell = test::read_text(std::filesystem::path(GRINDFORCE_SOURCE_DIR) / "configs" / "cell.yaml");
  test::write_bytes(dir.path() / "inside.yaml", test::replaced(cell, "x_start: -0.002371", "x_start: 0.5"));
  auto r = test::run_grindforce(dir.path(), dir.path(), "run inside.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(test::has_all(r.err, {"inside.yaml", "control.x_start", "0.5 m is inside the workpiece",
                                    "safety.start_tolerance = 0.0005 m"}))
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "cell" / "trace.csv"));
  test::write_bytes(dir.path() / "force.yaml", test::replaced(cell, "force: {desired: 5.0}", "force: {desired: 80.0}"));
  r = test::run_grindforce(dir.path(), dir.path(), "run force.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(test::has_all(r.err, {"control.force.desired: 80 N is not below safety.force_limit = 50 N"})) << r.err;
}

// `run /dev/zero` and `sim-server /dev/zero` once read until std::bad_alloc; a config that is not a
// regular file, or larger than 1 MiB, is refused at once naming it
TEST(CliRuntime, ConfigThatIsADeviceOrHugeIsRefused) {
  test::TempDir dir("gf-cli-runtime-");
  for (const char* command : {"run", "sim-server"}) {
    const auto r = test::run_grindforce(dir.path(), dir.path(), std::string(command) + " /dev/zero");
    EXPECT_EQ(r.code, 1);
    EXPECT_TRUE(test::has_all(r.err, {"/dev/zero", "not a regular file"})) << r.err;
  }
  test::write_bytes(dir.path() / "huge.yaml", "# " + std::string(std::size_t{2} << 20, 'x') + "\n" + config(1.0));
  const auto r = test::run_grindforce(dir.path(), dir.path(), "run huge.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(test::has_all(r.err, {"huge.yaml", "1048576"})) << r.err;
}

// tune's tuned.yaml on a cell's config: `run --set-file tuned.yaml` takes controllers.NAME.KEY as
// control.KEY and runs it against the sim-server; a key the config does not have is refused naming
// the file and line, before anything moves
TEST(CliRuntime, RunTakesTunesTunedYaml) {
  test::TempDir dir("gf-cli-runtime-");
  const std::string ports = config(1.0);
  std::string cell = test::read_text(std::filesystem::path(GRINDFORCE_SOURCE_DIR) / "configs" / "cell.yaml");
  // the cell on this test's ports, for 1 s, not pinned
  for (const char* key : {"sensor:", "robot:"}) {
    const auto from = ports.find(key);
    const auto local = ports.find("local: ", from), remote = ports.find("remote: ", from);
    const auto cell_at = cell.find(key);
    const auto cell_local = cell.find("local: ", cell_at), cell_remote = cell.find("remote: ", cell_at);
    cell.replace(cell_remote + 8, 15, ports.substr(remote + 8, 15));
    cell.replace(cell_local + 7, 15, ports.substr(local + 7, 15));
  }
  cell = test::replaced(cell, "duration: 10.0", "duration: 1.0");
  cell = test::replaced(cell, "  cpu: 1 ", "  cpu: -1 ");
  cell = test::replaced(cell, "  writer_cpu: 0 ", "  writer_cpu: -1 ");
  // a loaded machine's stalls: the margins of config()
  cell = test::replaced(cell, "sensor_timeout_ms: 20.0 ", "sensor_timeout_ms: 100.0");
  cell = test::replaced(cell, "robot_timeout_ms: 100.0 ", "robot_timeout_ms: 200.0");
  cell = test::replaced(cell, "deadline_miss_budget: 50 ", "deadline_miss_budget: 1000000");
  test::write_bytes(dir.path() / "cell.yaml", cell);
  test::write_bytes(dir.path() / "tuned.yaml",
                    "# from tune\ncontrollers.dpavic_tuned.b: 6.0\ncontrollers.dpavic_tuned.kp: 0.35\n");
  const int status = run_against_server(dir.path(), "cell.yaml", "cell.yaml --set-file tuned.yaml");
  const std::string run = test::read_text(dir.path() / "run.txt");
  EXPECT_EQ(WEXITSTATUS(status), 0) << run;
  EXPECT_NE(run.find("fault none"), std::string::npos) << run;
  test::write_bytes(dir.path() / "bad.yaml", "controllers.dpavic_tuned.b: 6.0\ncontrollers.dpavic_tuned.bogus: 1\n");
  const auto r = test::run_grindforce(dir.path(), dir.path(), "run cell.yaml --set-file bad.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(test::has_all(r.err, {"bad.yaml:2: key 'control.bogus'", "no such key"})) << r.err;
}

// `sim-server` and `run` in `dir` as run_against_server, with `signal` sent to run after `after`
// seconds; run's exit status
int signal_run(const std::filesystem::path& dir, const std::string& signal, const std::string& after) {
  const std::string exe = quote(test::exe());
  const std::string script = "cd " + quote(dir.string()) + " && (" + exe +
                             " sim-server loop.yaml >server.txt 2>&1 & s=$!; " + exe +
                             " run loop.yaml >run.txt 2>&1 & r=$!; sleep " + after + "; kill -" + signal +
                             " $r; wait $r; code=$?; wait $s; exit $code)";
  return std::system(script.c_str());
}

// SIGINT or SIGTERM in contact: run retracts by retract_distance (rate-limited, as after a fault),
// then stops; 128 + the signal; stats.json says interrupted; the trace ends retracted
TEST(CliRuntime, SignalRetractsThenStops) {
  for (const auto& [signal, code] : {std::pair{"INT", 130}, std::pair{"TERM", 143}}) {
    test::TempDir dir("gf-cli-runtime-");
    test::write_bytes(dir.path() / "loop.yaml", config(10.0));
    const int status = signal_run(dir.path(), signal, "1.5");
    const std::string run = test::read_text(dir.path() / "run.txt");
    ASSERT_TRUE(WIFEXITED(status)) << run;
    EXPECT_EQ(WEXITSTATUS(status), code) << run;
    EXPECT_TRUE(test::has_all(run, {"interrupted by signal", "retracted, then stopped"})) << run;
    const std::string json = test::read_text(dir.path() / "out" / "stats.json");
    EXPECT_NE(json.find("\"interrupted\": true"), std::string::npos) << json;
    EXPECT_NE(json.find("\"fault\": \"interrupted\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"final_state\": \"retract\""), std::string::npos) << json;
    // the trace: force control, then a retract of 10 mm from where the stop came
    const auto lines = test::lines_of(test::read_text(dir.path() / "out" / "trace.csv"));
    ASSERT_GT(lines.size(), 1000u);
    EXPECT_LT(lines.size(), 9000u);
    const auto column = [](const std::string& line, int index) {
      std::size_t at = 0;
      for (int comma = 0; comma < index; ++comma) at = line.find(',', at) + 1;
      return line.substr(at, line.find(',', at) - at);
    };
    // the columns by the header's names
    const auto index_of = [&](const std::string& name) {
      int i = 0;
      while (i < 32 && column(lines[0], i) != name) ++i;
      return i;
    };
    const int state = index_of("state"), x_command = index_of("x_command");
    ASSERT_LT(state, 32) << lines[0];
    std::size_t first = 0;
    while (first < lines.size() && column(lines[first], state) != "retract") ++first;
    ASSERT_LT(first, lines.size());
    const double x_stop = std::stod(column(lines[first - 1], x_command));
    EXPECT_EQ(column(lines.back(), state), "retract");
    EXPECT_NEAR(std::stod(column(lines.back(), x_command)), x_stop - 0.01, 1e-4) << lines.back();
  }
}

// SIGINT while waiting for the hardware stops at once (not after the 20 s startup timeout)
TEST(CliRuntime, SignalDuringStartupStopsAtOnce) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "a.yaml", config(1.0));
  const std::string exe = quote(test::exe());
  const std::string script = "cd " + quote(dir.path().string()) + " && (" + exe +
                             " run a.yaml >run.txt 2>&1 & r=$!; sleep 0.5; kill -INT $r; wait $r)";
  const int status = std::system(script.c_str());
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status)) << run;
  EXPECT_EQ(WEXITSTATUS(status), 130) << run;
  EXPECT_NE(run.find("interrupted while waiting for the hardware"), std::string::npos) << run;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "stats.json"));
}

// a trace.csv that is a link (here to /dev/full) is refused naming it, before the loop starts
// (no output that is not a regular file is replaced); nothing is said to be written
TEST(CliRuntime, TraceOnAFullDeviceIsRefused) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "loop.yaml", test::replaced(config(1.0), "max_duration: 60", "max_duration: 2"));
  std::filesystem::create_directories(dir.path() / "out");
  std::filesystem::create_symlink("/dev/full", dir.path() / "out" / "trace.csv");
  const int status = run_against_server(dir.path(), "loop.yaml", "loop.yaml");
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status)) << run;
  EXPECT_EQ(WEXITSTATUS(status), 1) << run;
  EXPECT_TRUE(test::has_all(run, {"out/trace.csv: not a regular file; refusing to replace it"})) << run;
  EXPECT_EQ(run.find("wrote"), std::string::npos) << run;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "stats.json"));
}

// the disk fills in the middle of a run (a file-size limit of 32 kB): the run goes on to its end,
// then reports the trace's failure by name with the lines written, says nothing was written of
// it, records the error in stats.json, and exits 1
TEST(CliRuntime, TraceWriteErrorMidRunIsReported) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "loop.yaml", config(2.0));
  const int status = run_against_server(dir.path(), "loop.yaml", "loop.yaml", "trap '' XFSZ; ulimit -f 64; ");
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status)) << run;
  EXPECT_EQ(WEXITSTATUS(status), 1) << run;
  EXPECT_TRUE(test::has_all(run, {"trace.csv: write failed after", "not written): File too large", "cycles 2000"}))
      << run;
  EXPECT_EQ(run.find("wrote out/trace.csv"), std::string::npos) << run;
  EXPECT_NE(run.find("wrote out/stats.json"), std::string::npos) << run;
  const std::string json = test::read_text(dir.path() / "out" / "stats.json");
  EXPECT_NE(json.find("\"log_error\": \"out/trace.csv: write failed after"), std::string::npos) << json;
  // what was written is whole lines
  const std::string trace = test::read_text(dir.path() / "out" / "trace.csv");
  ASSERT_FALSE(trace.empty());
  EXPECT_EQ(trace.back(), '\n');
}

// stats.json is written whole or not at all: its staging file failing (a directory, put where the
// run stages it: a link there would be replaced, not followed) leaves no stats.json, names it, and
// exits 1; the trace is written
TEST(CliRuntime, StatsWriteErrorLeavesNoStats) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "loop.yaml", config(1.0));
  std::filesystem::create_directories(dir.path() / "out");
  const int status = run_against_server(dir.path(), "loop.yaml", "loop.yaml", "",
                                        "sh -c 'mkdir out/stats.json.tmp-$$ && exec \"$0\" run loop.yaml' ");
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status)) << run;
  EXPECT_EQ(WEXITSTATUS(status), 1) << run;
  EXPECT_NE(run.find("out/stats.json: cannot create the file"), std::string::npos) << run;
  EXPECT_EQ(run.find("wrote out/stats.json"), std::string::npos) << run;
  EXPECT_NE(run.find("wrote out/trace.csv"), std::string::npos) << run;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "stats.json"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path() / "out"), {}), 3);  // and the directory
}

// a run removes the previous run's stats.json before it starts: a run that never ran leaves none
TEST(CliRuntime, PreviousStatsAreRemoved) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "a.yaml", test::replaced(config(1.0), "startup_timeout: 20", "startup_timeout: 0.3"));
  std::filesystem::create_directories(dir.path() / "out");
  test::write_bytes(dir.path() / "out" / "stats.json", "{\"cycles\": 123}\n");
  const auto r = test::run_grindforce(dir.path(), dir.path(), "run a.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no wrench from"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "stats.json"));
}

// two runs into one output directory: the second refuses at once (run.lock), naming the holder
TEST(CliRuntime, SecondRunIntoTheSameDirectoryRefuses) {
  test::TempDir dir("gf-cli-runtime-");
  test::write_bytes(dir.path() / "a.yaml", test::replaced(config(1.0), "startup_timeout: 20", "startup_timeout: 3"));
  const std::string exe = quote(test::exe());
  const std::string script = "cd " + quote(dir.path().string()) + " && (" + exe +
                             " run a.yaml >first.txt 2>&1 & f=$!; sleep 0.5; " + exe +
                             " run a.yaml >second.txt 2>&1; code=$?; echo \"pid $f\" >pid.txt; wait $f; exit $code)";
  const int status = std::system(script.c_str());
  const std::string second = test::read_text(dir.path() / "second.txt");
  ASSERT_TRUE(WIFEXITED(status)) << second;
  EXPECT_EQ(WEXITSTATUS(status), 1) << second;
  const std::string pid = test::read_text(dir.path() / "pid.txt");
  EXPECT_TRUE(test::has_all(second, {"out/run.lock: held by " + pid.substr(0, pid.size() - 1),
                                     "another run is writing into out"}))
      << second;
  EXPECT_EQ(second.find("no wrench"), std::string::npos) << second;
  EXPECT_NE(test::read_text(dir.path() / "first.txt").find("no wrench from"), std::string::npos);
}

// with no server, run gives up after the startup timeout with a message naming the address
TEST(CliRuntime, NoServerTimesOut) {
  test::TempDir dir("gf-cli-runtime-");
  std::string c = config(1.0);
  c = test::replaced(c, "startup_timeout: 20", "startup_timeout: 0.3");
  test::write_bytes(dir.path() / "a.yaml", c);
  const auto r = test::run_grindforce(dir.path(), dir.path(), "run a.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no wrench from 127.0.0.1:"), std::string::npos) << r.err;
}

// `sim-server SERVER` in the background, then `run ARGS` in `dir` with its stdout and stderr on a
// pseudo terminal (forkpty); what the terminal showed, and run's exit status in `status`
std::string run_on_a_terminal(const std::filesystem::path& dir, const std::string& server,
                              const std::vector<std::string>& args, int& status) {
  const std::string exe = test::exe();
  // the server, its output in server.txt
  const pid_t server_pid = ::fork();
  if (server_pid == 0) {
    const int out = ::open((dir / "server.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execl(exe.c_str(), exe.c_str(), "sim-server", (dir / server).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // run on the terminal's slave side
  int master = -1;
  const pid_t run_pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (run_pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>("run")};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  // everything the terminal shows until run closes it (EIO), for at most 60 s
  std::string shown;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{master, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) break;
    shown.append(buffer, static_cast<std::size_t>(n));
  }
  if (std::chrono::steady_clock::now() >= deadline) ::kill(run_pid, SIGKILL);
  ::close(master);
  ::waitpid(run_pid, &status, 0);
  int server_status = 0;
  ::waitpid(server_pid, &server_status, 0);
  return shown;
}

// the status lines in what a terminal showed: "f FORCE N (f_d 5.000 N)  STATE  faults ..." with a
// finite force and the supervisor's state
std::vector<std::string> status_lines(const std::string& shown) {
  static const std::regex line(R"(f +(-?[0-9]+\.[0-9]+) N \(f_d 5\.000 N\)  (active|hold|retract)  faults [0-9]+)");
  std::vector<std::string> found;
  for (auto it = std::sregex_iterator(shown.begin(), shown.end(), line); it != std::sregex_iterator(); ++it)
    found.push_back(it->str());
  return found;
}

// on a terminal, `run` shows its status line a few times a second (2 s: about 9 of them), each
// with a force and the state, rewritten in place with '\r', and cleared before the statistics
TEST(CliRuntime, RunShowsAStatusLineOnATerminal) {
  test::TempDir dir("gf-cli-status-");
  test::write_bytes(dir.path() / "loop.yaml", config(2.0));
  int status = -1;
  const std::string shown = run_on_a_terminal(dir.path(), "loop.yaml", {"loop.yaml"}, status);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << shown << test::read_text(dir.path() / "server.txt");
  const std::vector<std::string> lines = status_lines(shown);
  EXPECT_GE(lines.size(), 2u) << shown;
  EXPECT_LE(lines.size(), 20u) << shown;
  EXPECT_NE(shown.find("\rf "), std::string::npos) << shown;
  EXPECT_NE(shown.find("s left"), std::string::npos) << shown;
  // the last status line cleared (spaces over it, back to the line's start), then the statistics
  const std::size_t stats = shown.find("paper-6.1-flat / dpavic over UDP");
  ASSERT_NE(stats, std::string::npos) << shown;
  EXPECT_TRUE(std::regex_search(shown.substr(0, stats), std::regex(R"(s left\r {20,}\r$)"))) << shown;
  EXPECT_EQ(shown.find("s left", stats), std::string::npos) << shown;
  EXPECT_TRUE(test::has_all(shown, {"cycles 2000", "fault none"})) << shown;
}

// `--no-status` on a terminal shows no status line; the statistics are as without a terminal
TEST(CliRuntime, NoStatusFlagShowsNoStatusLine) {
  test::TempDir dir("gf-cli-status-");
  test::write_bytes(dir.path() / "loop.yaml", config(1.0));
  int status = -1;
  const std::string shown = run_on_a_terminal(dir.path(), "loop.yaml", {"loop.yaml", "--no-status"}, status);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << shown << test::read_text(dir.path() / "server.txt");
  EXPECT_TRUE(status_lines(shown).empty()) << shown;
  EXPECT_EQ(shown.find("s left"), std::string::npos) << shown;
  EXPECT_TRUE(test::has_all(shown, {"cycles 1000", "fault none"})) << shown;
}

// with stdout and stderr to a file (no terminal), no status line and no '\r' reach the output
TEST(CliRuntime, NoStatusLineWithoutATerminal) {
  test::TempDir dir("gf-cli-status-");
  test::write_bytes(dir.path() / "loop.yaml", config(1.0));
  const int status = run_against_server(dir.path(), "loop.yaml", "loop.yaml");
  const std::string run = test::read_text(dir.path() / "run.txt");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << run << test::read_text(dir.path() / "server.txt");
  EXPECT_TRUE(status_lines(run).empty()) << run;
  EXPECT_EQ(run.find('\r'), std::string::npos) << run;
  EXPECT_EQ(run.find("s left"), std::string::npos) << run;
  EXPECT_TRUE(test::has_all(run, {"cycles 1000", "fault none"})) << run;
}

}  // namespace
}  // namespace grindforce
