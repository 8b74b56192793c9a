#pragma once
//! \file directory_lock.hpp
//! \brief One writer per output directory: an exclusive lock file that a second process is refused.

#include <filesystem>

namespace grindforce::io {

//! Holds `DIR/<name>` locked (flock, exclusive) while it lives. The kernel releases the lock when
//! the process ends however it ends (even by SIGKILL), so a stale file never blocks a later run;
//! the file itself stays, holding the pid of the last holder.
class DirectoryLock {
 public:
  //! Creates and locks `dir / name`; throws std::runtime_error naming the file (and the holder's
  //! pid, when it wrote one) when another process holds it, or when it cannot be created; and
  //! "PATH: not a regular file; refusing to replace it" when it exists as a symbolic link (never
  //! followed), a device, a FIFO or a directory.
  explicit DirectoryLock(const std::filesystem::path& dir, const char* name = "run.lock");
  //! Releases the lock.
  ~DirectoryLock();
  //! Not copyable.
  DirectoryLock(const DirectoryLock&) = delete;
  //! Not assignable.
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_{-1};
};

}  // namespace grindforce::io
