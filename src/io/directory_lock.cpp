#include "grindforce/io/directory_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "grindforce/io/output_batch.hpp"

namespace grindforce::io {

DirectoryLock::DirectoryLock(const std::filesystem::path& dir, const char* name) {
  // the file, never through a symbolic link nor into a device or FIFO (O_NONBLOCK: opening one never waits)
  const std::filesystem::path path = dir / name;
  const std::string refused = path.string() + ": not a regular file; refusing to replace it";
  refuse_non_regular(path);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
  if (fd_ < 0 && (errno == ELOOP || errno == EISDIR)) throw std::runtime_error(refused);
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot create the lock file: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(refused);
  }
  // then the lock without waiting: a second run is refused, not queued
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    std::array<char, 32> pid{};
    const ssize_t n = ::pread(fd_, pid.data(), pid.size() - 1, 0);
    ::close(fd_);
    fd_ = -1;
    const std::string holder = n > 0 ? " by pid " + std::string(pid.data(), static_cast<std::size_t>(n)) : "";
    if (e == EWOULDBLOCK)
      throw std::runtime_error(path.string() + ": held" + holder + ": another run is writing into " + dir.string());
    throw std::runtime_error(path.string() + ": cannot lock: " + std::strerror(e));
  }
  // the holder's pid, for the message a second run gives
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0) static_cast<void>(::pwrite(fd_, pid.data(), pid.size(), 0));
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace grindforce::io
