#pragma once
//! \file decode_result.hpp
//! \brief Why a codec rejected a datagram: the one result every protocol's decoders return.

#include <cstdint>
#include <string_view>

namespace grindforce::runtime {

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

}  // namespace grindforce::runtime
