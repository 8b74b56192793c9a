#pragma once
//! \file codec.hpp
//! \brief The KUKA RobotSensorInterface (RSI, KR C4) XML messages over UDP: pure codecs, no
//! sockets; a hand-written scanner, no allocation, no exception, no locale, nothing read outside
//! the bytes. What they accept, reject and write: docs/runtime.md (KUKA RSI).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "grindforce/runtime/decode_result.hpp"

namespace grindforce::runtime {

inline constexpr std::size_t kRsiMaxMessage = 2048;  //!< longest datagram either side accepts [bytes]
inline constexpr std::size_t kRsiMaxSenType = 32;    //!< longest `<Sen Type>` the encoder writes [characters]

//! True when `type` can be the answer's `<Sen Type>`: an XML name (a letter or `_` first, then
//! letters, digits, `_`, `-`, `.`), 1..kRsiMaxSenType characters.
bool valid_rsi_sen_type(std::string_view type) noexcept;

//! What the robot controller sends every RSI cycle.
struct RsiRobotMessage {
  std::array<double, 6> rist{};   //!< actual Cartesian pose: X Y Z [mm], A B C [deg]
  std::array<double, 6> aipos{};  //!< actual axis positions A1..A6 [deg]; 0 when not sent
  std::uint32_t delay{0};         //!< late answers the controller counted; 0 when not sent
  std::uint64_t ipoc{0};          //!< the controller's timestamp, to echo in the answer
};

//! What the PC answers: a Cartesian correction (`Sen Type="ImFree"`), and as decoded, axis ones.
struct RsiSensorMessage {
  std::array<double, 6> rkorr{};  //!< Cartesian correction: X Y Z [mm], A B C [deg]
  std::uint64_t ipoc{0};          //!< the IPOC of the robot message being answered
  bool has_rkorr{true};           //!< decoded: RKorr was given (the encoder always writes it)
  bool has_ak{false};             //!< decoded: `<AK A1..A6/>` axis corrections were given (never encoded)
  std::array<double, 6> ak{};     //!< decoded axis corrections A1..A6 [deg]; 0 when not given
};

//! Writes the XML into `out`; returns the bytes written, 0 when it does not fit in `out` or in
//! kRsiMaxMessage, or when a value is not finite (no NaN is ever put on the wire).
std::size_t encode(const RsiRobotMessage& m, std::span<char> out) noexcept;
//! Writes the XML (`Sen Type="<type>"`, the RKorr only) into `out`; returns the bytes written, 0 when
//! it does not fit in `out` or in kRsiMaxMessage, when a value is not finite, or when `type` is not
//! valid_rsi_sen_type().
std::size_t encode(const RsiSensorMessage& m, std::span<char> out, std::string_view type = "ImFree") noexcept;

//! Decodes a robot message (root `Rob`); `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RsiRobotMessage& out) noexcept;
//! Decodes a sensor message (root `Sen`, any Type); `out` is written only on DecodeResult::ok.
DecodeResult decode(std::span<const std::uint8_t> bytes, RsiSensorMessage& out) noexcept;

}  // namespace grindforce::runtime
