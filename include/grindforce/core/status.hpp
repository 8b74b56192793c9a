#pragma once
//! \file status.hpp
//! \brief Status codes returned by every real-time step of the library.

#include <cstdint>
#include <string_view>

namespace grindforce {

//! Result of one control or compensation step. Steps never throw; they report through this code.
enum class Status : std::uint8_t {
  ok = 0,               //!< the step ran and its outputs are valid
  non_finite_input,     //!< an input was NaN or infinite; the last valid command is held
  input_out_of_range,   //!< an input was finite but outside its allowed range; command held
  non_finite_state,     //!< the update would have produced a non-finite value; command held
  output_out_of_range,  //!< the update would have moved the command past its limit; command held
  not_configured,       //!< step called before a successful configure()
};

//! A short, stable, lowercase name for a status, for logs and traces.
constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::non_finite_input: return "non_finite_input";
    case Status::input_out_of_range: return "input_out_of_range";
    case Status::non_finite_state: return "non_finite_state";
    case Status::output_out_of_range: return "output_out_of_range";
    case Status::not_configured: return "not_configured";
  }
  return "unknown";
}

}  // namespace grindforce
