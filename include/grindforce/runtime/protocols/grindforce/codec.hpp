#pragma once
//! \file protocol.hpp
//! \brief The grindforce UDP protocols: a wrench stream (sensor -> controller), position commands
//! along the force axis or as a full pose (controller -> robot) and the robot's state (robot -> controller).
//!
//! Every record is fixed-size and little-endian, one record per datagram, with a common 8-byte
//! header: `uint32 magic`, `uint16 version` (= 1), `uint16 flags` (= 0; nonzero is malformed).
//! ```
//! wrench  (72 bytes, magic "GFWS"): header, uint32 sequence, uint32 status (0 = ok),
//!                                   uint64 timestamp_ns, float64 fx fy fz tx ty tz [N, N*m]
//! command (32 bytes, magic "GFPC"): header, uint32 sequence, uint32 mode (0 = position along the
//!                                   force axis), uint64 timestamp_ns, float64 x_command [m]
//! pose    (88 bytes, magic "GFPP"): header, uint32 sequence, uint32 mode (1 = full TCP pose),
//!                                   uint64 timestamp_ns, float64 x_command [m] (the same command
//!                                   along the force axis, for logging), float64 px py pz [m],
//!                                   float64 qw qx qy qz (unit quaternion, TCP in the base frame)
//! state  (112 bytes, magic "GFRS"): header, uint32 sequence, uint32 status (0 = ok),
//!                                   uint64 timestamp_ns, uint32 command_sequence, uint32 content
//!                                   (bit 0: pose valid, bit 1: f_contact valid; others = 0),
//!                                   uint64 command_timestamp_ns (echoed), float64 x_measured [m],
//!                                   float64 px py pz [m] (TCP), float64 qw qx qy qz (the F/T
//!                                   sensor's orientation in the base frame), float64 f_contact [N]
//! ```
//! Sequence numbers count up by one per record from any start; timestamps are the sender's
//! CLOCK_MONOTONIC in ns. The wrench is what the sensor reads in its own frame {S}; the pressing
//! force is along its z axis (the runtime's `sensor.pressing_sign` says which way). Positions along
//! the force axis (x_command, x_measured) are pressing-positive, 0 on the workpiece's surface path.
//! A state's pose lets the controller compensate the tool's weight; `f_contact` is the true
//! contact force, which only simulated hardware knows (content bit 1 clear from a real robot).
//! Decoders reject any datagram whose length, magic, version, flags, mode or content fields are
//! wrong, whose floats are non-finite or whose quaternion (when present) is not unit within 1e-6;
//! they never read outside the given bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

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
