#pragma once
//! \file run_stats.hpp
//! \brief What `grindforce run` reports at the end: timing, packet counts, the supervisor's verdict.

#include <cstdint>
#include <string>

#include "grindforce/core/safety_supervisor.hpp"
#include "grindforce/runtime/sensor_link.hpp"
#include "grindforce/runtime/timing.hpp"

namespace grindforce::runtime {

//! End-of-run statistics of `run`.
struct RunStats {
  TimingSummary period{};   //!< cycle start to cycle start
  TimingSummary latency{};  //!< the robot link's latency (grindforce: command to echo; kuka-rsi: message to answer)
  TimingSummary wakeup{};   //!< how late each cycle started after its deadline [ns]
  std::int64_t period_jitter_p99_ns{0};          //!< the period's p99 minus the sample time [ns]
  std::uint64_t cycles{0};                       //!< cycles run
  std::uint64_t deadline_misses{0};              //!< cycles that ended after the next deadline
  LinkCounters sensor_packets{};                 //!< the sensor link's packet counts
  LinkCounters robot_packets{};                  //!< the robot link's packet counts
  std::uint64_t stale_cycles{0};                 //!< cycles without a fresh wrench
  std::uint64_t log_overflows{0};                //!< cycle records the ring had no room for
  std::uint32_t robot_late_answers{0};           //!< kuka-rsi: the robot's last `Delay` count
  bool realtime_scheduling{false};               //!< SCHED_FIFO was granted
  bool memory_locked{false};                     //!< mlockall succeeded
  SafetyState final_state{SafetyState::active};  //!< supervisor state at the end
  FaultCause fault{FaultCause::none};            //!< latched cause, if any
  std::uint64_t fault_cycle{0};                  //!< when it was latched
  std::uint64_t contact_losses{0};               //!< contact losses the supervisor detected
  double f_measured_final_mean{0.0};          //!< mean of the valid measured forces of the last 0.5 s [N]; NaN when none
  std::uint64_t f_measured_final_samples{0};  //!< the valid samples that mean is over (fresh, no error, finite)
  std::int64_t sensor_sample_age_ns{-1};      //!< age of the last valid sensor sample when the run ended [ns]; -1 none
  bool interrupted{false};                    //!< the run was stopped by a signal (and retracted)
  std::uint64_t tare_samples{0};              //!< wrench samples the start's tare averaged (0: no tare)
  double tare_bias{0.0};                      //!< the pressing-force bias the tare removed from every reading [N]
  std::string log_error;                      //!< why trace.csv is incomplete (a write error); empty when whole
};

//! The statistics as a JSON object.
std::string stats_json(const RunStats& s);
//! The statistics as a few human-readable lines.
std::string stats_text(const RunStats& s);

}  // namespace grindforce::runtime
