#pragma once
//! \file output_batch.hpp
//! \brief Files written whole or not at all: staged beside their targets, then renamed into place.
//!
//! The rules every output of grindforce follows:
//! - an existing output that is not a regular file (a device such as /dev/null, a FIFO, a directory,
//!   a symbolic link) is refused, naming its path: "PATH: not a regular file; refusing to replace it";
//! - a staged file is created with O_EXCL | O_NOFOLLOW, so no symbolic link is followed;
//! - the output directory is checked (created when missing, then written to and cleaned with a probe
//!   file) before any long work, by prepare_output_directory();
//! - a staged temporary never outlives its process: on SIGINT, SIGTERM or SIGHUP the registered
//!   temporaries are unlinked (and a registered child such as gnuplot is ended first) by an
//!   async-signal-safe handler, which then exits with 128 + the signal (130, 143, 129). The handler is
//!   installed when the first file is staged, and only for a signal whose disposition is still the
//!   default: a program with handlers of its own (`grindforce run`, Python) keeps them.

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace grindforce::io {

//! Throws std::runtime_error "PATH: not a regular file; refusing to replace it" when `path` exists
//! (as itself: a symbolic link is not followed) and is not a regular file.
void refuse_non_regular(const std::filesystem::path& path);

//! Creates `dir` (and its parents) if needed and checks, before any long work, that the outputs can
//! be written there: it is a directory, a probe file can be created in it (O_EXCL) and removed, and
//! none of `files` (paths inside it) exists as anything but a regular file. Throws std::runtime_error
//! naming the directory or the file and the reason.
void prepare_output_directory(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& files = {});

//! Creates `root / relative` directory by directory, never through a symbolic link: each part of
//! `relative` that exists must be a real directory. Throws std::runtime_error naming the part that
//! is a symbolic link or not a directory, or that cannot be created. `relative` must not leave `root`.
void make_directories_inside(const std::filesystem::path& root, const std::filesystem::path& relative);

//! A temporary registered for removal on SIGINT, SIGTERM and SIGHUP while it lives (see the file's
//! comment); unregistered when destroyed. The path is copied; registration never fails.
class SignalCleanup {
 public:
  //! Registers `temp` (installing the handler on first use).
  explicit SignalCleanup(const std::filesystem::path& temp);
  //! Unregisters it; the file itself is left as it is.
  ~SignalCleanup();
  //! Not copyable.
  SignalCleanup(const SignalCleanup&) = delete;
  //! Not assignable.
  SignalCleanup& operator=(const SignalCleanup&) = delete;

 private:
  std::unique_ptr<std::string> path_;  // stable storage the handler reads
  void* slot_{nullptr};                // the registry's slot holding it
};

//! A child process (gnuplot drawing into staged files) that the signal handler ends (SIGTERM, then
//! waits for it) before it removes the temporaries; unregistered when destroyed.
class SignalChild {
 public:
  //! Registers `pid`.
  explicit SignalChild(pid_t pid);
  //! Unregisters it.
  ~SignalChild();
  //! Not copyable.
  SignalChild(const SignalChild&) = delete;
  //! Not assignable.
  SignalChild& operator=(const SignalChild&) = delete;

 private:
  int slot_{-1};
};

//! A file being written into its staged temporary (OutputBatch::open), by one thread at a time,
//! in pieces as they become ready; it takes its target's place at the batch's commit(), once closed.
class StagedFile {
 public:
  //! Not copyable.
  StagedFile(const StagedFile&) = delete;
  //! Not assignable.
  StagedFile& operator=(const StagedFile&) = delete;
  //! Closes the temporary if it is still open (the batch removes it).
  ~StagedFile();
  //! Appends `content`, retrying short writes; the first failure (an errno) is kept for close() to
  //! report, and nothing is written after it. Never throws, so a thread of its own may write.
  void append(std::string_view content) noexcept;
  //! Puts what was appended on the disk (fsync), keeping a failure for close(); never throws.
  void sync() noexcept;
  //! Syncs what sync() has not and closes the temporary; throws std::runtime_error
  //! "PATH: write failed: REASON" (the target's path) when an append, the sync or the close failed.
  //! A second call does nothing.
  void close();
  //! Whether close() is still to come.
  bool is_open() const noexcept { return fd_ >= 0; }
  //! The bytes appended so far [bytes].
  off_t written_bytes() const noexcept { return written_; }
  //! The bytes a successful sync() has put on the disk so far [bytes].
  off_t synced_bytes() const noexcept { return synced_; }
  //! Whether an append, the sync or the close failed (the batch then refuses to commit).
  bool failed() const noexcept { return error_ != 0; }
  //! The path this file takes at the batch's commit().
  const std::filesystem::path& target() const noexcept { return target_; }

 private:
  friend class OutputBatch;
  //! Takes `fd`, the open temporary of `target`.
  StagedFile(std::filesystem::path target, int fd) noexcept;

  std::filesystem::path target_;  //!< where the file goes at commit
  int fd_{-1};                    //!< the temporary, open until close()
  int error_{0};                  //!< the first failure's errno, 0 while none
  off_t written_{0};              //!< bytes appended [bytes]
  off_t synced_{0};               //!< bytes on the disk, as the last successful sync left them [bytes]
};

//! Files written all together or not at all: each is staged beside its target, then all are
//! renamed into place. A failure before commit() leaves no file behind, and neither does a signal
//! (see the file's comment); commit() blocks SIGINT, SIGTERM and SIGHUP in the calling thread while it
//! renames, so a signal lands before or after the whole batch, never inside it.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  //! Removes staged files that were never committed.
  ~OutputBatch();
  //! Stages `content` for `path`; throws std::runtime_error naming the path if it cannot be written,
  //! is already staged in this batch, or exists as anything but a regular file.
  void add(const std::filesystem::path& path, std::string_view content);
  //! Stages `path` to be written in pieces (StagedFile::append, then close() before commit()); the
  //! file lives as long as the batch. Throws as add() does when the temporary cannot be created.
  StagedFile& open(const std::filesystem::path& path);
  //! Renames every staged file into place; throws std::runtime_error naming the path on failure
  //! (checking first, before any rename, that no target has become anything but a regular file and
  //! that every file open()ed was closed and written without a failure).
  void commit();

 private:
  //! One staged file: its temporary, its target, and its registration for the signal handler.
  struct Staged {
    std::filesystem::path temp;
    std::filesystem::path target;
    std::unique_ptr<SignalCleanup> cleanup;
    std::unique_ptr<StagedFile> file;  // the open temporary, while it is written (open(), add())
  };
  std::vector<Staged> staged_;
};

}  // namespace grindforce::io
