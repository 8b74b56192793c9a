#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "commands.hpp"

namespace grindforce::cli {

std::vector<sim::Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<sim::Override> out;
  for (const auto& s : sets) out.push_back(sim::parse_override(s));
  return out;
}

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw std::runtime_error(dir + ": cannot create the output directory" + (ec ? ": " + ec.message() : ""));
}

}  // namespace grindforce::cli
