#include "grindforce/sim/trace_csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace grindforce::sim {

void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#if defined(MADV_HUGEPAGE)
  // the whole huge pages inside the range (a buffer this process owns); a failed hint changes nothing
  constexpr std::uintptr_t huge = std::uintptr_t{1} << 21;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + huge - 1) & ~(huge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(huge - 1);
  if (last > first) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void append_trace_csv(const Trace& tr, std::string& out) {
  // std::to_chars gives the shortest round-trip decimal of each double, without locale or format
  // parsing; a row of nine values fits in kTraceCsvRowBytes, formatted on the stack and appended
  // (the string reserved, never zero-filled, so only the bytes written are touched, in huge pages)
  out.reserve(out.size() + kTraceCsvHeader.size() + 1 + tr.size() * kTraceCsvRowBytes);
  advise_huge_pages(out.data(), out.capacity());
  out.append(kTraceCsvHeader).push_back('\n');
  const std::vector<double>* columns[] = {&tr.t,           &tr.f_desired, &tr.f_reference, &tr.f_measured, &tr.f_contact,
                                          &tr.x_reference, &tr.x_command, &tr.dx,          &tr.gamma};
  char row[kTraceCsvRowBytes];
  char* const end = row + sizeof row;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    char* p = row;
    for (const auto* column : columns) {
      p = std::to_chars(p, end, (*column)[k]).ptr;
      *p++ = ',';
    }
    p[-1] = '\n';
    out.append(row, static_cast<std::size_t>(p - row));
  }
}

void append_joints_csv(const Trace& tr, std::string& out) {
  // the header: time, joints, velocities, torques, then the tool's pose
  std::string header = "t";
  for (const char* name : {"q", "qd", "tau"})
    for (int j = 1; j <= kPandaJoints; ++j) header.append(",").append(name).append(std::to_string(j));
  header += ",tool_x,tool_y,tool_z,tool_qw,tool_qx,tool_qy,tool_qz\n";
  // one row per sample, shortest round-trip decimals, formatted on the stack and appended (the
  // string reserved, never zero-filled, so only the bytes written are touched, in huge pages)
  out.reserve(out.size() + header.size() + tr.arm.size() * kJointsCsvRowBytes);
  advise_huge_pages(out.data(), out.capacity());
  out += header;
  char row[kJointsCsvRowBytes];
  char* const end = row + sizeof row;
  for (std::size_t k = 0; k < tr.arm.size(); ++k) {
    const ArmSample& a = tr.arm[k];
    char* p = std::to_chars(row, end, tr.t[k]).ptr;
    for (const auto* v : {&a.q, &a.qd, &a.tau})
      for (double x : *v) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    for (double x : a.tool) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    *p++ = '\n';
    out.append(row, static_cast<std::size_t>(p - row));
  }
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
