// read_text_file(): the one bounded read of every file a user names
#include "grindforce/io/text_file.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "support/test_support.hpp"

namespace {

using grindforce::io::read_text_file;
namespace fs = std::filesystem;

// the message read_text_file() throws for `path`, or "" when it reads
std::string refusal(const fs::path& path, std::size_t max_bytes, std::string_view what = "override file") {
  try {
    read_text_file(path, max_bytes, what);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TextFile, ReadsARegularFileExactly) {
  grindforce::test::TempDir dir("gf-text-");
  const std::string bytes = std::string("a: 1\r\n\0b: 2\n", 13);
  grindforce::test::write_bytes(dir.path() / "f.yaml", bytes);
  EXPECT_EQ(read_text_file(dir.path() / "f.yaml", 1024, "override file"), bytes);
}

TEST(TextFile, ReadsAnEmptyFileAsEmpty) {
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "empty", "");
  EXPECT_EQ(read_text_file(dir.path() / "empty", 1024, "override file"), "");
}

TEST(TextFile, ReadsAFileOfExactlyTheLimit) {
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "f", std::string(100, 'x'));
  EXPECT_EQ(read_text_file(dir.path() / "f", 100, "config").size(), 100u);
}

TEST(TextFile, RefusesAFileOneByteAboveTheLimit) {
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "f", std::string(101, 'x'));
  EXPECT_EQ(refusal(dir.path() / "f", 100, "config"),
            (dir.path() / "f").string() + ": the config is 101 bytes, more than the limit of 100 bytes");
}

TEST(TextFile, NamesTheLimitInMiB) {
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "f", std::string(grindforce::io::kMiB + 1, 'x'));
  const std::string m = refusal(dir.path() / "f", grindforce::io::kMiB);
  EXPECT_NE(m.find("is 1048577 bytes, more than the limit of 1048576 bytes (1 MiB)"), std::string::npos) << m;
}

TEST(TextFile, RefusesDevZeroWithoutReadingIt) {
  const std::string m = refusal("/dev/zero", grindforce::io::kMiB);
  EXPECT_EQ(m, "/dev/zero: the override file is a character device, not a regular file");
}

TEST(TextFile, RefusesADirectory) {
  grindforce::test::TempDir dir("gf-text-");
  EXPECT_EQ(refusal(dir.path(), 1024), dir.path().string() + ": the override file is a directory, not a regular file");
}

TEST(TextFile, RefusesAFifoWithoutBlocking) {
  grindforce::test::TempDir dir("gf-text-");
  const fs::path fifo = dir.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(refusal(fifo, 1024), fifo.string() + ": the override file is a FIFO (named pipe), not a regular file");
}

TEST(TextFile, RefusesASocket) {
  grindforce::test::TempDir dir("gf-text-");
  const fs::path path = dir.path() / "sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(path.string().size(), sizeof addr.sun_path);
  path.string().copy(addr.sun_path, sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  const std::string m = refusal(path, 1024);
  ::close(fd);
  EXPECT_EQ(m, path.string() + ": the override file is a socket, not a regular file");
}

TEST(TextFile, RefusesAMissingFileWithTheReason) {
  grindforce::test::TempDir dir("gf-text-");
  EXPECT_EQ(refusal(dir.path() / "nope.yaml", 1024, "scenario file"),
            (dir.path() / "nope.yaml").string() + ": cannot read the scenario file: No such file or directory");
}

TEST(TextFile, FollowsASymlinkToARegularFile) {
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "real", "k: v\n");
  fs::create_symlink(dir.path() / "real", dir.path() / "link");
  EXPECT_EQ(read_text_file(dir.path() / "link", 1024, "override file"), "k: v\n");
}

TEST(TextFile, RefusesASymlinkToADevice) {
  grindforce::test::TempDir dir("gf-text-");
  fs::create_symlink("/dev/zero", dir.path() / "zero.yaml");
  EXPECT_EQ(refusal(dir.path() / "zero.yaml", 1024),
            (dir.path() / "zero.yaml").string() + ": the override file is a character device, not a regular file");
}

TEST(TextFile, RefusesAnUnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads a file without read permission";
  grindforce::test::TempDir dir("gf-text-");
  grindforce::test::write_bytes(dir.path() / "secret", "k: v\n");
  fs::permissions(dir.path() / "secret", fs::perms::none);
  EXPECT_EQ(refusal(dir.path() / "secret", 1024),
            (dir.path() / "secret").string() + ": cannot read the override file: Permission denied");
}

TEST(TextFile, ReadsAFileWhoseClaimedSizeIsZero) {
  // /proc files say 0 bytes and hold more: the read goes by what arrives, not by what stat() says
  const std::string text = grindforce::io::read_text_file("/proc/self/status", grindforce::io::kMiB, "status");
  EXPECT_NE(text.find("Name:"), std::string::npos);
}

TEST(TextFile, RefusesAFileThatHoldsMoreThanItClaims) {
  const std::string m = refusal("/proc/self/status", 16, "status");
  EXPECT_EQ(m, "/proc/self/status: the status holds more than the limit of 16 bytes");
}

}  // namespace
