#include "grindforce/sim/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "grindforce/core/validation.hpp"
#include "grindforce/io/key_reader.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/scenario_names.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::sim {
namespace {

// the refusal of a file over kMaxScenarioBytes
std::string too_large(const std::string& source, std::uintmax_t bytes) {
  return source + ": " + std::to_string(bytes) + " bytes is too large for a scenario (the limit is " +
         std::to_string(kMaxScenarioBytes) + " bytes; a scenario is a few KB)";
}

// the `identified:` section (identify/cell_output.hpp): tune's default ranges from the intervals
std::optional<IdentifiedRanges> read_identified(io::KeyReader& in) {
  if (!in.has("identified.stiffness") && !in.has("identified.delay_samples") && !in.has("identified.source"))
    return std::nullopt;
  IdentifiedRanges r;
  r.source = in.text("identified.source", "");
  // the stiffness interval: two numbers, 0 < lo <= hi
  const auto k = in.numbers("identified.stiffness");
  if (k.size() != 2 || !(k[0] > 0.0) || !(k[0] <= k[1]) || !std::isfinite(k[1]))
    in.fail("identified.stiffness", "expected [LO, HI] in N/m with 0 < LO <= HI (the 95 % interval)");
  r.stiffness_lo = k[0];
  r.stiffness_hi = k[1];
  // the delays: two whole samples, 0 <= lo <= hi <= 64
  const auto d = in.numbers("identified.delay_samples");
  const double max_delay = PositionLoopParams::kMaxDelay;
  if (d.size() != 2 || !(d[0] >= 0.0) || !(d[0] <= d[1]) || !(d[1] <= max_delay) || d[0] != std::floor(d[0]) ||
      d[1] != std::floor(d[1]))
    in.fail("identified.delay_samples", "expected [LO, HI] in whole samples with 0 <= LO <= HI <= 64");
  r.delay_lo = static_cast<int>(d[0]);
  r.delay_hi = static_cast<int>(d[1]);
  return r;
}

// an integer of a schema table's row `key` under `prefix`, read within the row's range (0 too where it
// switches off) so that it narrows safely; the message adds the row's unit
template <class S, std::size_t N>
int whole(io::KeyReader& in, const std::string& prefix, const std::array<ranges::Field<S>, N>& table,
          std::string_view key, int fallback) {
  for (const auto& f : table) {
    if (f.spec.key != key) continue;
    const ranges::Allowed& a = f.spec.allowed;
    const auto lo = static_cast<long long>(a.zero_off ? std::min(0.0, a.lo) : a.lo);
    const auto hi = static_cast<long long>(a.hi);
    return static_cast<int>(in.integer(prefix + std::string(key), fallback, lo, hi, f.spec.unit));
  }
  throw std::logic_error("schema: no field '" + std::string(key) + "' under " + prefix);
}

ControllerSpec read_controller(io::KeyReader& in, const std::string& name, double ts) {
  const std::string p = "controllers." + name + ".";
  ControllerSpec c;
  c.name = name;
  // the law block, read as a runtime config's `control:` is
  c.params = io::read_law_block(in, p, name, ts);
  // what the paper reports for it
  c.paper.overshoot_pct = in.numbers(p + "paper.overshoot_pct");
  c.paper.error_N = in.numbers(p + "paper.error_N");
  return c;
}

}  // namespace

std::optional<Scenario> spec_default_reading(const Scenario& scenario) {
  Scenario out = scenario;
  bool changed = false;
  for (auto& c : out.controllers) {
    ImpedanceParams& p = c.params;
    const LawTraits& t = law_traits(p.law);
    if (!t.adaptive) continue;
    changed = changed || p.adapt_from_contact || p.use_ntd != t.ntd_by_default;
    p.adapt_from_contact = false;
    p.use_ntd = t.ntd_by_default;
  }
  if (!changed) return std::nullopt;
  return out;
}

std::size_t Scenario::samples() const noexcept { return static_cast<std::size_t>(std::llround(duration / sample_time)); }

std::size_t Scenario::run_memory_bytes() const noexcept {
  // the trace's ten columns and a CSV row each; the arm's samples and their rows too
  std::size_t per_sample = 10 * sizeof(double) + kTraceCsvRowBytes;
  if (plant_traits(plant.model).arm) per_sample += sizeof(ArmSample) + kJointsCsvRowBytes;
  return samples() * per_sample;
}

void require_memory_fits(std::size_t bytes, const std::string& what) {
  if (bytes <= kMaxRunMemoryBytes) return;
  std::ostringstream gib;
  gib.setf(std::ios::fixed);
  gib.precision(1);
  gib << static_cast<double>(bytes) / static_cast<double>(std::size_t{1} << 30);
  throw std::invalid_argument(
      what + " would hold about " + gib.str() + " GiB in memory (the trace and its CSV text), more than the limit of " +
      std::to_string(kMaxRunMemoryBytes >> 30) + " GiB: shorten the duration or lengthen sample_time");
}

const ControllerSpec* Scenario::find_controller(std::string_view wanted) const noexcept {
  for (const auto& c : controllers)
    if (c.name == wanted) return &c;
  return nullptr;
}

void Scenario::validate() const {
  namespace v = grindforce::validation;
  // the timing, its number of samples and a run's memory
  for (const auto& f : kScenarioParameters)
    v::require_allowed(f.spec.key, f.value(*this), f.spec.allowed, f.spec.allowed.lo, f.spec.allowed.hi, f.spec.unit);
  v::require_closed_interval("duration / sample_time", duration / sample_time, 1.0, 1e8);
  require_memory_fits(run_memory_bytes(), "duration / sample_time = " + std::to_string(samples()) + " samples: a run");
  // the desired force and every part of the plant and the sensor, each by its table
  v::require_fields("force", force, kForceParameters);
  v::require_fields("plant", plant, kPlantParameters);
  if (plant.tool_mass != 0.0 && plant.model != PlantKind::one_d)
    throw std::invalid_argument("plant.tool_mass = " + v::show(plant.tool_mass) + " kg on the " +
                                std::string(plant_traits(plant.model).title) +
                                ": the tool's mass beyond the sensor is a term of the 1-D plant only (plant.model: "
                                "1d); the arm's tool has its own mass (sensor.gravity.truth)");
  plant.robot.validate("plant.robot");
  plant.panda.validate("plant.panda");
  plant.pad.validate("plant.pad");
  plant.environment.validate("plant.environment");
  sensor.validate("sensor");
  sensor.gravity.validate("sensor.gravity");
  require_cutoff_below_nyquist(sensor, sample_time, "sensor");
  // an arc must span the whole path: |s - center| < radius from s = 0 to the path's end
  const SurfaceParams& surf = plant.environment.surface;
  if (surf.profile == SurfaceProfile::arc) {
    const double reach = std::max(std::abs(surf.center), std::abs(surf.feed_speed * duration - surf.center));
    v::require_greater("plant.environment.surface.radius", surf.radius, reach);
  }
  v::require_fields("metrics", metrics, kMetricsParameters);
  // the steady window must hold samples, or every steady metric is NaN
  if (!std::isnan(metrics.steady_after))
    v::require_closed_interval("metrics.steady_after", metrics.steady_after, 0.0, duration - sample_time);
  if (controllers.empty()) throw std::invalid_argument("controllers: at least one controller is required");
  // names become output folders: plain, portable file names only
  auto check_name = [](const std::string& key, const std::string& value) {
    const bool plain = !value.empty() && std::isalnum(static_cast<unsigned char>(value.front())) && value.size() <= 100 &&
                       std::all_of(value.begin(), value.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
                       });
    if (!plain)
      throw std::invalid_argument(
          key + " = '" + value +
          "' is not a plain name: use at most 100 letters, digits, '.', '_' and '-', starting with a letter or "
          "a digit (it names output folders)");
  };
  check_name("name", name);
  for (const auto& c : controllers) check_name("controllers." + c.name, c.name);
  for (const auto& c : controllers) c.params.validate("controllers." + c.name);
}

void PandaPlantParams::validate(std::string_view prefix) const {
  namespace v = grindforce::validation;
  // the path's start, then the table's numbers
  for (double x : path_start) v::require_finite(std::string(prefix) + ".path_start", x);
  v::require_fields(prefix, *this, kPandaPlantParameters);
}

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw std::invalid_argument("--set " + std::string(text) + ": expected KEY=VALUE");
  return Override{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Scenario parse_scenario(std::string_view yaml, std::string_view source, const std::vector<Override>& overrides) {
  const std::string src(source);
  if (yaml.size() > kMaxScenarioBytes) throw std::invalid_argument(too_large(src, yaml.size()));
  io::KeyReader in(src, yaml, {.document = "scenario", .max_keys = kMaxScenarioKeys, .max_depth = kMaxScenarioDepth});
  for (const auto& o : overrides) in.apply(o);

  Scenario s;
  s.source = src;
  // identity and timing
  s.name = in.text("name", std::filesystem::path(src).stem().string());
  s.description = in.text("description", "");
  s.duration = in.number("duration");
  s.sample_time = in.number("sample_time");
  s.seed = static_cast<std::uint64_t>(in.integer("seed", 1, 0, std::numeric_limits<long long>::max()));

  // the desired force
  s.force.desired = in.number("force.desired");
  s.force.step_time = in.number("force.step_time", s.force.step_time);
  s.force.step_value = in.number("force.step_value", s.force.desired);

  // the plant model, by the plant table's names, then the arm's parameters
  std::vector<std::string_view> plant_names;
  for (const PlantTraits& t : kPlants) plant_names.push_back(t.name);
  s.plant.model = kPlants[in.choice_index("plant.model", plant_names, 0)].kind;
  PandaPlantParams& panda = s.plant.panda;
  if (in.has("plant.panda.path_start")) {
    const auto start = in.numbers("plant.panda.path_start");
    if (start.size() != 3) in.fail("plant.panda.path_start", "expected a list of 3 numbers [x, y, z]");
    std::copy(start.begin(), start.end(), panda.path_start.begin());
  }
  panda.friction_ratio = in.number("plant.panda.friction_ratio", panda.friction_ratio);
  panda.physics_substeps = whole(in, "plant.panda.", kPandaPlantParameters, "physics_substeps", panda.physics_substeps);
  panda.feed_heading_deg = in.number("plant.panda.feed_heading_deg", panda.feed_heading_deg);
  // the tool pad (plant.model: pad)
  PadPlantParams& pad = s.plant.pad;
  pad.stiffness = in.number("plant.pad.stiffness", pad.stiffness);
  pad.damping = in.number("plant.pad.damping", pad.damping);
  pad.mass = in.number("plant.pad.mass", pad.mass);
  pad.substeps = whole(in, "plant.pad.", kPadParameters, "substeps", pad.substeps);

  // the robot
  PositionLoopParams& robot = s.plant.robot;
  robot.model = in.choice("plant.robot.model", kPositionLoopNames, PositionLoopKind::ideal);
  robot.natural_frequency_hz = in.number("plant.robot.natural_frequency_hz", robot.natural_frequency_hz);
  robot.damping_ratio = in.number("plant.robot.damping_ratio", robot.damping_ratio);
  robot.velocity_feedforward = in.number("plant.robot.velocity_feedforward", robot.velocity_feedforward);
  robot.delay_samples = whole(in, "plant.robot.", kPositionLoopParameters, "delay_samples", 0);

  // the environment and its surface
  EnvironmentParams& env = s.plant.environment;
  env.stiffness = in.number("plant.environment.stiffness");
  env.damping = in.number("plant.environment.damping", 0.0);
  SurfaceParams& surf = env.surface;
  surf.profile = in.choice("plant.environment.surface.profile", kSurfaceProfileNames, SurfaceProfile::flat);
  surf.feed_speed = in.number("plant.environment.surface.feed_speed", surf.feed_speed);
  surf.angle_deg = in.number("plant.environment.surface.angle_deg", surf.angle_deg);
  surf.radius = in.number("plant.environment.surface.radius", surf.radius);
  surf.center = in.number("plant.environment.surface.center", surf.center);
  surf.convex = in.boolean("plant.environment.surface.convex", surf.convex);
  surf.amplitude = in.number("plant.environment.surface.amplitude", surf.amplitude);
  surf.wavelength = in.number("plant.environment.surface.wavelength", surf.wavelength);
  StiffnessDisturbance& dist = env.disturbance;
  dist.kind = in.choice("plant.environment.disturbance.kind", kDisturbanceNames, DisturbanceKind::none);
  dist.start = in.number("plant.environment.disturbance.start", dist.start);
  dist.delta = in.number("plant.environment.disturbance.delta", dist.delta);
  dist.amplitude = in.number("plant.environment.disturbance.amplitude", dist.amplitude);
  dist.frequency_hz = in.number("plant.environment.disturbance.frequency_hz", dist.frequency_hz);
  StiffnessPatch& patch = env.patch;
  patch.enabled = in.boolean("plant.environment.patch.enabled", patch.enabled);
  patch.start = in.number("plant.environment.patch.start", patch.start);
  patch.length = in.number("plant.environment.patch.length", patch.length);
  patch.stiffness = in.number("plant.environment.patch.stiffness", patch.stiffness);
  patch.edge = in.number("plant.environment.patch.edge", patch.edge);
  ThinWallParams& wall = env.thin_wall;
  wall.enabled = in.boolean("plant.environment.thin_wall.enabled", wall.enabled);
  wall.stiffness = in.number("plant.environment.thin_wall.stiffness", wall.stiffness);
  wall.frequency_hz = in.number("plant.environment.thin_wall.frequency_hz", wall.frequency_hz);
  wall.damping_ratio = in.number("plant.environment.thin_wall.damping_ratio", wall.damping_ratio);
  s.plant.gap = in.number("plant.gap", 0.0);
  s.plant.tool_mass = in.number("plant.tool_mass", 0.0);

  // the sensor
  SensorParams& sensor = s.sensor;
  sensor.model = in.choice("sensor.model", kSensorModelNames, SensorModelKind::ideal);
  sensor.noise_std = in.number("sensor.noise_std", sensor.noise_std);
  sensor.bias = in.number("sensor.bias", sensor.bias);
  sensor.bits = whole(in, "sensor.", kSensorParameters, "bits", sensor.bits);
  sensor.range = in.number("sensor.range", sensor.range);
  sensor.cutoff_hz = in.number("sensor.cutoff_hz", sensor.cutoff_hz);
  sensor.delay_samples = whole(in, "sensor.", kSensorParameters, "delay_samples", 0);

  // the tool's weight and the drift as the tool tilts (opt-in)
  SensorGravityParams& gravity = sensor.gravity;
  gravity.enabled = in.boolean("sensor.gravity.enabled", gravity.enabled);
  const GravityCorrection full = GravityCorrection::identified;
  gravity.compensation = in.choice("sensor.gravity.compensation", kGravityCorrectionNames, full);
  gravity.calibration_poses = whole(in, "sensor.gravity.", kSensorGravityParameters, "calibration_poses", 10);
  gravity.calibration_max_tilt_deg = in.number("sensor.gravity.calibration_max_tilt_deg",
                                               gravity.calibration_max_tilt_deg);
  gravity.calibration_force_noise = in.number("sensor.gravity.calibration_force_noise", gravity.calibration_force_noise);
  gravity.calibration_torque_noise = in.number("sensor.gravity.calibration_torque_noise",
                                               gravity.calibration_torque_noise);
  gravity.calibration_seed = static_cast<std::uint64_t>(
      in.integer("sensor.gravity.calibration_seed", 1, 0, std::numeric_limits<long long>::max()));

  // how runs are measured
  s.metrics.band = in.number("metrics.band", s.metrics.band);
  s.metrics.steady_after = in.number("metrics.steady_after", s.metrics.steady_after);

  // the process section, read by the process part (process/process_params.hpp)
  s.process = in.section("process");
  // what identify found, for tune's default ranges
  s.identified = read_identified(in);

  // the controllers, in file order
  for (const auto& name : in.children("controllers")) s.controllers.push_back(read_controller(in, name, s.sample_time));
  if (s.controllers.empty()) in.fail("controllers", "missing (at least one controller is required)");

  // nothing left over, then every range
  in.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    // a range refused names its key first: it is named where it was given (its line, an override
    // file's line or --set)
    throw std::invalid_argument(in.located(e.what()));
  }
  return s;
}

Scenario load_scenario(std::string_view name_or_path, const std::vector<Override>& overrides) {
  if (const auto text = builtin_scenario_text(name_or_path)) {
    Scenario s = parse_scenario(*text, std::string(name_or_path) + " (built-in)", overrides);
    s.source = "built-in";
    return s;
  }
  const std::string path(name_or_path);
  // neither a built-in name nor a file: say which names there are
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(path, ec))) {
    std::string names;
    for (const auto& n : builtin_scenario_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument(path + ": cannot read the file, and it is not a built-in scenario (" + names + ")");
  }
  // a regular file of at most kMaxScenarioBytes, read with at most one byte more
  const std::string text = io::read_text_file(path, kMaxScenarioBytes, "scenario file");
  return parse_scenario(text, path, overrides);
}

}  // namespace grindforce::sim
