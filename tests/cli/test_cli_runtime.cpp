// `grindforce run` against `grindforce sim-server` as two processes on loopback, and the config's checks
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace grindforce {
namespace {

using test::quote;

// a loopback UDP port free right now (bound and released; the kernel does not hand it out again at once)
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

// a config for a short run on four fresh ports, with the protocols given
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
         "\nrealtime:\n  enabled: true\n  require: false\nsim_server:\n  idle_timeout: 0.5\n  max_duration: 60\n";
}

// the number after `"key": ` in a JSON text
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1e300;
  return std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

// `sim-server SERVER` in the background and `run RUN` in `dir` (both YAML files there); the exit
// status of the shell, run's output in run.txt and the server's in server.txt
int run_against_server(const std::filesystem::path& dir, const std::string& server, const std::string& run) {
  const std::string exe = quote(test::exe());
  const std::string script = "cd " + quote(dir.string()) + " && (" + exe + " sim-server " + server +
                             " >server.txt 2>&1 & s=$!; " + exe + " run " + run +
                             " >run.txt 2>&1; r=$?; wait $s; exit $r)";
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
  test::write_bytes(dir.path() / "a.yaml", config(1.0) + "safety:\n  force_limt: 10\n");
  auto r = test::run_grindforce(dir.path(), dir.path(), "run a.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("safety.force_limt"), std::string::npos) << r.err;
  test::write_bytes(dir.path() / "b.yaml", config(1.0) + "safety:\n  force_limit: 500\n");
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

}  // namespace
}  // namespace grindforce
