#pragma once
//! \file json.hpp
//! \brief The two JSON primitives the project writes with: numbers (NaN as null) and strings.

#include <string>
#include <string_view>

namespace grindforce::io {

//! A JSON number, or null for NaN and the infinities.
std::string json_number(double v);
//! A JSON string literal, quoted, with the characters JSON requires escaped.
std::string json_string(std::string_view s);

}  // namespace grindforce::io
