#pragma once
//! \file identification_data.hpp
//! \brief The samples a cell identification fits: time, commanded and measured position, measured
//! force, and the experiment's phase of each sample; read from a `run` trace.csv.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace grindforce::identify {

//! The phases of the identification experiment, in the order it runs them.
enum class Phase : std::uint8_t {
  rest,      //!< the sensor at rest, nothing moves: noise and bias
  free,      //!< position excitation in free space: the position loop
  approach,  //!< the guarded approach to the contact threshold: the surface
  contact,   //!< pressing and excitation in contact: the contact and the sensor
  retract,   //!< back to the start
};

//! The phase's name as a trace's `phase` column writes it ("rest", "free", ...).
std::string_view phase_name(Phase phase) noexcept;

//! The phase named `name`, or std::nullopt.
std::optional<Phase> phase_from_name(std::string_view name) noexcept;

//! One recorded experiment (or run), sample k of every column at t[k] = t[0] + k ts. Positions
//! are along the pressing axis, pressing-positive, in the trace's frame.
struct IdentificationData {
  double sample_time{0.001};       //!< the control period ts [s]; > 0
  std::vector<double> t;           //!< time of each sample [s]
  std::vector<double> x_command;   //!< the position commanded at the sample [m]
  std::vector<double> x_measured;  //!< the robot's reported position at the sample [m]
  std::vector<double> f_measured;  //!< the sensor's pressing force at the sample [N]
  std::vector<Phase> phase;        //!< each sample's phase (found from the data when unlabelled)
  //! 1 where x_measured was reported at the sample, 0 where the robot's report came late and the
  //! trace repeats the previous one (a run's `latency_ns` of -1): the fit leaves those samples out.
  //! Empty: every sample fresh.
  std::vector<char> x_fresh;
  //! 1 where f_measured is a new reading, 0 where it may be the previous one held (a runtime
  //! trace's cycle without a new sensor record): the fit leaves those samples out. Empty: every
  //! sample fresh.
  std::vector<char> f_fresh;
  bool phases_labelled{false};     //!< true when `phase` came with the data, false when found
  std::string source{"the data"};  //!< what the data is, for messages (a file's path)

  //! Number of samples.
  std::size_t size() const noexcept { return t.size(); }
};

//! Largest trace.csv `identify --trace` reads [bytes] (512 MiB: about 2 h of a 1 kHz run).
inline constexpr std::size_t kMaxIdentifyTraceBytes = std::size_t{512} << 20;

//! Reads a `run` trace.csv (header `cycle,t,f_desired,...,x_command,x_measured,...`, columns found
//! by name; `t`, `x_command`, `x_measured` and `f_measured` required, an optional `phase` column of
//! phase names, and an optional `latency_ns` whose -1 after the first sample marks a stale
//! x_measured: IdentificationData::x_fresh; with it, a trace of the runtime's, a reading equal to
//! the previous one in a cycle without a robot report is taken as a held one: f_fresh, a `period_ns`
//! more than 10 % off the sample time marks that sample and the next as both, and a report whose
//! `latency_ns` is a whole number of periods over the usual one (its 10th percentile) is moved to
//! the sample it is, when that one has no report, the forces of both marked; one more than 10 % of
//! a period off a whole number of them marks its sample). Throws std::invalid_argument naming
//! `source`, the line and the column on a missing column, a malformed or non-finite number, an
//! unknown phase, or a time axis that is not uniform (a trace that dropped samples). Without a
//! `phase` column the phases are found from the data (label_phases).
IdentificationData parse_identification_trace(std::string_view csv, const std::string& source);

//! Labels unlabelled data: rest until the command first moves, contact from the first sample whose
//! force stands `threshold` [N] above the rest level to the last one, free before the contact and
//! retract after it (no approach phase is told apart from free). `threshold` <= 0: 8 standard
//! deviations of the rest force, at least 0.05 N.
void label_phases(IdentificationData& data, double threshold = 0.0);

//! The data as a trace.csv with the identification columns `t,x_command,x_measured,f_measured,phase`
//! (what parse_identification_trace reads back, bit for bit: 17 significant digits).
std::string identification_csv(const IdentificationData& data);

}  // namespace grindforce::identify
