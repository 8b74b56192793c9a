#pragma once
//! \file protocol.hpp
//! \brief The grindforce UDP protocols: a wrench stream (sensor -> controller), position commands
//! (controller -> robot) and the robot's state (robot -> controller).
//!
//! Every record is fixed-size and little-endian, one record per datagram, with a common 8-byte
//! header: `uint32 magic`, `uint16 version` (= 1), `uint16 flags` (= 0; nonzero is malformed).
//! ```
//! wrench  (72 bytes, magic "GFWS"): header, uint32 sequence, uint32 status (0 = ok),
//!                                   uint64 timestamp_ns, float64 fx fy fz tx ty tz [N, N*m]
//! command (32 bytes, magic "GFPC"): header, uint32 sequence, uint32 mode (0 = position along the
//!                                   force axis), uint64 timestamp_ns, float64 x_command [m]
//! state   (48 bytes, magic "GFRS"): header, uint32 sequence, uint32 status (0 = ok),
//!                                   uint64 timestamp_ns, uint32 command_sequence, uint32 reserved (= 0),
//!                                   uint64 command_timestamp_ns (echoed), float64 x_measured [m]
//! ```
//! Sequence numbers count up by one per record from any start; timestamps are the sender's
//! CLOCK_MONOTONIC in ns. The force axis is z (fz, pressing-positive). Decoders reject any datagram
//! whose length, magic, version, flags or reserved/mode fields are wrong, or whose floats are
//! non-finite; they never read outside the given bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace grindforce::runtime {

inline constexpr std::uint16_t kProtocolVersion = 1;        //!< the version every record carries
inline constexpr std::uint32_t kWrenchMagic = 0x53574647u;   //!< "GFWS" as little-endian bytes
inline constexpr std::uint32_t kCommandMagic = 0x43504647u;  //!< "GFPC" as little-endian bytes
inline constexpr std::uint32_t kStateMagic = 0x53524647u;    //!< "GFRS" as little-endian bytes
inline constexpr std::size_t kWrenchSize = 72;   //!< bytes of a wrench record
inline constexpr std::size_t kCommandSize = 32;  //!< bytes of a command record
inline constexpr std::size_t kStateSize = 48;    //!< bytes of a robot-state record

//! One wrench sample from the sensor.
struct WrenchPacket {
  std::uint32_t sequence{0};       //!< record counter
  std::uint32_t status{0};         //!< 0 = ok, otherwise a sensor error
  std::uint64_t timestamp_ns{0};   //!< sender's monotonic time [ns]
  std::array<double, 6> wrench{};  //!< fx fy fz [N], tx ty tz [N*m]; fz is the pressing force
};

//! One position command to the robot.
struct CommandPacket {
  std::uint32_t sequence{0};      //!< record counter
  std::uint32_t mode{0};          //!< 0 = position along the force axis (the only mode of version 1)
  std::uint64_t timestamp_ns{0};  //!< sender's monotonic time [ns]
  double x_command{0.0};          //!< commanded position along the force axis [m]
};

//! The robot's state, sent back for each command.
struct RobotStatePacket {
  std::uint32_t sequence{0};               //!< record counter
  std::uint32_t status{0};                 //!< 0 = ok
  std::uint64_t timestamp_ns{0};           //!< sender's monotonic time [ns]
  std::uint32_t command_sequence{0};       //!< sequence of the last command applied
  std::uint64_t command_timestamp_ns{0};   //!< that command's timestamp, echoed
  double x_measured{0.0};                  //!< measured position along the force axis [m]
};

//! Why a datagram was rejected.
enum class DecodeResult : std::uint8_t {
  ok = 0,       //!< decoded
  wrong_size,   //!< too short or too long
  bad_magic,    //!< not this record's magic
  bad_version,  //!< an unknown version
  bad_field,    //!< flags, mode or reserved not as specified
  non_finite,   //!< a float is NaN or infinite
};

//! A short lowercase name for a decode result.
std::string_view to_string(DecodeResult r) noexcept;

//! The magic of a datagram (0 when shorter than 4 bytes), to dispatch on.
std::uint32_t peek_magic(std::span<const std::uint8_t> bytes) noexcept;

//! Writes the record into `out`.
void encode(const WrenchPacket& p, std::span<std::uint8_t, kWrenchSize> out) noexcept;
//! Writes the record into `out`.
void encode(const CommandPacket& p, std::span<std::uint8_t, kCommandSize> out) noexcept;
//! Writes the record into `out`.
void encode(const RobotStatePacket& p, std::span<std::uint8_t, kStateSize> out) noexcept;

//! Decodes a wrench record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, WrenchPacket& out) noexcept;
//! Decodes a command record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, CommandPacket& out) noexcept;
//! Decodes a robot-state record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RobotStatePacket& out) noexcept;

}  // namespace grindforce::runtime
