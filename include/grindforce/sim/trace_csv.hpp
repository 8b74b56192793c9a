#pragma once
//! \file trace_csv.hpp
//! \brief A run's trace as CSV: trace.csv (and the arm's joints.csv) written, also while the run goes
//! on, and read back.

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/helper_thread.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

//! The exact header line of trace.csv (without the newline).
inline constexpr std::string_view kTraceCsvHeader =
    "t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,dx,gamma";

//! Longest row of trace.csv [bytes]: nine values of at most 24 characters and their separators.
inline constexpr std::size_t kTraceCsvRowBytes = 9 * 25;
//! Longest row of joints.csv [bytes]: time, 3 x 7 joint values and the tool's 7, each at most 25.
inline constexpr std::size_t kJointsCsvRowBytes = (1 + 3 * kPandaJoints + 7) * 25;

//! Appends the trace as CSV (header, then one row per sample; shortest round-trip decimals) to `out`.
void append_trace_csv(const Trace& trace, std::string& out);

//! Appends the arm's samples as joints.csv: `t,q1..q7,qd1..qd7,tau1..tau7,tool_x,tool_y,tool_z,
//! tool_qw,tool_qx,tool_qy,tool_qz` (SI units, the tool's disc centre and orientation in the base);
//! only the header when the trace has no arm samples.
void append_joints_csv(const Trace& trace, std::string& out);

//! trace.csv and joints.csv of a run written on a thread of their own while the run goes on: each
//! row formatted as soon as the run has published its sample (Simulation::run's `progress`), and the
//! rows written into the files (staged by an io::OutputBatch) in pieces of about kPieceBytes, put
//! on the disk whenever the thread has caught up with the run (so the run's end waits for its last
//! piece alone); the same bytes as append_trace_csv and append_joints_csv give after the run.
class TraceCsvStream {
 public:
  //! Formatted rows kept before they are written [bytes].
  static constexpr std::size_t kPieceBytes = std::size_t{1} << 18;
  //! Starts writing `trace` (which Simulation::prepare sized and nothing resizes until finish())
  //! into `trace_csv`, and into `joints_csv` when the trace has arm samples. Throws
  //! std::invalid_argument when `joints_csv` is null for a trace with arm samples, or given for one
  //! without.
  TraceCsvStream(const Trace& trace, io::StagedFile& trace_csv, io::StagedFile* joints_csv);
  //! Stops and joins the thread; an unfinished stream's files are left as they are, for their batch
  //! to remove.
  ~TraceCsvStream();
  TraceCsvStream(const TraceCsvStream&) = delete;
  TraceCsvStream& operator=(const TraceCsvStream&) = delete;
  //! The counter the run publishes its finished samples to.
  std::atomic<std::size_t>& progress() noexcept { return progress_; }
  //! After the run: waits until the last rows are written and on the disk, then closes the files,
  //! ready for the batch's commit(). Throws std::logic_error when the run did not publish every
  //! sample, and std::runtime_error naming the file when a write failed.
  void finish();

 private:
  //! The thread's loop.
  void format();
  //! Writes the formatted rows kept in memory.
  void write_pieces();
  //! Puts the rows written so far on the disk (StagedFile::sync).
  void sync_pieces() noexcept;
  //! Whether rows written are not on the disk yet (in a file whose writes have not failed).
  bool unsynced() const noexcept;

  const Trace& trace_;
  io::StagedFile& trace_file_;
  io::StagedFile* joints_file_;
  std::atomic<std::size_t> progress_{0};  //!< samples the run has finished
  std::atomic<bool> stop_{false};         //!< the run is over
  std::atomic<bool> abandoned_{false};    //!< the stream is destroyed unfinished: nothing more is written
  std::size_t formatted_{0};              //!< rows formatted (the thread's, read after the join)
  std::string trace_rows_;                //!< trace.csv's rows not yet written
  std::string joints_rows_;               //!< joints.csv's rows not yet written
  std::optional<HelperThread> thread_;    //!< the writing thread
};

//! Reads a trace.csv written by append_trace_csv (delta_b, not in the file, is left at 0). Throws
//! std::runtime_error naming the file, the row and the column on a malformed file.
Trace read_trace_csv(const std::filesystem::path& path);

}  // namespace grindforce::sim
