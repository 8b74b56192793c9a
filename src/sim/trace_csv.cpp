#include "grindforce/sim/trace_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <thread>

namespace grindforce::sim {

namespace {

// trace.csv's rows [begin, end): std::to_chars gives the shortest round-trip decimal of each
// double, without locale or format parsing; a row of nine values fits in kTraceCsvRowBytes,
// formatted on the stack and appended
void append_trace_rows(const Trace& tr, std::size_t begin, std::size_t end_row, std::string& out) {
  const std::vector<double>* columns[] = {&tr.t,           &tr.f_desired, &tr.f_reference, &tr.f_measured, &tr.f_contact,
                                          &tr.x_reference, &tr.x_command, &tr.dx,          &tr.gamma};
  char row[kTraceCsvRowBytes];
  char* const end = row + sizeof row;
  for (std::size_t k = begin; k < end_row; ++k) {
    char* p = row;
    for (const auto* column : columns) {
      p = std::to_chars(p, end, (*column)[k]).ptr;
      *p++ = ',';
    }
    p[-1] = '\n';
    out.append(row, static_cast<std::size_t>(p - row));
  }
}

// joints.csv's header line: time, joints, velocities, torques, then the tool's pose
std::string joints_header() {
  std::string header = "t";
  for (const char* name : {"q", "qd", "tau"})
    for (int j = 1; j <= kPandaJoints; ++j) header.append(",").append(name).append(std::to_string(j));
  header += ",tool_x,tool_y,tool_z,tool_qw,tool_qx,tool_qy,tool_qz\n";
  return header;
}

// joints.csv's rows [begin, end), each formatted on the stack and appended
void append_joints_rows(const Trace& tr, std::size_t begin, std::size_t end_row, std::string& out) {
  char row[kJointsCsvRowBytes];
  char* const end = row + sizeof row;
  for (std::size_t k = begin; k < end_row; ++k) {
    const ArmSample& a = tr.arm[k];
    char* p = std::to_chars(row, end, tr.t[k]).ptr;
    for (const auto* v : {&a.q, &a.qd, &a.tau})
      for (double x : *v) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    for (double x : a.tool) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    *p++ = '\n';
    out.append(row, static_cast<std::size_t>(p - row));
  }
}

// room for a file of `rows` rows after `out`'s content, never zero-filled (only the bytes written
// are touched, in huge pages)
void reserve_rows(std::string& out, std::size_t header, std::size_t rows, std::size_t row_bytes) {
  out.reserve(out.size() + header + rows * row_bytes);
  advise_huge_pages(out.data(), out.capacity());
}

}  // namespace

void append_trace_csv(const Trace& tr, std::string& out) {
  reserve_rows(out, kTraceCsvHeader.size() + 1, tr.size(), kTraceCsvRowBytes);
  out.append(kTraceCsvHeader).push_back('\n');
  append_trace_rows(tr, 0, tr.size(), out);
}

void append_joints_csv(const Trace& tr, std::string& out) {
  const std::string header = joints_header();
  reserve_rows(out, header.size(), tr.arm.size(), kJointsCsvRowBytes);
  out += header;
  append_joints_rows(tr, 0, tr.arm.size(), out);
}

namespace {

// rows formatted at a time before the pieces are looked at
constexpr std::size_t kRowsPerPass = 256;

}  // namespace

TraceCsvStream::TraceCsvStream(const Trace& trace, io::StagedFile& trace_csv, io::StagedFile* joints_csv)
    : trace_(trace), trace_file_(trace_csv), joints_file_(joints_csv) {
  if (!trace.arm.empty() && joints_csv == nullptr)
    throw std::invalid_argument("TraceCsvStream: a trace with arm samples needs a joints.csv to write");
  if (trace.arm.empty() && joints_csv != nullptr)
    throw std::invalid_argument("TraceCsvStream: a trace without arm samples has no joints.csv to write");
  // both files' headers and a piece's room, then the thread that writes the rows the run publishes
  trace_rows_.reserve(kPieceBytes + kRowsPerPass * kTraceCsvRowBytes);
  trace_rows_.append(kTraceCsvHeader).push_back('\n');
  if (joints_file_ != nullptr) {
    joints_rows_.reserve(kPieceBytes + kRowsPerPass * kJointsCsvRowBytes);
    joints_rows_.append(joints_header());
  }
  thread_.emplace([this] { format(); });
}

TraceCsvStream::~TraceCsvStream() {
  abandoned_.store(true, std::memory_order_release);
  stop_.store(true, std::memory_order_release);
  thread_.reset();
}

void TraceCsvStream::write_pieces() {
  trace_file_.append(trace_rows_);
  trace_rows_.clear();
  if (joints_file_ != nullptr) {
    joints_file_->append(joints_rows_);
    joints_rows_.clear();
  }
}

void TraceCsvStream::sync_pieces() noexcept {
  trace_file_.sync();
  if (joints_file_ != nullptr) joints_file_->sync();
}

bool TraceCsvStream::unsynced() const noexcept {
  // (a file whose write failed takes no more: close() reports it)
  const auto behind = [](const io::StagedFile& f) { return !f.failed() && f.synced_bytes() < f.written_bytes(); };
  return behind(trace_file_) || (joints_file_ != nullptr && behind(*joints_file_));
}

void TraceCsvStream::format() {
  // the rows published so far, a pass at a time, written whenever a piece is full; when caught up,
  // the pieces written so far put on the disk (so that the last sync waits for the last piece
  // alone: a disk's cache flush takes as long as the data it holds), or else a short sleep; never
  // a sync while rows wait, so a slow disk does not hold the rows back; at the last row, what is
  // left, written and put on the disk (at a stop before it, written only)
  while (formatted_ < trace_.size()) {
    if (abandoned_.load(std::memory_order_acquire)) return;
    const bool stopping = stop_.load(std::memory_order_acquire);
    const std::size_t ready = std::min(progress_.load(std::memory_order_acquire), trace_.size());
    if (ready > formatted_) {
      const std::size_t upto = std::min(ready, formatted_ + kRowsPerPass);
      append_trace_rows(trace_, formatted_, upto, trace_rows_);
      if (joints_file_ != nullptr) append_joints_rows(trace_, formatted_, upto, joints_rows_);
      formatted_ = upto;
      if (trace_rows_.size() >= kPieceBytes || joints_rows_.size() >= kPieceBytes) write_pieces();
      continue;
    }
    if (stopping) break;
    if (unsynced()) sync_pieces();
    else
      std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  write_pieces();
  if (formatted_ < trace_.size()) return;  // an unfinished run's files are refused by finish()
  sync_pieces();
}

void TraceCsvStream::finish() {
  // the thread ends after the last published row, then both files are whole or this throws
  stop_.store(true, std::memory_order_release);
  thread_->join();
  if (formatted_ != trace_.size())
    throw std::logic_error("TraceCsvStream: the run published " + std::to_string(formatted_) + " of " +
                           std::to_string(trace_.size()) + " samples");
  trace_file_.close();
  if (joints_file_ != nullptr) joints_file_->close();
}

Trace read_trace_csv(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(path.string() + ": cannot read");
  std::string text;
  char chunk[1 << 16];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, f)) > 0;) text.append(chunk, n);
  std::fclose(f);
  // the header, exactly
  const auto eol = text.find('\n');
  if (text.compare(0, eol, kTraceCsvHeader) != 0)
    throw std::runtime_error(path.string() + ": row 1: the header is not " + std::string(kTraceCsvHeader));
  Trace tr;
  std::vector<double>* columns[] = {&tr.t,           &tr.f_desired, &tr.f_reference, &tr.f_measured, &tr.f_contact,
                                    &tr.x_reference, &tr.x_command, &tr.dx,          &tr.gamma};
  // nine numbers per row
  const char* p = text.data() + eol + 1;
  const char* const end = text.data() + text.size();
  for (std::size_t row = 2; p < end; ++row) {
    for (std::size_t c = 0; c < 9; ++c) {
      double v = 0.0;
      const auto [next, ec] = std::from_chars(p, end, v);
      const char want = c < 8 ? ',' : '\n';
      if (ec != std::errc() || next == end || *next != want)
        throw std::runtime_error(fmt::format("{}: row {}, column {}: expected a number followed by '{}'", path.string(),
                                             row, c + 1, c < 8 ? "," : "end of line"));
      columns[c]->push_back(v);
      p = next + 1;
    }
  }
  tr.delta_b.assign(tr.t.size(), 0.0);
  return tr;
}

}  // namespace grindforce::sim
