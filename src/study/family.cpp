#include "grindforce/study/family.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/io/key_reader.hpp"
#include "grindforce/io/text_file.hpp"

namespace grindforce::study {
namespace {

// a key a family may draw, its allowed range [its unit] and whether it takes whole numbers
struct DrawableKey {
  std::string_view key;
  ranges::Range range;
  bool whole;
  std::string_view unit;
};

// the largest seed a family may draw: exact as a double
constexpr double kMaxSeed = 9007199254740992.0;

// the scenario key `key` as its schema row in `table` gives it (the row named by the key's last part,
// its ends numbers): its range, its unit and whether it takes whole numbers
template <class S, std::size_t N>
constexpr DrawableKey drawn(std::string_view key, const std::array<ranges::Field<S>, N>& table) {
  const std::string_view row = key.substr(key.rfind('.') + 1);
  for (const auto& f : table)
    if (f.spec.key == row && f.spec.allowed.lo_ref.empty() && f.spec.allowed.hi_ref.empty())
      return {key, {f.spec.allowed.lo, f.spec.allowed.hi}, f.whole != nullptr, f.spec.unit};
  throw std::logic_error("schema: no row '" + std::string(row) + "' with numeric ends");
}

// the keys a family draws, each from its schema row; the noise (bounded by the sensor's range in the
// schema) by the largest range, and the seed, which has no row
constexpr std::array<DrawableKey, 15> kKeys{{
    drawn("plant.environment.stiffness", sim::kEnvironmentParameters),
    drawn("plant.environment.damping", sim::kEnvironmentParameters),
    drawn("plant.gap", sim::kPlantParameters),
    drawn("plant.environment.surface.amplitude", sim::kSurfaceParameters),
    drawn("plant.environment.surface.wavelength", sim::kSurfaceParameters),
    drawn("plant.robot.natural_frequency_hz", sim::kPositionLoopParameters),
    drawn("plant.robot.damping_ratio", sim::kPositionLoopParameters),
    drawn("plant.robot.delay_samples", sim::kPositionLoopParameters),
    drawn("plant.pad.stiffness", sim::kPadParameters),
    drawn("plant.pad.damping", sim::kPadParameters),
    drawn("plant.panda.friction_ratio", sim::kPandaPlantParameters),
    drawn("sensor.cutoff_hz", sim::kSensorParameters),
    drawn("sensor.delay_samples", sim::kSensorParameters),
    {"sensor.noise_std", {0.0, ranges::kSensorRange.hi}, false, "N"},
    {"seed", {0.0, kMaxSeed}, true, ""},
}};

const DrawableKey* drawable(std::string_view key) {
  for (const auto& k : kKeys)
    if (k.key == key) return &k;
  return nullptr;
}

std::string drawable_names() {
  std::string out;
  for (const auto& k : kKeys) out += (out.empty() ? "" : ", ") + std::string(k.key);
  return out;
}

// "<source>:<line>: key '<key>': <problem>"
[[noreturn]] void fail(const std::string& source, const YAML::Node& node, const std::string& key,
                       const std::string& problem) {
  const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
  throw std::invalid_argument(line > 0 ? fmt::format("{}:{}: key '{}': {}", source, line, key, problem)
                                       : fmt::format("{}: key '{}': {}", source, key, problem));
}

// "SOURCE:LINE: key 'k'", as the key reader names where a key was given
std::string where(const std::string& source, const YAML::Node& node, const std::string& key) {
  return fmt::format("{}:{}: key '{}'", source, node.Mark().line + 1, key);
}

// the family's values as the key reader reads them: each scalar with its line, a parameter's members
// under "parameters.KEY." (its KEY dotted, as the scenario spells it); `controllers` is merged as YAML
std::vector<io::KeyEntry> family_entries(const std::string& source, const YAML::Node& root) {
  std::vector<io::KeyEntry> out;
  for (const auto& m : root) {
    const std::string key = m.first.as<std::string>();
    // the controllers are the scenario's syntax, merged into the base below
    if (key == "controllers") continue;
    // each drawn parameter's members
    if (key == "parameters" && m.second.IsMap()) {
      for (const auto& p : m.second) {
        const std::string name = p.first.as<std::string>();
        if (!p.second.IsMap())
          fail(source, p.first, name,
               "expected {distribution: ..., lo: ..., hi: ...} or {distribution: fixed, value: ...}");
        for (const auto& member : p.second) {
          const std::string k = "parameters." + name + "." + member.first.as<std::string>();
          if (!member.second.IsScalar()) fail(source, member.first, k, "expected a number or a name");
          out.push_back({k, member.second.Scalar(), where(source, member.first, k)});
        }
      }
      continue;
    }
    // the family's own values, and any key it does not know (the reader names it)
    if (m.second.IsScalar()) {
      out.push_back({key, m.second.Scalar(), where(source, m.first, key)});
    } else if (key != "parameters") {
      fail(source, m.first, key, "expected a text value");
    }
  }
  return out;
}

// one parameter's distribution through the reader, checked against the key's schema range
ParameterDistribution read_parameter(io::KeyReader& in, const std::string& source, const std::string& key,
                                     const YAML::Node& node) {
  const DrawableKey* k = drawable(key);
  if (k == nullptr) fail(source, node, key, fmt::format("unknown parameter (a family draws: {})", drawable_names()));
  ParameterDistribution p;
  p.key = key;
  p.whole = k->whole;
  // its distribution by name, then the members that distribution takes (finish() names any other)
  const std::string prefix = "parameters." + key + ".";
  if (!in.has(prefix + "distribution"))
    in.fail(prefix + "distribution", "missing (one of " + io::table_names(kDistributionNames) + ")");
  p.distribution = in.choice(prefix + "distribution", kDistributionNames, Distribution::uniform);
  if (p.distribution == Distribution::fixed) {
    p.lo = p.hi = in.number(prefix + "value");
  } else {
    p.lo = in.number(prefix + "lo");
    p.hi = in.number(prefix + "hi");
  }
  if (!std::isfinite(p.lo) || !std::isfinite(p.hi))
    fail(source, node, key, fmt::format("[{:g}, {:g}] is not finite", p.lo, p.hi));
  // a range that holds values, inside the schema's range, whole where the key is
  if (p.distribution != Distribution::fixed && !(p.lo < p.hi) &&
      !(p.distribution == Distribution::integer && p.lo == p.hi))
    fail(source, node, key,
         fmt::format("the range [{:g}, {:g}] is empty or reversed: give lo < hi (or a fixed value)", p.lo, p.hi));
  if (p.lo < k->range.lo || p.hi > k->range.hi)
    fail(source, node, key,
         fmt::format("[{:g}, {:g}]{}{} is outside the physical range [{:g}, {:g}]{}{}", p.lo, p.hi,
                     k->unit.empty() ? "" : " ", k->unit, k->range.lo, k->range.hi, k->unit.empty() ? "" : " ", k->unit));
  if (p.distribution == Distribution::log_uniform && !(p.lo > 0.0))
    fail(source, node, key, fmt::format("a log_uniform range needs lo > 0, got lo = {:g}", p.lo));
  if (p.distribution == Distribution::integer && !k->whole)
    fail(source, node, key, "an integer distribution is for whole-number keys (delays, seed); use uniform");
  if (k->whole && (p.lo != std::floor(p.lo) || p.hi != std::floor(p.hi)))
    fail(source, node, key, fmt::format("[{:g}, {:g}]: the key takes whole numbers", p.lo, p.hi));
  if (k->whole && p.distribution != Distribution::integer && p.distribution != Distribution::fixed)
    fail(source, node, key, "a whole-number key is drawn by an integer distribution (or fixed)");
  return p;
}

// the base scenario's YAML text, found by name or path
std::string base_text(const std::string& source, const YAML::Node& node, const std::string& base,
                      const std::string& directory) {
  if (const auto text = sim::builtin_scenario_text(base)) return std::string(*text);
  std::filesystem::path path(base);
  if (path.is_relative()) path = std::filesystem::path(directory) / path;
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(path, ec)))
    fail(source, node, "base",
         fmt::format("'{}' is neither a built-in scenario nor a file ({} does not exist)", base, path.string()));
  return io::read_text_file(path, sim::kMaxScenarioBytes, "base scenario");
}

}  // namespace

Family parse_family(std::string_view yaml, std::string_view source_view, const std::string& directory) {
  const std::string source(source_view);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(fmt::format("{}:{}: YAML syntax error: {}", source, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw std::invalid_argument(source + ": a family must be a YAML mapping");
  // the family's own values through the key reader, each with its line
  const std::vector<io::KeyEntry> entries = family_entries(source, root);
  io::KeyReader in(source, entries, {.document = "family"});
  Family f;
  f.source = source;
  f.name = in.text("name", std::filesystem::path(source).stem().string());
  f.description = in.text("description", "");
  if (!in.has("base")) fail(source, root, "base", "missing (a built-in scenario or a scenario file)");
  f.base = in.text("base", "");
  // the base with the family's controllers added (a law it lacks), as one scenario
  YAML::Node scenario = YAML::Load(base_text(source, root["base"], f.base, directory));
  if (const YAML::Node extra = root["controllers"]) {
    if (!extra.IsMap()) fail(source, extra, "controllers", "expected a mapping of controllers");
    for (const auto& c : extra) {
      const std::string name = c.first.as<std::string>();
      if (scenario["controllers"][name])
        fail(source, c.first, "controllers." + name,
             fmt::format("the base {} has a controller '{}' already", f.base, name));
      scenario["controllers"][name] = c.second;
    }
  }
  YAML::Emitter out;
  out << scenario;
  f.base_yaml = std::string(out.c_str()) + "\n";
  f.base_scenario = sim::parse_scenario(f.base_yaml, f.base + " (with the family's controllers)");
  // the distributions, each key once
  if (!root["parameters"] || !root["parameters"].IsMap() || root["parameters"].size() == 0)
    fail(source, root["parameters"], "parameters", "missing or empty (at least one drawn parameter)");
  for (const auto& m : root["parameters"]) {
    const std::string key = "parameters." + m.first.as<std::string>();
    ParameterDistribution p = read_parameter(in, source, m.first.as<std::string>(), m.first);
    for (const auto& q : f.parameters)
      if (q.key == p.key) fail(source, m.first, key, "given twice");
    f.parameters.push_back(std::move(p));
  }
  // nothing the family does not know, named with its line
  in.finish();
  // a cell at the corners parses: the base takes every key
  std::vector<sim::Override> corner;
  for (const auto& p : f.parameters) corner.push_back({p.key, override_text(p, p.lo), ""});
  sim::parse_scenario(f.base_yaml, source + ", every parameter at its low end", corner);
  corner.clear();
  for (const auto& p : f.parameters) corner.push_back({p.key, override_text(p, p.hi), ""});
  sim::parse_scenario(f.base_yaml, source + ", every parameter at its high end", corner);
  return f;
}

Family load_family(std::string_view name_or_path) {
  if (const auto text = builtin_family_text(name_or_path)) {
    Family f = parse_family(*text, std::string(name_or_path) + " (built-in)");
    f.source = "built-in";
    return f;
  }
  const std::string path(name_or_path);
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(path, ec)))
    throw std::invalid_argument(fmt::format("{}: cannot read the file, and it is not a built-in family ({})", path,
                                            fmt::join(builtin_family_names(), ", ")));
  const std::string text = io::read_text_file(path, sim::kMaxScenarioBytes, "family file");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parse_family(text, path, parent.empty() ? std::string(".") : parent.string());
}

std::string override_text(const ParameterDistribution& parameter, double value) {
  if (parameter.whole) return fmt::format("{}", static_cast<long long>(value));
  return fmt::format("{:.17g}", value);
}

Cell draw_cell(const Family& family, std::uint64_t seed, std::size_t index, bool training) {
  // the cell's own stream: seed, sample and index mixed by splitmix64
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + (training ? 0xD1B54A32D192ED03ULL : 0ULL) +
                    static_cast<std::uint64_t>(index) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  RandomEngine rng(z ^ (z >> 31));
  Cell cell;
  cell.index = index;
  cell.training = training;
  // one uniform per parameter, in file order, whatever its distribution
  for (const auto& p : family.parameters) {
    const double u = uniform_open01(rng);
    double v = p.lo;
    switch (p.distribution) {
      case Distribution::uniform: v = p.lo + (p.hi - p.lo) * u; break;
      case Distribution::log_uniform: v = p.lo * std::pow(p.hi / p.lo, u); break;
      case Distribution::integer: v = std::min(p.hi, p.lo + std::floor(u * (p.hi - p.lo + 1.0))); break;
      case Distribution::fixed: v = p.lo; break;
    }
    // the value the override text gives back, so the row reproduces exactly
    const std::string text = override_text(p, v);
    cell.values.push_back(std::stod(text));
    cell.overrides.push_back({p.key, text, ""});
  }
  cell.scenario = sim::parse_scenario(family.base_yaml,
                                      fmt::format("{} {} cell {}", family.name, training ? "training" : "study", index),
                                      cell.overrides);
  return cell;
}

}  // namespace grindforce::study
