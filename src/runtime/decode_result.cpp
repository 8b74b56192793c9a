#include "grindforce/runtime/decode_result.hpp"

namespace grindforce::runtime {

std::string_view to_string(DecodeResult r) noexcept {
  switch (r) {
    case DecodeResult::ok: return "ok";
    case DecodeResult::wrong_size: return "wrong_size";
    case DecodeResult::bad_magic: return "bad_magic";
    case DecodeResult::bad_version: return "bad_version";
    case DecodeResult::bad_field: return "bad_field";
    case DecodeResult::non_finite: return "non_finite";
  }
  return "unknown";
}

}  // namespace grindforce::runtime
