#pragma once
//! \file scenario.hpp
//! \brief A simulation scenario: plant, sensor, desired force and the controllers it compares.
//!
//! Scenarios are YAML files (see `scenarios/`); the built-in ones are compiled into the library.
//! Loading is strict: every key must be known, every value of the right type and range, and every
//! error names the file, the key and the problem.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/core/force_profile.hpp"
#include "grindforce/core/impedance_params.hpp"
#include "grindforce/core/metrics.hpp"
#include "grindforce/io/key_reader.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/pad_plant.hpp"
#include "grindforce/sim/plant.hpp"
#include "grindforce/sim/position_loop.hpp"

namespace grindforce::sim {

//! Largest scenario file [bytes] (1 MiB; a scenario is a few KB): a larger one is refused unread.
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 20;
//! Most keys a scenario's YAML may expand to, aliases followed (a scenario has about a hundred).
inline constexpr std::size_t kMaxScenarioKeys = 10000;
//! Deepest nesting of mappings in a scenario (the built-in ones nest 4 deep).
inline constexpr std::size_t kMaxScenarioDepth = 16;
//! Most memory the runs of one command may hold [bytes] (2 GiB): traces and their CSV text.
inline constexpr std::size_t kMaxRunMemoryBytes = std::size_t{2} << 30;

//! Throws std::invalid_argument when `bytes` exceed kMaxRunMemoryBytes, saying that `what` would
//! need them, the estimate and the limit.
void require_memory_fits(std::size_t bytes, const std::string& what);

//! Parameters of the Panda plant (`plant.panda.*`).
struct PandaPlantParams {
  std::array<double, 3> path_start{0.4, 0.0, 0.2};  //!< where the path starts on the surface, base frame [m]
  double friction_ratio{0.3};                       //!< tangential grinding force over normal force [-]; 0..1
  int physics_substeps{2};                          //!< physics steps per control sample; 1..20
  double feed_heading_deg{0.0};  //!< the feed's direction in the base's xy plane, from +x towards +y [deg]; -180..180

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "plant.panda") const;
};

//! The schema of `plant.panda.*`'s numbers: what validate() checks and docs/parameters.md lists;
//! validate() also requires `path_start`'s three coordinates [m] to be finite.
inline constexpr std::array<ranges::Field<PandaPlantParams>, 3> kPandaPlantParameters{{
    {{"friction_ratio", "", ranges::closed(0.0, 1.0), "tangential grinding force over normal force", "panda"},
     &PandaPlantParams::friction_ratio},
    {{"physics_substeps", "", ranges::closed(1.0, 20.0), "physics steps per control sample", "panda"},
     nullptr,
     &PandaPlantParams::physics_substeps},
    {{"feed_heading_deg", "deg", ranges::closed(-180.0, 180.0),
      "the feed's direction in the base's xy plane, from +x towards +y", "panda"},
     &PandaPlantParams::feed_heading_deg},
}};

//! The plant: its model, robot position loop, contact environment and the initial gap.
struct PlantParams {
  PlantKind model{PlantKind::one_d};  //!< the plant's row of the plant table (plant.hpp)
  PandaPlantParams panda{};           //!< the arm's parameters (`plant.model: panda`)
  PadPlantParams pad{};               //!< the tool pad's parameters (`plant.model: pad`)
  PositionLoopParams robot{};         //!< the robot's position loop (`plant.robot.*`)
  EnvironmentParams environment{};    //!< the contact (`plant.environment.*`)
  double gap{0.0};                    //!< free distance from the tool's start to the surface [m]; >= 0
  //! the tool's mass beyond the sensor m_t [kg]; 0..100, the 1-D plant only: its sensor reads
  //! f_c + m_t x'', x'' the position's backward second difference (x(k) - 2 x(k-1) + x(k-2)) / ts^2
  double tool_mass{0.0};
};

//! The schema of `plant.*`'s own numbers.
inline constexpr std::array<ranges::Field<PlantParams>, 2> kPlantParameters{{
    {{"gap", "m", ranges::within(ranges::kLength), "free distance from the tool's start to the surface"},
     &PlantParams::gap},
    {{"tool_mass", "kg", ranges::closed(0.0, 100.0),
      "the tool's mass beyond the sensor m_t: the sensor reads f_c + m_t x'' (the 1-D plant; 0: none)"},
     &PlantParams::tool_mass},
}};

//! The schema of `force.*`, the desired force (core/force_profile.hpp).
inline constexpr std::array<ranges::Field<ForceProfile>, 3> kForceParameters{{
    {{"desired", "N", ranges::within(ranges::kForce), "desired force from t = 0, pressing-positive (required)"},
     &ForceProfile::desired},
    {{"step_time", "s", ranges::above(0.0), "time of a second step (inf: none)"},
     &ForceProfile::step_time,
     nullptr,
     [](const ForceProfile& f) noexcept { return f.step_time != std::numeric_limits<double>::infinity(); }},
    {{"step_value", "N", ranges::within(ranges::kForce), "desired force after step_time (default: desired)"},
     &ForceProfile::step_value},
}};

//! The schema of `metrics.*`, how runs are measured (core/metrics.hpp); Scenario::validate() also
//! keeps steady_after within the run (<= duration - sample_time).
inline constexpr std::array<ranges::Field<MetricsOptions>, 2> kMetricsParameters{{
    {{"band", "N", ranges::above(0.0), "settling band around the desired force, +-band"}, &MetricsOptions::band},
    {{"steady_after", "s", ranges::at_least(0.0), "start of the steady window after the step (nan: the settling time)"},
     &MetricsOptions::steady_after,
     nullptr,
     [](const MetricsOptions& m) noexcept { return !std::isnan(m.steady_after); }},
}};

//! The figures the paper reports for one controller, per step of the desired force.
struct PaperFigures {
  std::vector<double> overshoot_pct;  //!< overshoot per step [%]; empty if not reported
  std::vector<double> error_N;        //!< force error per step [N]; empty if not reported
};

//! One controller a scenario runs.
struct ControllerSpec {
  std::string name;          //!< key under `controllers` (e.g. "cic", "dpavic", "cic_ntd")
  ImpedanceParams params{};  //!< its law and parameters
  PaperFigures paper{};      //!< what the paper reports for it
};

//! What `grindforce identify` found for the cell (`identified:`): the ranges `tune` takes by default.
struct IdentifiedRanges {
  std::string source;        //!< the data it was identified from (`identified.source`)
  double stiffness_lo{0.0};  //!< the contact stiffness's 95 % interval, low end [N/m]; > 0
  double stiffness_hi{0.0};  //!< its high end [N/m]; >= stiffness_lo
  int delay_lo{0};           //!< the smallest command delay the data cannot reject [samples]; 0..64
  int delay_hi{0};           //!< the largest [samples]; delay_lo..64
};

//! A complete scenario.
struct Scenario {
  std::string name;                         //!< scenario name, e.g. "paper-6.1-flat"
  std::string description;                  //!< one paragraph: what it reproduces and the plant's reasons
  std::string source;                       //!< where it was loaded from ("built-in" or the file path)
  double duration{10.0};                    //!< simulated time [s]; > 0
  double sample_time{0.001};                //!< control period ts [s]; > 0
  std::uint64_t seed{1};                    //!< seed of the sensor noise
  ForceProfile force{};                     //!< the desired force
  PlantParams plant{};                      //!< the plant
  SensorParams sensor{};                    //!< the sensor
  MetricsOptions metrics{};                 //!< how runs are measured
  std::vector<ControllerSpec> controllers;  //!< the controllers compared, in file order
  //! the `process:` section's values, uninterpreted (process::read_process_params reads and checks
  //! them); std::nullopt when the scenario has none
  std::optional<std::vector<io::KeyEntry>> process;
  //! the `identified:` section of a cell `grindforce identify` wrote; std::nullopt when there is none
  std::optional<IdentifiedRanges> identified;

  //! Number of samples of a run.
  std::size_t samples() const noexcept;
  //! The memory one run holds at its peak [bytes]: the trace's columns (and the arm's samples) and
  //! their CSV text, sized for the longest rows; an upper bound, known before allocating.
  std::size_t run_memory_bytes() const noexcept;
  //! The tool's start position along the pressing axis [m]: the surface `plant.gap` beyond it
  //! (+0.0, not -0.0, without a gap).
  double x_start() const noexcept { return 0.0 - plant.gap; }
  //! The controller named `name`, or nullptr.
  const ControllerSpec* find_controller(std::string_view name) const noexcept;
  //! Checks the whole scenario, a run's memory included (require_memory_fits); throws
  //! std::invalid_argument naming the key and the range.
  void validate() const;
};

//! The schema of a scenario's top-level numbers; validate() also bounds duration / sample_time to
//! 1..1e8 samples and a run's memory. `sample_time` is the laws' ts (kSampleTimeParameter).
inline constexpr std::array<ranges::Field<Scenario>, 2> kScenarioParameters{{
    {{"duration", "s", ranges::open(0.0, 1e5 * 3600.0), "simulated time (required)"}, &Scenario::duration},
    {{"sample_time", "s", kSampleTimeParameter.allowed, "control period ts (required)"}, &Scenario::sample_time},
}};

//! Names of the built-in scenarios, in their canonical order.
std::vector<std::string> builtin_scenario_names();

//! The YAML text of a built-in scenario, or std::nullopt.
std::optional<std::string_view> builtin_scenario_text(std::string_view name);

//! A `--set KEY=VALUE` override, or a key of an override file (its origin "FILE:LINE"), as the key
//! reader applies it.
using Override = io::KeyOverride;

//! Parses "KEY=VALUE"; throws std::invalid_argument when there is no '=' or the key is empty.
Override parse_override(std::string_view text);

//! Loads a scenario from YAML text. `source` names it in error messages. Throws
//! std::invalid_argument with "<source>: key '<key>': <problem>" on any error.
Scenario parse_scenario(std::string_view yaml, std::string_view source, const std::vector<Override>& overrides = {});

//! Loads a built-in scenario by name, or else a YAML file by path, then applies the overrides.
Scenario load_scenario(std::string_view name_or_path, const std::vector<Override>& overrides = {});

//! The scenario under the spec's default reading of the contact transition: every adaptive law
//! adapts from t = 0 (adapt_from_contact off) on the reference its law's table row defaults to (the
//! NTD on or off as LawTraits::ntd_by_default). std::nullopt when no controller reads differently.
std::optional<Scenario> spec_default_reading(const Scenario& scenario);

}  // namespace grindforce::sim
