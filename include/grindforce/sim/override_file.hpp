#pragma once
//! \file override_file.hpp
//! \brief A file of scenario overrides (`--set-file`): what `grindforce tune` writes as tuned.yaml.

#include <cstddef>
#include <string_view>
#include <vector>

#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

//! The longest dotted key an override file may give [characters]; a scenario's keys are under 64.
inline constexpr std::size_t kMaxOverrideKeyBytes = 1024;

//! Reads a YAML mapping of overrides: dotted keys (`controllers.dpavic.b: 7.5`) or nested maps
//! (`controllers: {dpavic: {b: 7.5}}`), in file order, as if each were a `--set KEY=VALUE`; each
//! override's origin is "<source>:<line>" of its key, so a later error names the file and the line.
//! Reads the parser's events as they come (no tree): time linear in the text, memory bounded by
//! the limits below. Throws std::invalid_argument "<source>[:<line>][: key '<key>']: <problem>"
//! when the text is above io::kMaxOverrideFileBytes, is not YAML or not one mapping, holds no
//! override (empty or comments only), nests deeper than kMaxScenarioDepth levels, gives a key
//! twice, a key longer than kMaxOverrideKeyBytes, more than kMaxScenarioKeys overrides, or an
//! alias.
std::vector<Override> parse_override_file(std::string_view yaml, std::string_view source);

//! parse_override_file() of the file at `path`, read by io::read_text_file (a regular file of at
//! most io::kMaxOverrideFileBytes: a directory, a device or a FIFO is refused naming the path).
std::vector<Override> read_override_file(std::string_view path);

}  // namespace grindforce::sim
