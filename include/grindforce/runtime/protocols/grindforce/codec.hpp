#pragma once
//! \file codec.hpp
//! \brief The grindforce UDP records: the wrench stream, axis and pose commands and the robot's
//! state; fixed-size little-endian, one per datagram, pure codecs (the grammar: docs/runtime.md).
//! Decoders reject any wrong length, magic, version, field, non-finite float or non-unit
//! quaternion, and never read outside the given bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "grindforce/runtime/decode_result.hpp"

namespace grindforce::runtime {

inline constexpr std::uint16_t kProtocolVersion = 1;         //!< the version every record carries
inline constexpr std::uint32_t kWrenchMagic = 0x53574647u;   //!< "GFWS" as little-endian bytes
inline constexpr std::uint32_t kCommandMagic = 0x43504647u;  //!< "GFPC" as little-endian bytes
inline constexpr std::uint32_t kPoseMagic = 0x50504647u;     //!< "GFPP" as little-endian bytes
inline constexpr std::uint32_t kStateMagic = 0x53524647u;    //!< "GFRS" as little-endian bytes
inline constexpr std::size_t kWrenchSize = 72;               //!< bytes of a wrench record
inline constexpr std::size_t kCommandSize = 32;              //!< bytes of a command record
inline constexpr std::size_t kPoseSize = 88;                 //!< bytes of a pose-command record
inline constexpr std::size_t kStateSize = 112;               //!< bytes of a robot-state record
inline constexpr std::uint32_t kStatePoseValid = 1u;         //!< state content bit: the pose fields hold the robot's pose
inline constexpr std::uint32_t kStateContactValid = 2u;   //!< state content bit: f_contact holds the true contact force
inline constexpr double kQuaternionUnitTolerance = 1e-6;  //!< largest accepted | |q| - 1 | in a record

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

//! One full-pose command to the robot: the TCP's position and orientation in the base frame.
struct PoseCommandPacket {
  std::uint32_t sequence{0};                              //!< record counter (shared with CommandPacket's)
  std::uint64_t timestamp_ns{0};                          //!< sender's monotonic time [ns]
  double x_command{0.0};                                  //!< the command along the force axis this pose realises [m]
  std::array<double, 3> position{};                       //!< TCP position px py pz [m]
  std::array<double, 4> orientation{1.0, 0.0, 0.0, 0.0};  //!< TCP orientation qw qx qy qz (unit)
};

//! The robot's state, sent back for each command (and, before the first, every cycle unasked).
struct RobotStatePacket {
  std::uint32_t sequence{0};              //!< record counter
  std::uint32_t status{0};                //!< 0 = ok
  std::uint64_t timestamp_ns{0};          //!< sender's monotonic time [ns]
  std::uint32_t command_sequence{0};      //!< sequence of the last command applied
  std::uint32_t content{0};               //!< kStatePoseValid | kStateContactValid, or 0
  std::uint64_t command_timestamp_ns{0};  //!< that command's timestamp, echoed
  double x_measured{0.0};                 //!< measured position along the force axis [m]
  std::array<double, 3> position{};       //!< TCP position in the base frame [m] (kStatePoseValid)
  std::array<double, 4> sensor_orientation{1.0, 0.0, 0.0,
                                           0.0};  //!< F/T sensor in the base frame, qw qx qy qz (kStatePoseValid)
  double f_contact{0.0};  //!< true contact force [N], simulated hardware only (kStateContactValid)
};

//! The magic of a datagram (0 when shorter than 4 bytes), to dispatch on.
std::uint32_t peek_magic(std::span<const std::uint8_t> bytes) noexcept;

//! Writes the record into `out`.
void encode(const WrenchPacket& p, std::span<std::uint8_t, kWrenchSize> out) noexcept;
//! Writes the record into `out`.
void encode(const CommandPacket& p, std::span<std::uint8_t, kCommandSize> out) noexcept;
//! Writes the record into `out`.
void encode(const PoseCommandPacket& p, std::span<std::uint8_t, kPoseSize> out) noexcept;
//! Writes the record into `out`.
void encode(const RobotStatePacket& p, std::span<std::uint8_t, kStateSize> out) noexcept;

//! Decodes a wrench record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, WrenchPacket& out) noexcept;
//! Decodes a command record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, CommandPacket& out) noexcept;
//! Decodes a pose-command record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, PoseCommandPacket& out) noexcept;
//! Decodes a robot-state record; `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RobotStatePacket& out) noexcept;

}  // namespace grindforce::runtime
