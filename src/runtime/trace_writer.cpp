#include "grindforce/runtime/trace_writer.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace grindforce::runtime {

TraceWriter::TraceWriter(const std::string& path, std::size_t capacity, std::chrono::milliseconds flush_interval)
    : ring_(capacity), flush_interval_(flush_interval) {
  // the file and its header first, so an empty run still leaves a valid CSV
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs("cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma,period_ns,latency_ns,state,fault\n",
             file_);
  std::fflush(file_);
  thread_ = std::thread([this] { drain(); });
}

TraceWriter::~TraceWriter() { close(); }

void TraceWriter::close() {
  // stop the thread, which writes what is left, then close the file
  if (thread_.joinable()) {
    stop_.store(true);
    thread_.join();
  }
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

void TraceWriter::drain() {
  CycleRecord r;
  auto last_flush = std::chrono::steady_clock::now();
  std::array<char, 512> line{};
  std::array<char, 32> contact{};
  for (;;) {
    // read stop before draining, so nothing pushed before close() is lost
    const bool stopping = stop_.load();
    while (ring_.pop(r)) {
      // an unknown contact force is an empty field
      contact[0] = '\0';
      if (std::isfinite(r.f_contact)) std::snprintf(contact.data(), contact.size(), "%.9g", r.f_contact);
      const int n = std::snprintf(line.data(), line.size(), "%llu,%.6f,%.9g,%.9g,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%.*s,%.*s\n",
                                  static_cast<unsigned long long>(r.cycle), r.t, r.f_desired, r.f_reference,
                                  r.f_measured, contact.data(), r.x_reference, r.x_command, r.dx, r.gamma,
                                  static_cast<long long>(r.period_ns), static_cast<long long>(r.latency_ns),
                                  static_cast<int>(to_string(r.state).size()), to_string(r.state).data(),
                                  static_cast<int>(to_string(r.fault).size()), to_string(r.fault).data());
      if (n > 0) std::fwrite(line.data(), 1, static_cast<std::size_t>(n), file_);
      written_.fetch_add(1);
    }
    // flush regularly, and at the end
    const auto now = std::chrono::steady_clock::now();
    if (stopping || now - last_flush >= flush_interval_) {
      std::fflush(file_);
      last_flush = now;
    }
    if (stopping) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace grindforce::runtime
