#pragma once
//! \file codec.hpp
//! \brief ATI Net F/T Raw Data Transfer (RDT) over UDP: pure codecs of the 8-byte requests and the
//! 36-byte big-endian records in counts (the layout: docs/runtime.md).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "grindforce/runtime/decode_result.hpp"

namespace grindforce::runtime {

inline constexpr std::uint16_t kRdtHeader = 0x1234;  //!< the first field of every request
inline constexpr std::size_t kRdtRequestSize = 8;    //!< bytes of a request
inline constexpr std::size_t kRdtRecordSize = 36;    //!< bytes of a record
inline constexpr std::uint16_t kRdtPort = 49152;     //!< the sensor's UDP port

//! What a request asks the sensor to do.
enum class RdtCommand : std::uint16_t {
  stop = 0,            //!< stop streaming
  start_realtime = 2,  //!< stream one record per datagram at the sensor's rate
  start_buffered = 3,  //!< stream several records per datagram
  set_bias = 0x42,     //!< take the current reading as the software bias (zero)
};

//! A request from the PC to the sensor.
struct RdtRequest {
  RdtCommand command{RdtCommand::start_realtime};  //!< what to do
  std::uint32_t sample_count{0};                   //!< records to send; 0 = until stopped
};

//! One record from the sensor.
struct RdtRecord {
  std::uint32_t rdt_sequence{0};         //!< datagram counter (reveals lost and reordered datagrams)
  std::uint32_t ft_sequence{0};          //!< the sensor's internal sample counter
  std::uint32_t status{0};               //!< 0 = ok, otherwise the sensor's error bits
  std::array<std::int32_t, 6> counts{};  //!< Fx Fy Fz Tx Ty Tz [counts]
};

//! Writes the request into `out`, big-endian, header 0x1234.
void encode(const RdtRequest& r, std::span<std::uint8_t, kRdtRequestSize> out) noexcept;
//! Writes the record into `out`, big-endian.
void encode(const RdtRecord& r, std::span<std::uint8_t, kRdtRecordSize> out) noexcept;

//! Decodes a request: wrong_size unless 8 bytes, bad_magic for a header other than 0x1234,
//! bad_field for a command not in RdtCommand. `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RdtRequest& out) noexcept;
//! Decodes a record: wrong_size unless 36 bytes, otherwise ok (any status is a valid record).
//! `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RdtRecord& out) noexcept;

//! The record's counts as fx fy fz [N], tx ty tz [N*m]: counts / counts_per_force for the forces,
//! counts / counts_per_torque for the torques [counts per N, counts per N*m]. Both factors must be
//! positive and finite (the sensor's configuration); others give non-finite or meaningless values.
std::array<double, 6> rdt_to_wrench(const RdtRecord& r, double counts_per_force, double counts_per_torque) noexcept;

//! The counts a sensor sends for fx fy fz [N], tx ty tz [N*m], the inverse of rdt_to_wrench:
//! value * factor, rounded to nearest (halves away from zero) and saturated to the int32 range,
//! so +inf gives INT32_MAX and -inf INT32_MIN. NaN gives INT32_MIN: a full-scale reading that any
//! |force| limit trips, never a plausible zero that a force controller would press harder against.
//! A simulated sensor should also send a nonzero status for it, as a real one flags a fault.
std::array<std::int32_t, 6> rdt_counts(const std::array<double, 6>& wrench, double counts_per_force,
                                       double counts_per_torque) noexcept;

}  // namespace grindforce::runtime
