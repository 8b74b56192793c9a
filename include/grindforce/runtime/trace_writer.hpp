#pragma once
//! \file trace_writer.hpp
//! \brief The runtime's log: cycle records go through an SPSC ring to a thread that appends CSV.
//!
//! Columns: `cycle,t,f_desired,f_reference,f_measured,f_contact,x_reference,x_command,x_measured,dx,
//! gamma,period_ns,latency_ns,state,fault` — the trace.csv columns (f_contact, the true contact force, is
//! known only to simulated hardware, which reports it in its state; empty otherwise), the robot's
//! reported position along the force axis (x_measured, so a run can be fitted afterwards), the cycle's
//! period and the robot link's latency this cycle (-1 when the robot did not report), the
//! supervisor's state and latched cause. The lines gathered since the last flush are written in
//! one write(2) at least every `flush_interval`, so a killed process leaves whole lines up to its
//! last flush and never half a line. A write that fails (a full disk, a file that is /dev/full) is
//! remembered with its errno: nothing more is written, the records that follow are counted as
//! unwritten, a part of a line a short write left is cut off again, and error() names the file and
//! the reason, so the run can report it.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/runtime/spsc_ring.hpp"

namespace grindforce::runtime {

//! One cycle of the runtime, as logged.
struct CycleRecord {
  std::uint64_t cycle{0};                  //!< cycle index
  double t{0.0};                           //!< time since the loop started [s]
  double f_desired{0.0};                   //!< desired force [N]
  double f_reference{0.0};                 //!< reference force [N]
  double f_measured{0.0};                  //!< measured force [N]
  double f_contact{0.0};                   //!< true contact force reported by simulated hardware [N]; NaN when unknown
  double x_reference{0.0};                 //!< reference position [m]
  double x_command{0.0};                   //!< command sent [m]
  double x_measured{0.0};                  //!< the robot's last reported position along the force axis [m]
  double dx{0.0};                          //!< compensation displacement [m]
  double gamma{0.0};                       //!< adaptation state [m/s]
  std::int64_t period_ns{0};               //!< time since the previous cycle's start [ns]
  std::int64_t latency_ns{-1};             //!< the robot link's latency this cycle [ns]; -1 none
  SafetyState state{SafetyState::active};  //!< supervisor state
  FaultCause fault{FaultCause::none};      //!< latched cause
  std::uint8_t phase{0};                   //!< a motion source's phase (the `phase` column, when the writer has names)
};

//! Owns the ring and the writer thread. push() is real-time safe (the producer side).
class TraceWriter {
 public:
  //! Opens (truncates) `path`, writes the header and starts the thread; throws std::runtime_error
  //! naming the file when it cannot be opened or the header cannot be written, and
  //! "PATH: not a regular file; refusing to replace it" when it exists as a symbolic link (never
  //! followed), a device, a FIFO or a directory.
  TraceWriter(const std::string& path, std::size_t capacity = 16384,
              std::chrono::milliseconds flush_interval = std::chrono::milliseconds(100));
  //! As above, with a last column `phase` holding `phase_names[record.phase]` (a motion source's
  //! phases, e.g. an identification's; "?" for an index past the names).
  TraceWriter(const std::string& path, std::vector<std::string> phase_names, std::size_t capacity = 16384,
              std::chrono::milliseconds flush_interval = std::chrono::milliseconds(100));
  //! Stops the thread after it has written everything pushed, then closes the file.
  ~TraceWriter();
  //! Not copyable.
  TraceWriter(const TraceWriter&) = delete;
  //! Not assignable.
  TraceWriter& operator=(const TraceWriter&) = delete;
  //! Producer: queues a record; never blocks; false (and counted) when the ring is full.
  bool push(const CycleRecord& r) noexcept { return ring_.push(r); }
  //! Writes the rest, stops the thread, syncs and closes the file; idempotent.
  void close();
  //! The writer thread's handle (to pin it to a CPU).
  std::thread::native_handle_type native_handle() noexcept { return thread_.native_handle(); }
  //! True once a write (or the final sync or close) failed.
  bool failed() const noexcept { return errno_.load() != 0; }
  //! "PATH: write failed after N lines (M not written): REASON", empty when nothing failed.
  std::string error() const;
  //! Records dropped because the ring was full.
  std::uint64_t overflows() const noexcept { return ring_.overflows(); }
  //! Records taken from the ring so far (to the file, or counted unwritten after a write error).
  std::uint64_t written() const noexcept { return written_.load(); }

 private:
  // the writer thread's body
  void drain();

  // writes the first `size` bytes of pending_, unless a write failed before; remembers a failure
  void flush(std::size_t size) noexcept;

  SpscRing<CycleRecord> ring_;
  std::string path_;
  std::vector<std::string> phase_names_;  // the `phase` column's names; empty: no such column
  int fd_{-1};
  std::atomic<int> errno_{0};
  std::uint64_t flushed_{0};                 // lines written to the file (writer thread, then close)
  std::uint64_t bytes_{0};                   // bytes of whole lines in the file
  std::uint64_t in_buffer_{0};               // lines in pending_ (writer thread only)
  std::atomic<std::uint64_t> unwritten_{0};  // lines lost to a write error
  std::vector<char> pending_;                // whole lines since the last write (writer thread only)
  std::chrono::milliseconds flush_interval_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace grindforce::runtime
