// helpers the test programs share: per-test temp directories, file bytes, looking into texts, and
// running the grindforce binary as a real process.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "grindforce/sim/scenario.hpp"

namespace grindforce::test {

//! a loopback UDP port free right now (bound and released; the kernel does not hand it out again at
//! once), for a config a test writes
inline int free_port() {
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

//! a directory of its own under the system temp directory, removed with everything in it
//! (named by `prefix`, the test, a counter and the working directory's hash: build trees do not share it)
class TempDir {
 public:
  // makes the directory afresh (a leftover of an earlier run is removed first)
  explicit TempDir(std::string_view prefix) {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            (std::string(prefix) + std::string(info->name()) + "-" + std::to_string(++counter) + "-" +
             std::to_string(std::hash<std::string>{}(std::filesystem::current_path().string())));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  // not copyable: exactly one owner removes the directory
  TempDir(const TempDir&) = delete;
  // not assignable, for the same reason
  TempDir& operator=(const TempDir&) = delete;
  // removes the directory and everything in it, quietly
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  // where the directory is
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// a file's bytes, exactly; throws when it cannot be read
inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// a file's bytes, exactly, or "" when it cannot be read
inline std::string read_text(const std::filesystem::path& path) {
  try {
    return read_bytes(path);
  } catch (const std::runtime_error&) {
    return "";
  }
}

// a file with exactly these bytes; throws when it cannot be written
inline void write_bytes(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// the lines of a text, without their newlines; a text not ending in '\n' keeps its last piece
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

// the comma-separated cells of one line, empty ones included
inline std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

// how many times `needle` occurs in `text`, without overlaps
inline std::size_t count_of(const std::string& text, std::string_view needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

// the text with its one occurrence of `from` replaced by `to`; throws unless it occurs exactly once
inline std::string replaced(std::string text, std::string_view from, std::string_view to) {
  const auto at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::logic_error("expected exactly one '" + std::string(from) + "' in the scenario text");
  text.replace(at, from.size(), to);
  return text;
}

// the 1-based line of the first occurrence of `needle` in `text`; throws when there is none
inline int line_of(const std::string& text, std::string_view needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) throw std::logic_error("'" + std::string(needle) + "' not in the text");
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// a text holds every expected part
inline ::testing::AssertionResult has_all(const std::string& text, std::initializer_list<std::string_view> parts) {
  for (const auto part : parts)
    if (text.find(part) == std::string::npos)
      return ::testing::AssertionFailure() << "'" << part << "' is not in: " << text;
  return ::testing::AssertionSuccess();
}

// the YAML text of a built-in scenario; throws if there is none
inline std::string builtin_text(std::string_view name) {
  const auto text = grindforce::sim::builtin_scenario_text(name);
  if (!text) throw std::logic_error("no built-in scenario " + std::string(name));
  return std::string(*text);
}

// the flat-surface scenario the error cases modify
inline std::string flat_text() { return builtin_text("paper-6.1-flat"); }

// the path of the grindforce binary, from ctest's environment
inline std::string exe() {
  const char* path = std::getenv("GRINDFORCE_EXE");
  if (path == nullptr || *path == '\0') throw std::runtime_error("GRINDFORCE_EXE is not set (ctest sets it)");
  return path;
}

// a word for /bin/sh, single-quoted
inline std::string quote(std::string_view word) {
  std::string out = "'";
  for (const char c : word) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

//! what one run of the binary gave back
struct Outcome {
  int code{-1};
  std::string out;
  std::string err;
};

// runs `PREFIX grindforce ARGS` (shell text) in `cwd`; stdout and stderr pass through files in `scratch`
inline Outcome run_grindforce(const std::filesystem::path& cwd, const std::filesystem::path& scratch,
                              const std::string& args, const std::string& prefix = "") {
  const std::filesystem::path out = scratch / "stdout.txt";
  const std::filesystem::path err = scratch / "stderr.txt";
  const std::string cmd = "cd " + quote(cwd.string()) + " && " + prefix + quote(exe()) + " " + args + " >" +
                          quote(out.string()) + " 2>" + quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  Outcome r;
  r.code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace grindforce::test
