#pragma once
//! \file family.hpp
//! \brief A family of cells: a base scenario and distributions over its plant's and sensor's
//! parameters, each cell the base with `--set`-style overrides of what was drawn for it.
//!
//! A family file (families/*.yaml, the built-in ones compiled in) reads strictly:
//! `name`, `description`, `base` (a built-in scenario or a scenario file, relative to the family
//! file), `controllers` (sets in the scenario's syntax for laws the base lacks, added to it) and
//! `parameters` (scenario key -> `{distribution: uniform | log_uniform | integer, lo, hi}` or
//! `{distribution: fixed, value}`), read through io::KeyReader. An unknown key (named with its line), an
//! empty or reversed range, or a range outside the key's schema range (its table row, as
//! docs/parameters.md lists it) is refused naming the key.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/io/key_reader.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::study {

//! How a parameter is drawn.
enum class Distribution {
  uniform,      //!< uniform over [lo, hi]
  log_uniform,  //!< uniform in log over [lo, hi], 0 < lo
  integer,      //!< a whole number, each of lo..hi equally likely
  fixed,        //!< always `value`
};

//! The distributions' names, as a family file and the study's report spell them.
inline constexpr io::NameTable<Distribution, 4> kDistributionNames{{
    {"uniform", Distribution::uniform},
    {"log_uniform", Distribution::log_uniform},
    {"integer", Distribution::integer},
    {"fixed", Distribution::fixed},
}};

//! One drawn parameter of a family.
struct ParameterDistribution {
  std::string key;                                   //!< its scenario key, e.g. "plant.environment.stiffness"
  Distribution distribution{Distribution::uniform};  //!< how it is drawn
  double lo{0.0};                                    //!< low end [the key's unit]; the value when fixed
  double hi{0.0};                                    //!< high end [the key's unit]; the value when fixed
  bool whole{false};                                 //!< the key takes whole numbers (delays, seed)
};

//! A family of cells.
struct Family {
  std::string name;                               //!< the family's name
  std::string description;                        //!< what cells it stands for
  std::string source;                             //!< where it was read from ("built-in" or the path)
  std::string base;                               //!< the base scenario as the file names it
  std::string base_yaml;                          //!< the base scenario's YAML with the family's controllers
  sim::Scenario base_scenario;                    //!< the base scenario as parsed from base_yaml
  std::vector<ParameterDistribution> parameters;  //!< what each cell draws, in file order
};

//! One cell of a family: the base with the overrides of its drawn parameters.
struct Cell {
  std::size_t index{0};                  //!< its index in its sample (study or training)
  bool training{false};                  //!< drawn for a family-wide tuning (never evaluated there)
  std::vector<double> values;            //!< the drawn values, in the order of Family::parameters
  std::vector<sim::Override> overrides;  //!< the same as `--set KEY=VALUE`, exact to the last bit
  sim::Scenario scenario;                //!< the cell's scenario
};

//! Names of the built-in families ("paper-cells", "panda-cells").
std::vector<std::string> builtin_family_names();

//! The YAML text of a built-in family, or std::nullopt.
std::optional<std::string_view> builtin_family_text(std::string_view name);

//! Parses a family from YAML text; `source` names it in errors and `directory` resolves a relative
//! `base` path. Throws std::invalid_argument "<source>: key '<key>': <problem>".
Family parse_family(std::string_view yaml, std::string_view source, const std::string& directory = ".");

//! Loads a built-in family by name, or else a family file by path.
Family load_family(std::string_view name_or_path);

//! The cell `index` of a sample (the study's cells, or the training sample when `training`): its own
//! random stream from (seed, sample, index), so a cell never depends on how many cells are drawn.
Cell draw_cell(const Family& family, std::uint64_t seed, std::size_t index, bool training = false);

//! A drawn value as override text: whole numbers as integers, others with 17 significant digits.
std::string override_text(const ParameterDistribution& parameter, double value);

}  // namespace grindforce::study
