#pragma once
//! \file kuka_rsi.hpp
//! \brief The KUKA RobotSensorInterface (RSI, KR C4) XML messages over UDP: pure codecs, no sockets.
//!
//! The robot sends first, every 4 ms (or 12 ms); the PC answers in the same cycle, echoing IPOC.
//! ```
//! robot -> PC:  <Rob Type="KUKA"><RIst X=".." Y=".." Z=".." A=".." B=".." C=".."/>
//!               <AIPos A1=".." .. A6=".."/><Delay D=".."/><IPOC>123645634563</IPOC></Rob>
//! PC -> robot:  <Sen Type="ImFree"><RKorr X=".." Y=".." Z=".." A=".." B=".." C=".."/>
//!               <IPOC>123645634563</IPOC></Sen>
//! ```
//! X Y Z are in mm, A B C (rotations about z, y, x) and A1..A6 in degrees.
//!
//! The decoders are a hand-written scanner over the given bytes, not a general XML library (which
//! would allocate): no heap allocation, no exceptions, no locale (numbers by std::from_chars), and
//! nothing read outside `bytes`. They accept what real controllers send: elements and attributes
//! they do not know are skipped (RSol, ELPos, Tech, DiL, Digout, ...), attributes in any order,
//! either quote, any whitespace between tags and around `=`, an optional `<?xml ...?>` prolog, a
//! UTF-8 byte-order mark, comments and processing instructions. Only direct children of the root
//! count; a known name deeper down belongs to an unknown element and is skipped. Root attributes
//! (Type) are not checked. `out` is written only on DecodeResult::ok.
//!
//! Rejected:
//! - wrong_size: empty, or longer than kRsiMaxMessage;
//! - bad_magic: the first element is not `Rob` (resp. `Sen`), or no element starts after the
//!   prolog's whitespace, comments and processing instructions (a `<!DOCTYPE` included);
//! - bad_field: IPOC missing, empty or not a plain unsigned integer (digits only, surrounding
//!   whitespace allowed, fits 64 bits); `Rob` without RIst or `Sen` without RKorr; any of a present
//!   RIst, AIPos, RKorr's or AK's six attributes missing, Delay without D or D neither empty (read
//!   as 0, as the RSI manual's own example `<Delay D=""/>`) nor a plain unsigned 32-bit integer; a known element or attribute given twice; a number std::from_chars does not parse
//!   from end to end (no whitespace, no leading `+`); unbalanced, mismatched or truncated tags,
//!   unterminated quotes or comments, `<!DOCTYPE` or `<![CDATA[` within the root, a `<` in an
//!   attribute value, whitespace missing between attributes, nesting deeper than 16 elements,
//!   anything but whitespace, comments and processing instructions after the root;
//! - non_finite: a number that reads as NaN or infinite ("nan", "inf", "1e999"). A number too small
//!   for a double ("1e-999") reads as zero.
//!
//! The encoders write the layout above without a prolog, whitespace or terminating NUL, RIst,
//! AIPos and RKorr in fixed notation with 4 decimals (0.1 um, 0.0001 deg; std::to_chars), Delay and
//! IPOC as integers. A decoded value re-encodes to itself rounded to 4 decimals; from then on
//! encoding and decoding is exact.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "grindforce/runtime/protocol.hpp"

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
