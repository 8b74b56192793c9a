#pragma once
//! \file trace_csv.hpp
//! \brief A run's trace as CSV: trace.csv (and the arm's joints.csv) written and read back.

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>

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

//! trace.csv and joints.csv of a run formatted on a thread of their own while the run goes on:
//! each row as soon as the run has published its sample (Simulation::run's `progress`), the same
//! bytes as append_trace_csv and append_joints_csv give after the run.
class TraceCsvStream {
 public:
  //! Starts formatting `trace`, which Simulation::prepare sized and nothing resizes until finish();
  //! joints.csv too when the trace has arm samples.
  explicit TraceCsvStream(const Trace& trace);
  //! Stops and joins the thread (after a run that threw the contents are incomplete and dropped).
  ~TraceCsvStream();
  TraceCsvStream(const TraceCsvStream&) = delete;
  TraceCsvStream& operator=(const TraceCsvStream&) = delete;
  //! The counter the run publishes its finished samples to.
  std::atomic<std::size_t>& progress() noexcept { return progress_; }
  //! After the run: waits for the last rows, then gives trace.csv and joints.csv (empty without
  //! arm samples); throws std::logic_error when the run did not publish every sample.
  void finish(std::string& trace_csv, std::string& joints_csv);

 private:
  //! The thread's loop.
  void format();

  const Trace& trace_;
  std::atomic<std::size_t> progress_{0};  //!< samples the run has finished
  std::atomic<bool> stop_{false};         //!< the run is over (or abandoned)
  std::size_t formatted_{0};              //!< rows formatted (the thread's, read after the join)
  std::string trace_csv_;                 //!< trace.csv so far
  std::string joints_csv_;                //!< joints.csv so far
  std::thread thread_;                    //!< the formatting thread
};

//! Reads a trace.csv written by append_trace_csv (delta_b, not in the file, is left at 0). Throws
//! std::runtime_error naming the file, the row and the column on a malformed file.
Trace read_trace_csv(const std::filesystem::path& path);

}  // namespace grindforce::sim
