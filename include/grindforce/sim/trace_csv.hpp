#pragma once
//! \file trace_csv.hpp
//! \brief A run's trace as CSV: trace.csv (and the arm's joints.csv) written and read back.

#include <filesystem>
#include <string>
#include <string_view>

#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

//! The exact header line of trace.csv (without the newline).
inline constexpr std::string_view kTraceCsvHeader =
    "t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma";

//! Longest row of trace.csv [bytes]: nine values of at most 24 characters and their separators.
inline constexpr std::size_t kTraceCsvRowBytes = 9 * 25;
//! Longest row of joints.csv [bytes]: time, 3 x 7 joint values and the tool's 7, each at most 25.
inline constexpr std::size_t kJointsCsvRowBytes = (1 + 3 * kPandaJoints + 7) * 25;

//! Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages
//! (Linux's transparent huge pages in `madvise` mode), so that first writing a buffer of several MiB
//! takes one page fault per 2 MiB instead of one per 4 KiB; a hint only, nothing changes elsewhere.
void advise_huge_pages(const void* data, std::size_t bytes) noexcept;

//! Appends the trace as CSV (header, then one row per sample; shortest round-trip decimals) to `out`.
void append_trace_csv(const Trace& trace, std::string& out);

//! Appends the arm's samples as joints.csv: `t,q1..q7,qd1..qd7,tau1..tau7,tool_x,tool_y,tool_z,
//! tool_qw,tool_qx,tool_qy,tool_qz` (SI units, the tool's disc centre and orientation in the base);
//! only the header when the trace has no arm samples.
void append_joints_csv(const Trace& trace, std::string& out);

//! Reads a trace.csv written by append_trace_csv (delta_b, not in the file, is left at 0). Throws
//! std::runtime_error naming the file, the row and the column on a malformed file.
Trace read_trace_csv(const std::filesystem::path& path);

}  // namespace grindforce::sim
