#include "grindforce/runtime/trace_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string_view>

namespace grindforce::runtime {

namespace {

// writes all of `size` bytes to the file descriptor, retrying short writes and interruptions;
// 0, or the errno of the write that failed
int write_all(int fd, const char* text, std::size_t size) noexcept {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, text + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) return EIO;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// the header line
constexpr std::string_view kHeader =
    "cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,x_measured,dx,gamma,period_ns,latency_ns,"
    "state,fault\n";

}  // namespace

TraceWriter::TraceWriter(const std::string& path, std::size_t capacity, std::chrono::milliseconds flush_interval)
    : TraceWriter(path, {}, capacity, flush_interval) {}

TraceWriter::TraceWriter(const std::string& path, std::vector<std::string> phase_names, std::size_t capacity,
                         std::chrono::milliseconds flush_interval)
    : ring_(capacity),
      path_(path),
      phase_names_(std::move(phase_names)),
      pending_(1 << 20),
      flush_interval_(flush_interval) {
  // the file and its header first, so an empty run still leaves a valid CSV; the writer's buffer
  // is sized here, so its thread allocates nothing either
  // never through a symbolic link, nor into a device, FIFO or directory: those are refused before
  // anything is opened (lstat), and again on what was opened (fstat), which is truncated only then
  const std::string refused = path + ": not a regular file; refusing to replace it";
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) throw std::runtime_error(refused);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
  if (fd_ < 0 && (errno == ELOOP || errno == EISDIR)) throw std::runtime_error(refused);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(refused);
  }
  if (::ftruncate(fd_, 0) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path + ": cannot truncate: " + std::strerror(e));
  }
  // the header, with the phase column when there are phases' names
  std::string header(kHeader);
  if (!phase_names_.empty()) header.insert(header.size() - 1, ",phase");
  if (const int e = write_all(fd_, header.data(), header.size()); e != 0) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path + ": cannot write: " + std::strerror(e));
  }
  bytes_ = header.size();
  thread_ = std::thread([this] { drain(); });
}

void TraceWriter::flush(std::size_t size) noexcept {
  // after a failure nothing more is written: a gap in the file would be worse than its end
  if (errno_.load() == 0 && size > 0) {
    if (const int e = write_all(fd_, pending_.data(), size); e != 0) {
      // a short write left part of the buffer: cut the file back to its last whole line
      errno_.store(e);
      static_cast<void>(::ftruncate(fd_, static_cast<off_t>(bytes_)));
    } else {
      bytes_ += size;
    }
  }
  if (errno_.load() == 0) flushed_ += in_buffer_;
  else
    unwritten_.fetch_add(in_buffer_);
  in_buffer_ = 0;
}

std::string TraceWriter::error() const {
  const int e = errno_.load();
  if (e == 0) return {};
  return path_ + ": write failed after " + std::to_string(flushed_) + " lines (" + std::to_string(unwritten_.load()) +
         " not written): " + std::strerror(e);
}

TraceWriter::~TraceWriter() { close(); }

void TraceWriter::close() {
  // stop the thread, which writes what is left, then close the file
  if (thread_.joinable()) {
    stop_.store(true);
    thread_.join();
  }
  // the data on the disk, or the reason it is not (a device that cannot sync is no failure)
  if (fd_ >= 0) {
    if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS && errno_.load() == 0) errno_.store(errno);
    if (::close(fd_) != 0 && errno_.load() == 0) errno_.store(errno);
    fd_ = -1;
  }
}

void TraceWriter::drain() {
  CycleRecord r;
  auto last_flush = std::chrono::steady_clock::now();
  std::array<char, 512> line{};
  std::array<char, 32> contact{};
  std::size_t used = 0;  // bytes of whole lines in pending_ since the last write
  for (;;) {
    // read stop before draining, so nothing pushed before close() is lost
    const bool stopping = stop_.load();
    while (ring_.pop(r)) {
      // an unknown contact force is an empty field
      contact[0] = '\0';
      if (std::isfinite(r.f_contact)) std::snprintf(contact.data(), contact.size(), "%.9g", r.f_contact);
      int n = std::snprintf(line.data(), line.size(),
                            "%llu,%.6f,%.9g,%.9g,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%.*s,%.*s\n",
                            static_cast<unsigned long long>(r.cycle), r.t, r.f_desired, r.f_reference, r.f_measured,
                            contact.data(), r.x_reference, r.x_command, r.x_measured, r.dx, r.gamma,
                            static_cast<long long>(r.period_ns), static_cast<long long>(r.latency_ns),
                            static_cast<int>(to_string(r.state).size()), to_string(r.state).data(),
                            static_cast<int>(to_string(r.fault).size()), to_string(r.fault).data());
      // the phase's name in place of the line's end, when there are phases
      if (!phase_names_.empty() && n > 0 && static_cast<std::size_t>(n) < line.size()) {
        const std::string_view name = r.phase < phase_names_.size() ? std::string_view(phase_names_[r.phase]) : "?";
        n += std::snprintf(line.data() + n - 1, line.size() - static_cast<std::size_t>(n) + 1, ",%.*s\n",
                           static_cast<int>(name.size()), name.data()) -
             1;
        n = std::min(n, static_cast<int>(line.size()) - 1);
      }
      // a full buffer is written first (whole lines still), then the line joins it
      const auto size = static_cast<std::size_t>(std::max(n, 0));
      if (used + size > pending_.size()) {
        flush(used);
        used = 0;
      }
      std::copy_n(line.data(), size, pending_.data() + used);
      used += size;
      ++in_buffer_;
      written_.fetch_add(1);
    }
    // flush regularly, and at the end
    const auto now = std::chrono::steady_clock::now();
    // whole lines only, in one write: a killed process leaves no half line
    if (stopping || now - last_flush >= flush_interval_) {
      flush(used);
      used = 0;
      last_flush = now;
    }
    if (stopping) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace grindforce::runtime
