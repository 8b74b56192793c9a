#include "grindforce/io/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

namespace grindforce::io {
namespace {

// "a directory", "a character device", ... for a file's type from stat()
std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// "1048576 bytes (1 MiB)" for a size, or just the bytes when not a whole number of MiB
std::string bytes_text(std::uintmax_t bytes) {
  std::string out = std::to_string(bytes) + " bytes";
  if (bytes >= kMiB && bytes % kMiB == 0) out += " (" + std::to_string(bytes / kMiB) + " MiB)";
  return out;
}

// the refusal of a file above the limit: its size when known, else that it holds more
std::invalid_argument too_large(const std::string& head, std::string_view what, std::optional<std::uintmax_t> size,
                                std::size_t max_bytes) {
  const std::string limit = "the limit of " + bytes_text(max_bytes);
  return std::invalid_argument(
      head + "the " + std::string(what) +
      (size ? " is " + bytes_text(*size) + ", more than " + limit : " holds more than " + limit));
}

// closes a descriptor when the read ends, however it ends
struct Fd {
  int fd{-1};
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes, std::string_view what) {
  const std::string head = path.string() + ": ";
  const std::string name(what);
  // its type before opening it: opening a device or a FIFO may itself have effects
  struct stat before {};
  if (::stat(path.c_str(), &before) != 0)
    throw std::invalid_argument(head + "cannot read the " + name + ": " + std::strerror(errno));
  if (!S_ISREG(before.st_mode))
    throw std::invalid_argument(head + "the " + name + " is " + kind_of(before.st_mode) + ", not a regular file");
  if (static_cast<std::uintmax_t>(before.st_size) > max_bytes)
    throw too_large(head, what, static_cast<std::uintmax_t>(before.st_size), max_bytes);
  // opened without blocking, and checked again: the path may have changed in between
  Fd file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (file.fd < 0) throw std::invalid_argument(head + "cannot read the " + name + ": " + std::strerror(errno));
  struct stat opened {};
  if (::fstat(file.fd, &opened) != 0)
    throw std::invalid_argument(head + "cannot read the " + name + ": " + std::strerror(errno));
  if (!S_ISREG(opened.st_mode))
    throw std::invalid_argument(head + "the " + name + " is " + kind_of(opened.st_mode) + ", not a regular file");
  // at most one byte past the limit, whatever size the file claims
  const auto claimed = static_cast<std::size_t>(opened.st_size);
  std::string text(std::min(claimed, max_bytes), '\0');
  std::size_t got = 0;
  char probe = 0;
  for (;;) {
    const bool past_limit = got == max_bytes;
    if (!past_limit && got == text.size()) text.resize(std::min(max_bytes, text.size() + 64 * 1024));
    char* into = past_limit ? &probe : text.data() + got;
    const std::size_t room = past_limit ? 1 : text.size() - got;
    const ::ssize_t n = ::read(file.fd, into, room);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::invalid_argument(head + "read error in the " + name + ": " + std::strerror(errno));
    if (n == 0) break;
    if (past_limit) throw too_large(head, what, std::nullopt, max_bytes);
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace grindforce::io
