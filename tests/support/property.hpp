// the property tests' case counts, scaled from the environment (GRINDFORCE_PROPERTY_SCALE).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace grindforce::test {

//! how many cases a property test draws: `n` times GRINDFORCE_PROPERTY_SCALE (a positive number,
//! default 1; e.g. 0.1 for a quick run, 10 for a long hunt), at least 1; throws on a bad value
inline int property_cases(int n) {
  const char* text = std::getenv("GRINDFORCE_PROPERTY_SCALE");
  if (text == nullptr || *text == '\0') return n;
  char* end = nullptr;
  const double scale = std::strtod(text, &end);
  if (*end != '\0' || !(scale > 0.0) || scale > 1000.0)
    throw std::invalid_argument(std::string("GRINDFORCE_PROPERTY_SCALE=") + text + ": expected a number in (0, 1000]");
  return std::max(1, static_cast<int>(scale * n));
}

}  // namespace grindforce::test
