#include "grindforce/io/output_batch.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <pthread.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace grindforce::io {
namespace {

namespace fs = std::filesystem;

// one registered temporary; slots are never freed, only reused, so the handler may walk them at any time
struct Slot {
  std::atomic<bool> claimed{false};
  std::atomic<const char*> path{nullptr};
  Slot* next{nullptr};  // set before the slot is published, never changed after
};

// the registry the handler reads: a list of slots, and the children to end first
std::atomic<Slot*> g_slots{nullptr};
constexpr std::size_t kMaxChildren = 8;
std::array<std::atomic<pid_t>, kMaxChildren> g_children{};
// set by the handler before it reads the registry: an unregistering thread then keeps its path alive
std::atomic<bool> g_cleaning{false};
std::atomic<bool> g_installed{false};

static_assert(std::atomic<const char*>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free &&
                  std::atomic<bool>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

// the signals that remove the temporaries
constexpr std::array<int, 3> kSignals{SIGINT, SIGTERM, SIGHUP};

// the handler: only async-signal-safe calls (kill, waitpid, unlink, _exit) on lock-free atomics
extern "C" void remove_staged_and_exit(int signal) {
  g_cleaning.store(true);
  // a child drawing into staged files ends first, so it creates none after their removal
  for (auto& child : g_children)
    if (const pid_t pid = child.load(); pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  // every staged temporary goes
  for (Slot* s = g_slots.load(); s != nullptr; s = s->next)
    if (const char* p = s->path.load(); p != nullptr) ::unlink(p);
  ::_exit(128 + signal);
}

// installs the handler once, for each signal whose disposition is still the default
void install_handler() {
  if (g_installed.exchange(true)) return;
  for (const int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = remove_staged_and_exit;
    sigemptyset(&sa.sa_mask);
    for (const int other : kSignals) sigaddset(&sa.sa_mask, other);
    ::sigaction(sig, &sa, nullptr);
  }
}

// a free slot of the registry, claimed; a new one when every slot is in use
Slot* claim_slot() {
  for (Slot* s = g_slots.load(); s != nullptr; s = s->next) {
    bool expected = false;
    if (s->claimed.compare_exchange_strong(expected, true)) return s;
  }
  auto* s = new Slot;
  s->claimed.store(true);
  s->next = g_slots.load();
  while (!g_slots.compare_exchange_weak(s->next, s)) {
  }
  return s;
}

// blocks the cleanup's signals in the calling thread while it lives
class SignalBlock {
 public:
  SignalBlock() {
    sigset_t set;
    sigemptyset(&set);
    for (const int sig : kSignals) sigaddset(&set, sig);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t old_{};
};

// writes all of `content`, retrying short writes and interruptions; 0 or the errno
int write_all(int fd, std::string_view content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : EIO;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// creates `path` afresh for writing, following no symbolic link; a leftover of ours (same name) goes first
int create_exclusive(const fs::path& path, mode_t mode) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0 && errno == EEXIST && ::unlink(path.c_str()) == 0)
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  return fd;
}

}  // namespace

void refuse_non_regular(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw std::runtime_error(path.string() + ": not a regular file; refusing to replace it");
}

void prepare_output_directory(const fs::path& dir, const std::vector<fs::path>& files) {
  // a directory, made if missing
  std::error_code ec;
  if (const fs::file_status st = fs::status(dir, ec); fs::exists(st) && !fs::is_directory(st))
    throw std::runtime_error(dir.string() + ": not a directory, so no output can be written into it");
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error(dir.string() + ": cannot create the output directory" + (ec ? ": " + ec.message() : ""));
  // writable: a probe file created exclusively, written, and removed
  const fs::path probe = dir / fmt::format(".grindforce-probe-{}", static_cast<long>(::getpid()));
  const SignalCleanup cleanup(probe);
  const int fd = create_exclusive(probe, 0600);
  if (fd < 0)
    throw std::runtime_error(dir.string() + ": cannot write into the output directory: " + std::strerror(errno));
  const int written = write_all(fd, "-");
  ::close(fd);
  ::unlink(probe.c_str());
  if (written != 0)
    throw std::runtime_error(dir.string() + ": cannot write into the output directory: " + std::strerror(written));
  // no output that would be refused at the end
  for (const auto& f : files) refuse_non_regular(f);
}

void make_directories_inside(const fs::path& root, const fs::path& relative) {
  // only a path that stays inside the root
  const fs::path rel = relative.lexically_normal();
  for (const auto& part : rel)
    if (rel.is_absolute() || part == "..")
      throw std::invalid_argument(relative.string() + ": leaves the output directory " + root.string());
  // part by part: real directories, or made
  fs::path at = root;
  for (const auto& part : rel) {
    if (part.empty() || part == ".") continue;
    at /= part;
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(at, ec);
    if (fs::is_symlink(st)) throw std::runtime_error(at.string() + ": a symbolic link; refusing to write through it");
    if (fs::exists(st) && !fs::is_directory(st))
      throw std::runtime_error(at.string() + ": not a directory, so no output can be written into it");
    if (!fs::exists(st) && !fs::create_directory(at, ec) && ec)
      throw std::runtime_error(at.string() + ": cannot create the directory: " + ec.message());
  }
}

SignalCleanup::SignalCleanup(const fs::path& temp) : path_(std::make_unique<std::string>(temp.string())) {
  // the handler first, then the path it may remove
  install_handler();
  auto* slot = claim_slot();
  slot->path.store(path_->c_str());
  slot_ = slot;
}

SignalCleanup::~SignalCleanup() {
  // unregister; while the handler runs in another thread the path must stay, and the process is ending
  auto* slot = static_cast<Slot*>(slot_);
  slot->path.store(nullptr);
  if (g_cleaning.load())
    for (;;) ::pause();
  slot->claimed.store(false);
}

SignalChild::SignalChild(pid_t pid) {
  // the first free place; a ninth child at once is not ended by the handler
  install_handler();
  for (std::size_t i = 0; i < g_children.size(); ++i) {
    pid_t expected = 0;
    if (g_children[i].compare_exchange_strong(expected, pid)) {
      slot_ = static_cast<int>(i);
      return;
    }
  }
}

SignalChild::~SignalChild() {
  if (slot_ >= 0) g_children[static_cast<std::size_t>(slot_)].store(0);
}

StagedFile::StagedFile(fs::path target, int fd) noexcept : target_(std::move(target)), fd_(fd) {}

StagedFile::~StagedFile() {
  if (fd_ >= 0) ::close(fd_);
}

void StagedFile::append(std::string_view content) noexcept {
  // after a failure nothing more: the file is refused at close()
  if (error_ != 0 || fd_ < 0 || content.empty()) return;
  error_ = write_all(fd_, content);
#if defined(SYNC_FILE_RANGE_WRITE)
  // the disk write of this piece started now, so that sync() waits only for the last ones (a hint:
  // where the file system refuses it, sync() still writes everything and reports what fails)
  if (error_ == 0) (void)::sync_file_range(fd_, written_, static_cast<off_t>(content.size()), SYNC_FILE_RANGE_WRITE);
#endif
  written_ += static_cast<off_t>(content.size());
}

void StagedFile::sync() noexcept {
  if (error_ != 0 || fd_ < 0 || synced_ == written_) return;
  if (::fsync(fd_) != 0) error_ = errno;
  else
    synced_ = written_;
}

void StagedFile::close() {
  // the content on the disk, the descriptor closed, and any failure on the way reported
  if (fd_ < 0) return;
  sync();
  if (::close(fd_) != 0 && error_ == 0) error_ = errno;
  fd_ = -1;
  if (error_ != 0) throw std::runtime_error(target_.string() + ": write failed: " + std::strerror(error_));
}

OutputBatch::~OutputBatch() {
  // the descriptors first, then the temporaries
  for (auto& s : staged_) {
    s.file.reset();
    ::unlink(s.temp.c_str());
  }
}

StagedFile& OutputBatch::open(const fs::path& path) {
  // one target, one content, and never one that is not a regular file
  for (const auto& s : staged_)
    if (s.target == path) throw std::runtime_error(path.string() + ": staged twice in one batch");
  refuse_non_regular(path);
  // stage beside the target, so the final rename stays on one file system; registered before it exists
  const fs::path temp = path.string() + fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  auto cleanup = std::make_unique<SignalCleanup>(temp);
  const int fd = create_exclusive(temp, 0666);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot create the file: " + std::strerror(errno));
  auto file = std::unique_ptr<StagedFile>(new StagedFile(path, fd));
  StagedFile& staged = *file;
  staged_.push_back({temp, path, std::move(cleanup), std::move(file)});
  return staged;
}

void OutputBatch::add(const fs::path& path, std::string_view content) {
  // the content, on the disk
  StagedFile& file = open(path);
  file.append(content);
  file.close();
}

void OutputBatch::commit() {
  // refuse before the first rename what would make a later one fail, or replace what is not ours
  for (const auto& s : staged_) {
    if (s.file->is_open())
      throw std::runtime_error(s.target.string() + ": still being written; nothing was moved into place");
    if (s.file->failed())
      throw std::runtime_error(s.target.string() + ": its write failed; nothing was moved into place");
    std::error_code ec;
    if (fs::is_directory(fs::symlink_status(s.target, ec)))
      throw std::runtime_error(s.target.string() + ": is a directory; nothing was written");
    refuse_non_regular(s.target);
  }
  // the renames, with the signals held until the whole batch is in place
  const SignalBlock block;
  for (const auto& s : staged_) {
    std::error_code ec;
    fs::rename(s.temp, s.target, ec);
    if (ec) throw std::runtime_error(s.target.string() + ": cannot move into place: " + ec.message());
  }
  staged_.clear();
}

}  // namespace grindforce::io
