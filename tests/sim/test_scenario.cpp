// the strict YAML scenario loader: the built-in scenarios, every kind of error, and --set overrides.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "grindforce/io/text_file.hpp"
#include "grindforce/sim/override_file.hpp"
#include "grindforce/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using grindforce::DampingAdaptation;
using grindforce::ImpedanceLaw;
using grindforce::sim::builtin_scenario_names;
using grindforce::sim::builtin_scenario_text;
using grindforce::sim::ControllerSpec;
using grindforce::sim::load_scenario;
using grindforce::sim::Override;
using grindforce::sim::parse_override;
using grindforce::sim::parse_scenario;
using grindforce::sim::Scenario;
using grindforce::sim::StiffnessPatch;
using grindforce::sim::ThinWallParams;
using grindforce::test::builtin_text;
using grindforce::test::flat_text;
using grindforce::test::has_all;
using grindforce::test::line_of;
using grindforce::test::read_bytes;
using grindforce::test::replaced;

// this file's temp directories are named grindforce-scenario-TEST-...
struct TempDir : grindforce::test::TempDir {
  TempDir() : grindforce::test::TempDir("grindforce-scenario-") {}
};

// the source name the error tests give their modified scenario text
constexpr std::string_view kSource = "scenarios/bad-plant.yaml";

// the message of the std::invalid_argument that parsing throws; a failure when it throws nothing
::testing::AssertionResult parse_fails(const std::string& yaml, std::string& message,
                                       const std::vector<Override>& overrides = {}) {
  try {
    (void)parse_scenario(yaml, kSource, overrides);
  } catch (const std::invalid_argument& e) {
    message = e.what();
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "parse_scenario accepted the scenario";
}

// a message holds at least one of the parts
::testing::AssertionResult has_any(const std::string& message, std::initializer_list<std::string_view> parts) {
  for (const auto part : parts)
    if (message.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "none of the expected parts is in the message: " << message;
}

// the message of an invalid_argument from load_scenario, or "" when it loads
std::string load_error(std::string_view name_or_path, const std::vector<Override>& overrides = {}) {
  try {
    (void)load_scenario(name_or_path, overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// the scenario's controller of that name; throws if there is none
const ControllerSpec& controller(const Scenario& s, std::string_view name) {
  const ControllerSpec* c = s.find_controller(name);
  if (c == nullptr) throw std::logic_error("no controller " + std::string(name));
  return *c;
}

// the names of the scenario's controllers, in order
std::vector<std::string> controller_names(const Scenario& s) {
  std::vector<std::string> names;
  for (const auto& c : s.controllers) names.push_back(c.name);
  return names;
}

// the built-in scenarios are the paper's six, then the Panda arm's, then the tool pad's, in canonical order
TEST(ScenarioBuiltins, NamesAreThePapersSixThenThePandasThenThePadInOrder) {
  const std::vector<std::string> expected{"paper-2-ntd",         "paper-5-curved",     "paper-5-stiffness",
                                          "paper-6.1-flat",      "paper-6.2-slope",    "paper-6.3-curvature",
                                          "paper-6.4-grinding",  "panda-5-curved",     "panda-5-stiffness",
                                          "panda-5-patch",       "panda-6.1-flat",     "panda-6.2-slope",
                                          "panda-6.3-curvature", "panda-6.4-grinding", "pad-6.1-flat"};
  EXPECT_EQ(builtin_scenario_names(), expected);
  EXPECT_FALSE(builtin_scenario_text("paper-7-none").has_value());
  EXPECT_FALSE(builtin_scenario_text("").has_value());
}

// every built-in loads by name, validates, and parses the same from its text
TEST(ScenarioBuiltins, EveryBuiltinLoadsAndValidates) {
  for (const auto& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(name));
    EXPECT_NO_THROW(s.validate());
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.source, "built-in");
    EXPECT_FALSE(s.description.empty());
    EXPECT_FALSE(s.controllers.empty());
    EXPECT_EQ(s.samples(), static_cast<std::size_t>(std::llround(s.duration / s.sample_time)));
    for (const auto& c : s.controllers) EXPECT_NO_THROW(c.params.validate(c.name));
    const Scenario again = parse_scenario(builtin_text(name), name + ".yaml");
    EXPECT_EQ(again.source, name + ".yaml");
    EXPECT_EQ(controller_names(again), controller_names(s));
    EXPECT_EQ(again.seed, s.seed);
    EXPECT_EQ(again.duration, s.duration);
  }
}

// paper-6.1-flat carries the paper's Section 6.1 parameter sets and reported figures
TEST(ScenarioBuiltins, FlatHasThePapersParameters) {
  const Scenario s = load_scenario("paper-6.1-flat");
  EXPECT_EQ(s.duration, 10.0);
  EXPECT_EQ(s.sample_time, 0.001);
  EXPECT_EQ(s.samples(), 10000u);
  EXPECT_EQ(s.seed, 61u);
  EXPECT_EQ(s.force.desired, 5.0);
  EXPECT_TRUE(std::isinf(s.force.step_time));
  EXPECT_EQ(s.plant.environment.stiffness, 298.15);
  EXPECT_EQ(s.plant.environment.damping, 3.454);
  EXPECT_EQ(s.plant.gap, 0.002371);
  EXPECT_EQ(s.plant.robot.model, grindforce::sim::PositionLoopKind::second_order);
  EXPECT_EQ(s.plant.robot.natural_frequency_hz, 196.46);
  EXPECT_EQ(s.plant.robot.delay_samples, 1);
  EXPECT_EQ(s.sensor.model, grindforce::sim::SensorModelKind::realistic);
  EXPECT_EQ(s.sensor.noise_std, 0.03);
  EXPECT_EQ(s.sensor.bits, 16);
  EXPECT_EQ(s.metrics.band, 0.2);
  EXPECT_EQ(s.metrics.steady_after, 3.0);
  EXPECT_EQ(controller_names(s), (std::vector<std::string>{"cic", "avic", "dpavic"}));

  const auto& cic = controller(s, "cic").params;
  EXPECT_EQ(cic.law, ImpedanceLaw::cic);
  EXPECT_EQ(cic.m, 1.0);
  EXPECT_EQ(cic.b, 10.0);
  EXPECT_EQ(cic.k, 0.0);
  EXPECT_FALSE(cic.use_ntd);
  EXPECT_EQ(controller(s, "cic").paper.overshoot_pct, std::vector<double>{34.31});
  EXPECT_EQ(controller(s, "cic").paper.error_N, std::vector<double>{0.409});

  const auto& avic = controller(s, "avic").params;
  EXPECT_EQ(avic.law, ImpedanceLaw::avic);
  EXPECT_EQ(avic.b, 8.0);
  EXPECT_EQ(avic.sigma, 0.003);
  EXPECT_EQ(avic.adaptation, DampingAdaptation::product);
  // the contact transition's readings: AVIC on f_r with DPAVIC's NTD, both adaptations gated
  EXPECT_TRUE(avic.use_ntd);
  EXPECT_EQ(avic.r, 100.0);
  EXPECT_TRUE(avic.adapt_from_contact);
  EXPECT_EQ(avic.contact_threshold, 0.1);
  EXPECT_TRUE(controller(s, "dpavic").params.adapt_from_contact);
  EXPECT_FALSE(controller(s, "cic").params.adapt_from_contact);

  const auto& dp = controller(s, "dpavic").params;
  EXPECT_EQ(dp.law, ImpedanceLaw::dpavic);
  EXPECT_EQ(dp.m, 1.0);
  EXPECT_EQ(dp.b, 5.0);
  EXPECT_EQ(dp.k, 0.0);
  EXPECT_EQ(dp.sigma, 0.003);
  EXPECT_EQ(dp.kp, 0.4);
  EXPECT_EQ(dp.kd, 0.1);
  EXPECT_EQ(dp.ki, 0.001);
  EXPECT_TRUE(dp.use_ntd);
  EXPECT_EQ(dp.r, 100.0);
  EXPECT_EQ(dp.h, 0.01);
  EXPECT_EQ(dp.ts, 0.001);
  EXPECT_EQ(controller(s, "dpavic").paper.overshoot_pct, std::vector<double>{1.35});
  EXPECT_EQ(controller(s, "dpavic").paper.error_N, std::vector<double>{0.2});
}

// paper-2-ntd compares CIC with and without the NTD across the 3 N -> 5 N step at 2 s
TEST(ScenarioBuiltins, NtdHasTheStepAndBothControllers) {
  const Scenario s = load_scenario("paper-2-ntd");
  EXPECT_EQ(s.duration, 4.0);
  EXPECT_EQ(s.force.desired, 3.0);
  EXPECT_EQ(s.force.step_time, 2.0);
  EXPECT_EQ(s.force.step_value, 5.0);
  EXPECT_EQ(s.force.at(0.0), 3.0);
  EXPECT_EQ(s.force.at(1.999), 3.0);
  EXPECT_EQ(s.force.at(2.0), 5.0);
  EXPECT_EQ(s.force.at(3.5), 5.0);
  EXPECT_EQ(s.plant.environment.stiffness, 2000.0);
  EXPECT_EQ(s.plant.robot.model, grindforce::sim::PositionLoopKind::ideal);
  EXPECT_EQ(s.sensor.model, grindforce::sim::SensorModelKind::ideal);
  EXPECT_EQ(controller_names(s), (std::vector<std::string>{"cic", "cic_ntd"}));

  const auto& cic = controller(s, "cic");
  EXPECT_EQ(cic.params.law, ImpedanceLaw::cic);
  EXPECT_EQ(cic.params.m, 1.0);
  EXPECT_EQ(cic.params.b, 50.0);
  EXPECT_EQ(cic.params.k, 50.0);
  EXPECT_FALSE(cic.params.use_ntd);
  EXPECT_EQ(cic.paper.overshoot_pct, (std::vector<double>{18.57, 5.0}));
  EXPECT_TRUE(cic.paper.error_N.empty());

  const auto& ntd = controller(s, "cic_ntd");
  EXPECT_EQ(ntd.params.law, ImpedanceLaw::cic);
  EXPECT_EQ(ntd.params.k, 50.0);
  EXPECT_EQ(ntd.params.b, 50.0);
  EXPECT_TRUE(ntd.params.use_ntd);
  EXPECT_EQ(ntd.params.r, 500.0);
  EXPECT_EQ(ntd.params.h, 0.01);
  EXPECT_EQ(ntd.paper.overshoot_pct, (std::vector<double>{0.25, 0.2}));
}

// the other four carry their surfaces, disturbance and DPAVIC gains
TEST(ScenarioBuiltins, SurfacesAndDisturbanceHaveTheirValues) {
  using grindforce::sim::DisturbanceKind;
  using grindforce::sim::SurfaceProfile;

  const Scenario slope = load_scenario("paper-6.2-slope");
  EXPECT_EQ(slope.plant.environment.surface.profile, SurfaceProfile::slope);
  EXPECT_EQ(slope.plant.environment.surface.angle_deg, 10.0);
  EXPECT_EQ(slope.plant.environment.surface.feed_speed, 0.03);
  EXPECT_EQ(controller(slope, "cic").params.b, 8.0);
  EXPECT_EQ(controller(slope, "dpavic").params.sigma, 0.005);
  EXPECT_EQ(controller(slope, "dpavic").params.kd, 0.05);

  const Scenario arc = load_scenario("paper-6.3-curvature");
  EXPECT_EQ(arc.plant.environment.surface.profile, SurfaceProfile::arc);
  EXPECT_EQ(arc.plant.environment.surface.radius, 0.25);
  EXPECT_EQ(arc.plant.environment.surface.center, 0.15);
  EXPECT_TRUE(arc.plant.environment.surface.convex);
  EXPECT_EQ(controller(arc, "dpavic").params.kp, 0.2);
  EXPECT_EQ(controller(arc, "dpavic").params.sigma, 0.01);

  const Scenario curved = load_scenario("paper-5-curved");
  EXPECT_EQ(curved.plant.environment.surface.profile, SurfaceProfile::sinusoid);
  EXPECT_EQ(curved.plant.environment.surface.amplitude, 0.005);
  EXPECT_EQ(curved.plant.environment.surface.wavelength, 0.2);
  const auto& dp = controller(curved, "dpavic").params;
  EXPECT_EQ(dp.b, 50.0);
  EXPECT_EQ(dp.kp, 0.6);
  EXPECT_EQ(dp.kd, 0.4);
  EXPECT_EQ(dp.ki, 0.01);
  EXPECT_EQ(dp.r, 500.0);
  EXPECT_EQ(controller(curved, "cic").paper.overshoot_pct, std::vector<double>{52.34});

  const Scenario stiff = load_scenario("paper-5-stiffness");
  EXPECT_EQ(stiff.plant.environment.disturbance.kind, DisturbanceKind::sinusoid);
  EXPECT_EQ(stiff.plant.environment.disturbance.start, 3.0);
  EXPECT_EQ(stiff.plant.environment.disturbance.amplitude, 1000.0);
  EXPECT_EQ(stiff.plant.environment.disturbance.frequency_hz, 0.5);
  EXPECT_EQ(stiff.plant.environment.stiffness_at(2.0), 2000.0);
}

// the arm's workpiece keys: the thin wall of panda-6.4-grinding and the patch of panda-5-patch load,
// are strict (a misspelt key is unknown) and validated (a bad value names its key and range)
TEST(ScenarioBuiltins, ThinWallAndPatchKeysLoadStrictAndValidated) {
  const Scenario grinding = load_scenario("panda-6.4-grinding");
  const ThinWallParams& wall = grinding.plant.environment.thin_wall;
  EXPECT_TRUE(wall.enabled);
  EXPECT_EQ(wall.stiffness, 600.0);
  EXPECT_EQ(wall.frequency_hz, 300.0);
  EXPECT_EQ(wall.damping_ratio, 0.02);
  const Scenario patch = load_scenario("panda-5-patch");
  const StiffnessPatch& p = patch.plant.environment.patch;
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.start, 0.12);
  EXPECT_EQ(p.length, 0.06);
  EXPECT_EQ(p.stiffness, 3000.0);
  EXPECT_EQ(p.edge, 0.01);
  EXPECT_EQ(patch.plant.environment.stiffness_at(0.0, 0.15), 3000.0);
  EXPECT_EQ(patch.plant.environment.stiffness_at(0.0, 0.05), 2000.0);
  const auto message_of = [](const char* name, const Override& o) {
    try {
      load_scenario(name, {o});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message_of("panda-6.4-grinding", {"plant.environment.thin_wall.frequency", "200"}).find("no such key"),
            std::string::npos);
  EXPECT_NE(message_of("panda-6.4-grinding", {"plant.environment.thin_wall.damping_ratio", "1.5"})
                .find("plant.environment.thin_wall.damping_ratio = 1.5 is out of range"),
            std::string::npos);
  EXPECT_NE(message_of("panda-5-patch", {"plant.environment.patch.length", "-0.1"})
                .find("plant.environment.patch.length = -0.1 is out of range"),
            std::string::npos);
}

// the project's source directory, compiled in by tests/CMakeLists.txt
fs::path source_dir() { return GRINDFORCE_SOURCE_DIR; }

// scenarios/*.yaml are byte-identical to the compiled-in text, and every file there is built in
TEST(ScenarioBuiltins, FilesMatchTheCompiledInText) {
  const fs::path dir = source_dir() / "scenarios";
  ASSERT_TRUE(fs::is_directory(dir)) << dir << " is not a directory";
  const auto names = builtin_scenario_names();
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    EXPECT_EQ(read_bytes(dir / (name + ".yaml")), builtin_text(name));
  }
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    EXPECT_TRUE(builtin_scenario_text(entry.path().stem().string()).has_value())
        << entry.path() << " is not a built-in scenario";
  }
  EXPECT_EQ(files, names.size());
}

// a YAML syntax error names the source and the line
TEST(ScenarioErrors, SyntaxErrorNamesTheLine) {
  const std::string text = replaced(flat_text(), "duration: 10.0\n", "duration: 10.0: 3\n");
  std::string message;
  ASSERT_TRUE(parse_fails(text, message));
  const std::string line = std::to_string(line_of(text, "duration: 10.0: 3"));
  EXPECT_TRUE(has_all(message, {std::string(kSource) + ":" + line + ":", "YAML syntax error"}));
}

// a document that is not a mapping is refused
TEST(ScenarioErrors, NonMappingDocumentIsRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails("- 1\n- 2\n", message));
  EXPECT_TRUE(has_all(message, {kSource, "mapping"}));
  ASSERT_TRUE(parse_fails("", message));
  EXPECT_TRUE(has_all(message, {kSource, "mapping"}));
}

// one edit of the flat scenario that must be refused, and what the message must name
struct RefusedEdit {
  std::string_view from;                // the text replaced
  std::string_view to;                  // by this
  std::vector<std::string_view> parts;  // each named in the message, besides the source
};

// each edit is refused with a message naming the source and every part
void expect_refused(std::span<const RefusedEdit> cases) {
  for (const auto& c : cases) {
    SCOPED_TRACE(c.to);
    std::string message;
    ASSERT_TRUE(parse_fails(replaced(flat_text(), c.from, c.to), message));
    EXPECT_TRUE(has_all(message, {kSource})) << message;
    for (const auto part : c.parts) EXPECT_TRUE(has_all(message, {part}));
  }
}

// each required key, when missing, is named
TEST(ScenarioErrors, MissingRequiredKeyIsNamed) {
  struct Case {
    std::string_view remove;
    std::string_view key;
  };
  const Case cases[] = {
      {"duration: 10.0\n", "'duration'"},           {"sample_time: 0.001\n", "'sample_time'"},
      {"  desired: 5.0\n", "'force.desired'"},      {"    stiffness: 298.15\n", "'plant.environment.stiffness'"},
      {"    kp: 0.4\n", "'controllers.dpavic.kp'"}, {"    r: 100.0\n", "'controllers.dpavic.r'"},
      {"    b: 10.0\n", "'controllers.cic.b'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key);
    std::string message;
    ASSERT_TRUE(parse_fails(replaced(flat_text(), c.remove, ""), message));
    EXPECT_TRUE(has_all(message, {kSource, c.key, "missing"}));
  }
}

// a required key given as null counts as missing
TEST(ScenarioErrors, NullValueCountsAsMissing) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "duration: 10.0\n", "duration: ~\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'duration'", "missing"}));
}

// a value of the wrong type names the key, its line and what it got
TEST(ScenarioErrors, WrongTypeIsNamedWithLine) {
  struct Case {
    std::string_view from;
    std::string_view to;
    std::string_view key;
    std::string_view problem;
  };
  const Case cases[] = {
      {"duration: 10.0\n", "duration: ten\n", "'duration'", "expected a number, got 'ten'"},
      {"    stiffness: 298.15\n", "    stiffness: [300.0, 400.0]\n", "'plant.environment.stiffness'",
       "expected a number, got a list"},
      {"    kp: 0.4\n", "    kp: high\n", "'controllers.dpavic.kp'", "expected a number, got 'high'"},
      {"seed: 61\n", "seed: 1.5\n", "'seed'", "expected an integer, got '1.5'"},
      {"  bits: 16\n", "  bits: sixteen\n", "'sensor.bits'", "expected an integer"},
      {"duration: 10.0\n", "duration: {}\n", "'duration'", "expected a number, got a mapping"},
      {"    damping: 3.454\n", "    damping: {value: 5.0}\n", "'plant.environment.damping.value'", "unknown key"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key);
    const std::string text = replaced(flat_text(), c.from, c.to);
    std::string message;
    ASSERT_TRUE(parse_fails(text, message));
    EXPECT_TRUE(has_all(message, {kSource, c.key, c.problem}));
  }
  const std::string text = replaced(flat_text(), "duration: 10.0\n", "duration: ten\n");
  std::string message;
  ASSERT_TRUE(parse_fails(text, message));
  EXPECT_TRUE(has_all(message, {std::string(kSource) + ":" + std::to_string(line_of(text, "duration: ten")) + ":"}));
}

// a text where true/false is expected names the key
TEST(ScenarioErrors, WrongBooleanIsNamed) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "    h: 0.01\n", "    h: 0.01\n    ntd: maybe\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'controllers.dpavic.ntd'", "expected true or false", "'maybe'"}));
}

// an out-of-range value names the key, the value and the allowed range
TEST(ScenarioErrors, OutOfRangeValueIsNamed) {
  const RefusedEdit cases[] = {
      {"    stiffness: 298.15\n",
       "    stiffness: -5\n",
       {"plant.environment.stiffness = -5", "out of range", "1 <= stiffness <= 1000000000"}},
      {"    sigma: 0.003\n    kp: 0.4\n",
       "    sigma: 1.5\n    kp: 0.4\n",
       {"controllers.dpavic.sigma = 1.5", "out of range", "0 < sigma < 1"}},
      {"    h: 0.01\n", "    h: 0.0005\n", {"controllers.dpavic.h = 0.0005", "out of range", "h >= 0.001"}},
      {"    m: 1.0\n    b: 5.0\n",
       "    m: 0\n    b: 5.0\n",
       {"controllers.dpavic.m = 0", "out of range", "0.001 <= m <= 10000"}},
      {"sample_time: 0.001\n", "sample_time: 0\n", {"sample_time", "0", "out of range"}},
      {"duration: 10.0\n", "duration: -1\n", {"duration", "-1", "out of range"}},
      {"  gap: 0.002371\n", "  gap: -0.001\n", {"plant.gap", "-0.001", "out of range"}},
      {"  noise_std: 0.03\n", "  noise_std: -0.1\n", {"sensor.noise_std", "-0.1", "out of range"}},
      {"  bits: 16\n", "  bits: 2\n", {"sensor.bits", "2", "out of range"}},
      {"    delay_samples: 1\n", "    delay_samples: 65\n", {"plant.robot.delay_samples", "65", "out of range"}},
      {"  band: 0.2\n", "  band: 0\n", {"metrics.band", "0", "out of range"}},
  };
  expect_refused(cases);
}

// a negative seed is refused, whichever way the message words it
TEST(ScenarioErrors, NegativeSeedIsRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "seed: 61\n", "seed: -3\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'seed'"}));
  EXPECT_TRUE(has_any(message, {"non-negative", "out of range"}));
}

// NaN and infinities are refused where a finite number is required
TEST(ScenarioErrors, NonFiniteValueIsRefused) {
  const RefusedEdit cases[] = {
      {"    stiffness: 298.15\n", "    stiffness: .nan\n", {"plant.environment.stiffness = nan", "out of range"}},
      {"    stiffness: 298.15\n", "    stiffness: .inf\n", {"plant.environment.stiffness = inf", "out of range"}},
      {"duration: 10.0\n", "duration: .inf\n", {"duration = inf", "out of range"}},
      {"  desired: 5.0\n", "  desired: -.inf\n", {"force.desired = -inf", "out of range"}},
      {"    kp: 0.4\n", "    kp: .nan\n", {"controllers.dpavic.kp = nan", "out of range"}},
      {"  bias: 0.0\n", "  bias: .inf\n", {"sensor.bias = inf", "out of range"}},
  };
  expect_refused(cases);
}

// a key nobody reads is reported with its line, at the top level and inside a controller
TEST(ScenarioErrors, UnknownKeyIsNamedWithLine) {
  {
    const std::string text = replaced(flat_text(), "duration: 10.0\n", "duration: 10.0\ndurration: 3\n");
    std::string message;
    ASSERT_TRUE(parse_fails(text, message));
    const std::string line = std::to_string(line_of(text, "durration"));
    EXPECT_TRUE(has_all(message, {std::string(kSource) + ":" + line + ":", "'durration'", "unknown key"}));
  }
  {
    const std::string text = replaced(flat_text(), "    kp: 0.4\n", "    kp: 0.4\n    integral_limt: 5.0\n");
    std::string message;
    ASSERT_TRUE(parse_fails(text, message));
    const std::string line = std::to_string(line_of(text, "integral_limt"));
    EXPECT_TRUE(
        has_all(message, {std::string(kSource) + ":" + line + ":", "'controllers.dpavic.integral_limt'", "unknown key"}));
  }
  {
    const std::string text = replaced(flat_text(), "  cutoff_hz: 90.2\n", "  cutoff_hz: 90.2\n  cutof_hz: 50\n");
    std::string message;
    ASSERT_TRUE(parse_fails(text, message));
    EXPECT_TRUE(has_all(message, {kSource, "'sensor.cutof_hz'", "unknown key"}));
  }
}

// a misspelt required key inside controllers.dpavic stops the load and names that key and its near miss
TEST(ScenarioErrors, MisspeltRequiredKeyIsReported) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "    kp: 0.4\n", "    kpp: 0.4\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'controllers.dpavic.kp'", "missing", "controllers.dpavic.kpp"}));
}

// a key given twice is refused
TEST(ScenarioErrors, DuplicateKeyIsRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "seed: 61\n", "seed: 61\nseed: 62\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'seed'", "given twice"}));
}

// an unknown enum value names the allowed choices
TEST(ScenarioErrors, UnknownEnumValueNamesTheChoices) {
  const RefusedEdit cases[] = {
      {"    model: second_order\n", "    model: banana\n", {"'plant.robot.model'", "'banana'", "ideal", "second_order"}},
      {"  model: realistic\n", "  model: perfect\n", {"'sensor.model'", "'perfect'", "ideal", "realistic"}},
      {"      profile: flat\n",
       "      profile: wavy\n",
       {"'plant.environment.surface.profile'", "'wavy'", "flat", "slope", "arc", "sinusoid"}},
      {"    sigma: 0.003\n    kp: 0.4\n",
       "    sigma: 0.003\n    adaptation: fancy\n    kp: 0.4\n",
       {"'controllers.dpavic.adaptation'", "'fancy'", "product", "literal_lambda"}},
  };
  expect_refused(cases);
}

// a controller whose name is not a law must say which law it runs
TEST(ScenarioErrors, ControllerWithoutLawIsRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "  cic:\n", "  baseline:\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "controllers.baseline.law", "missing"}));
  const Scenario s = parse_scenario(replaced(flat_text(), "  cic:\n", "  baseline:\n    law: cic\n"), kSource);
  EXPECT_EQ(controller_names(s), (std::vector<std::string>{"baseline", "avic", "dpavic"}));
  EXPECT_EQ(controller(s, "baseline").params.law, ImpedanceLaw::cic);
  EXPECT_EQ(controller(s, "baseline").params.b, 10.0);
}

// without a name key the scenario is named after its file
TEST(ScenarioLoad, NameDefaultsToTheFileStem) {
  const Scenario s = parse_scenario(replaced(flat_text(), "name: paper-6.1-flat\n", ""), "dir/my-plant.yaml");
  EXPECT_EQ(s.name, "my-plant");
  EXPECT_EQ(s.source, "dir/my-plant.yaml");
}

// a missing file names its path and the built-in names
TEST(ScenarioLoad, MissingFileNamesThePath) {
  const TempDir dir;
  const std::string path = (dir.path() / "no-such-scenario.yaml").string();
  const std::string message = load_error(path);
  EXPECT_TRUE(has_all(message, {path, "cannot read", "paper-6.1-flat"}));
}

// a file loads with its path as the source, and its errors name the path
TEST(ScenarioLoad, FileLoadsAndItsErrorsNameThePath) {
  const TempDir dir;
  const fs::path good = dir.path() / "softer.yaml";
  std::ofstream(good, std::ios::binary) << replaced(flat_text(), "    stiffness: 298.15\n", "    stiffness: 150.0\n");
  const Scenario s = load_scenario(good.string());
  EXPECT_EQ(s.source, good.string());
  EXPECT_EQ(s.plant.environment.stiffness, 150.0);

  const fs::path bad = dir.path() / "broken.yaml";
  std::ofstream(bad, std::ios::binary) << replaced(flat_text(), "    stiffness: 298.15\n", "    stiffness: -5\n");
  EXPECT_TRUE(has_all(load_error(bad.string()), {bad.string(), "plant.environment.stiffness = -5", "out of range"}));
}

// a built-in's errors name the built-in
TEST(ScenarioLoad, BuiltinErrorsNameTheBuiltin) {
  const std::string message = load_error("paper-6.1-flat", {{"plant.environment.stiffness", "-5"}});
  EXPECT_TRUE(has_all(message, {"paper-6.1-flat", "plant.environment.stiffness = -5", "out of range"}));
}

// parse_override splits at the first '=' and refuses what has no key
TEST(ScenarioOverrides, ParseOverrideSplitsKeyAndValue) {
  const Override a = parse_override("plant.environment.stiffness=1234");
  EXPECT_EQ(a.key, "plant.environment.stiffness");
  EXPECT_EQ(a.value, "1234");
  const Override b = parse_override("description=a=b");
  EXPECT_EQ(b.key, "description");
  EXPECT_EQ(b.value, "a=b");
  const Override c = parse_override("seed=");
  EXPECT_EQ(c.key, "seed");
  EXPECT_EQ(c.value, "");
  for (const std::string_view bad : {"stiffness", "=5", ""}) {
    SCOPED_TRACE(bad);
    try {
      (void)parse_override(bad);
      ADD_FAILURE() << "parse_override accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(has_all(e.what(), {"--set", bad, "KEY=VALUE"}));
    }
  }
}

// a --set changes exactly the value it names
TEST(ScenarioOverrides, SetChangesTheValue) {
  const Scenario base = load_scenario("paper-6.1-flat");
  const Scenario s = load_scenario("paper-6.1-flat", {parse_override("plant.environment.stiffness=1234"),
                                                      parse_override("controllers.dpavic.sigma=0.004"),
                                                      parse_override("sensor.model=ideal"), parse_override("seed=7")});
  EXPECT_EQ(base.plant.environment.stiffness, 298.15);
  EXPECT_EQ(s.plant.environment.stiffness, 1234.0);
  EXPECT_EQ(s.plant.environment.damping, base.plant.environment.damping);
  EXPECT_EQ(base.controllers.back().params.sigma, 0.003);
  EXPECT_EQ(controller(s, "dpavic").params.sigma, 0.004);
  EXPECT_EQ(controller(s, "avic").params.sigma, 0.003);
  EXPECT_EQ(base.sensor.model, grindforce::sim::SensorModelKind::realistic);
  EXPECT_EQ(s.sensor.model, grindforce::sim::SensorModelKind::ideal);
  EXPECT_EQ(base.seed, 61u);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.duration, base.duration);
}

// a --set may give a known key the file leaves out, and the last --set of a key wins
TEST(ScenarioOverrides, SetFillsAKnownKeyAndLastWins) {
  const Scenario s = parse_scenario(flat_text(), kSource,
                                    {{"force.step_time", "4"},
                                     {"force.step_value", "7.5"},
                                     {"controllers.dpavic.gamma_limit", "0.5"},
                                     {"plant.environment.stiffness", "1000"},
                                     {"plant.environment.stiffness", "2000"}});
  EXPECT_EQ(s.force.at(3.999), 5.0);
  EXPECT_EQ(s.force.at(4.0), 7.5);
  EXPECT_EQ(controller(s, "dpavic").params.gamma_limit, 0.5);
  EXPECT_TRUE(std::isinf(controller(s, "avic").params.gamma_limit));
  EXPECT_EQ(s.plant.environment.stiffness, 2000.0);
}

// a --set to a key that does not exist names it
TEST(ScenarioOverrides, SetToUnknownKeyIsRefused) {
  for (const std::string_view key : {"plant.environment.stifness", "controllers.pid.kp", "plant.environment"}) {
    SCOPED_TRACE(key);
    std::string message;
    ASSERT_TRUE(parse_fails(flat_text(), message, {{std::string(key), "3"}}));
    EXPECT_TRUE(has_all(message, {kSource, "--set " + std::string(key), "no such key"}));
  }
  EXPECT_TRUE(has_all(load_error("paper-6.1-flat", {{"plant.environment.stifness", "3"}}),
                      {"paper-6.1-flat", "plant.environment.stifness", "no such key"}));
}

// a --set of a negative seed is refused and named as a --set
TEST(ScenarioOverrides, SetNegativeSeedIsRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails(flat_text(), message, {{"seed", "-1"}}));
  EXPECT_TRUE(has_all(message, {kSource, "--set seed"}));
  EXPECT_TRUE(has_any(message, {"non-negative", "out of range"}));
}

// a --set with a bad value names the key and the problem
TEST(ScenarioOverrides, SetWithBadValueIsRefused) {
  struct Case {
    Override set;
    std::vector<std::string_view> parts;
  };
  const Case cases[] = {
      {{"plant.environment.stiffness", "abc"}, {"--set plant.environment.stiffness", "expected a number, got 'abc'"}},
      {{"plant.environment.stiffness", "[1, 2]"}, {"--set plant.environment.stiffness", "expected a number"}},
      {{"plant.environment.stiffness", "[1"}, {"--set plant.environment.stiffness=[1"}},
      {{"plant.environment.stiffness", "-5"}, {"plant.environment.stiffness = -5", "out of range"}},
      {{"controllers.dpavic.sigma", "1.5"}, {"controllers.dpavic.sigma = 1.5", "out of range"}},
      {{"sensor.model", "banana"}, {"--set sensor.model", "'banana'", "ideal", "realistic"}},
      {{"seed", "seven"}, {"--set seed", "expected an integer"}},
      {{"sensor.delay_samples", "4294967297"}, {"--set sensor.delay_samples", "4294967297", "out of range"}},
      {{"sensor.bits", "4294967312"}, {"--set sensor.bits", "4294967312", "out of range"}},
      {{"duration", ""}, {"--set duration", "missing"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.set.key + "=" + c.set.value);
    std::string message;
    ASSERT_TRUE(parse_fails(flat_text(), message, {c.set}));
    EXPECT_TRUE(has_all(message, {kSource})) << message;
    for (const auto part : c.parts) EXPECT_TRUE(has_all(message, {part}));
  }
}

// overrides leave the text they are applied to unchanged for the next load
TEST(ScenarioOverrides, OverridesDoNotLeakIntoTheNextLoad) {
  (void)load_scenario("paper-6.1-flat", {{"plant.environment.stiffness", "1234"}});
  EXPECT_EQ(load_scenario("paper-6.1-flat").plant.environment.stiffness, 298.15);
  EXPECT_EQ(builtin_text("paper-6.1-flat").find("1234"), std::string::npos);
}

}  // namespace

namespace {

// a mapping where a value belongs says so
TEST(ScenarioErrors, MappingWhereAValueBelongsIsExplained) {
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "duration: 10.0\n", "duration: {a: 1}\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'duration'", "got a mapping"}));
}

// checks that need the sample time or the sign of infinity
TEST(ScenarioErrors, CutoffAboveNyquistAndNegativeInfiniteStepAreRefused) {
  std::string message;
  ASSERT_TRUE(parse_fails(flat_text(), message, {{"sensor.cutoff_hz", "1000"}}));
  EXPECT_TRUE(has_all(message, {kSource, "sensor.cutoff_hz = 1000", "500"}));
  ASSERT_TRUE(parse_fails(flat_text(), message, {{"force.step_time", "-.inf"}}));
  EXPECT_TRUE(has_all(message, {kSource, "force.step_time = -inf"}));
  EXPECT_NO_THROW(parse_scenario(flat_text(), kSource, {{"force.step_time", ".inf"}}));
}

// the pad's, the arm's, the gravity's and the scenario's own tables: a value out of range is named with
// where it was given, its range and its unit
TEST(ScenarioSchema, OutOfRangeValueOfEachTableNamesItsRangeAndUnit) {
  struct Case {
    const char* key;
    const char* value;
    const char* expected;
  };
  const Case cases[] = {
      {"plant.pad.mass", "20", "plant.pad.mass = 20 is out of range: must satisfy 1e-06 <= mass <= 10 kg"},
      {"plant.pad.stiffness", "0",
       "plant.pad.stiffness = 0 is out of range: must satisfy 1 <= stiffness <= 1000000000 N/m"},
      {"plant.pad.substeps", "1001", "plant.pad.substeps = 1001 is out of range: must satisfy 1 <= substeps <= 1000"},
      {"plant.panda.feed_heading_deg", "181",
       "plant.panda.feed_heading_deg = 181 is out of range: must satisfy -180 <= feed_heading_deg <= 180 deg"},
      {"plant.panda.friction_ratio", "1.5",
       "plant.panda.friction_ratio = 1.5 is out of range: must satisfy 0 <= friction_ratio <= 1"},
      {"plant.panda.physics_substeps", "21",
       "plant.panda.physics_substeps = 21 is out of range: must satisfy 1 <= physics_substeps <= 20"},
      {"sensor.gravity.calibration_max_tilt_deg", "180.5",
       "sensor.gravity.calibration_max_tilt_deg = 180.5 is out of range: must satisfy 0 < calibration_max_tilt_deg "
       "<= 180 deg"},
      {"sensor.gravity.calibration_torque_noise", "-1",
       "sensor.gravity.calibration_torque_noise = -1 is out of range: must be finite and satisfy "
       "calibration_torque_noise >= 0 N*m"},
      {"plant.gap", "-0.001", "plant.gap = -0.001 is out of range: must satisfy 0 <= gap <= 1000 m"},
      {"force.step_time", "-1", "force.step_time = -1 is out of range: must be finite and satisfy step_time > 0 s"},
      {"force.step_value", "2e4",
       "force.step_value = 20000 is out of range: must satisfy -10000 <= step_value <= 10000 N"},
      {"duration", "-1", "duration = -1 is out of range: must satisfy 0 < duration < 360000000 s"},
      {"metrics.band", "0", "metrics.band = 0 is out of range: must be finite and satisfy band > 0 N"},
      {"metrics.steady_after", "-1",
       "metrics.steady_after = -1 is out of range: must be finite and satisfy steady_after >= 0 s"},
      {"plant.robot.delay_samples", "65",
       "plant.robot.delay_samples = 65 is out of range: must satisfy 0 <= delay_samples <= 64 samples"},
  };
  for (const Case& c : cases) {
    const std::string message = load_error("paper-6.1-flat", {{c.key, c.value}});
    EXPECT_EQ(message, std::string("paper-6.1-flat (built-in): --set ") + c.key + ": " + c.expected) << c.key;
  }
  // the ends themselves are allowed, and 0 still switches the sensor's quantisation off
  EXPECT_EQ(load_error("paper-6.1-flat", {{"sensor.gravity.calibration_max_tilt_deg", "180"}}), "");
  EXPECT_EQ(load_error("paper-6.1-flat", {{"plant.pad.mass", "1e-6"}, {"plant.panda.feed_heading_deg", "-180"}}), "");
  EXPECT_EQ(load_error("paper-6.1-flat", {{"sensor.model", "realistic"}, {"sensor.bits", "0"}}), "");
}

TEST(ScenarioLoad, DirectoryIsNotAScenario) {
  const std::string dir = fs::temp_directory_path().string();
  try {
    (void)load_scenario(dir);
    FAIL() << "a directory loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has_all(e.what(), {dir, "is a directory"}));
  }
}

}  // namespace

namespace {

// names become output folders, so only plain file names pass
TEST(ScenarioErrors, NamesMustBePlainFileNames) {
  for (const char* bad : {"\"../../escaped\"", "\"my run\"", "\"..\"", "\"a/b\""}) {
    std::string message;
    ASSERT_TRUE(parse_fails(replaced(flat_text(), "name: paper-6.1-flat\n", std::string("name: ") + bad + "\n"), message))
        << bad;
    EXPECT_TRUE(has_all(message, {kSource, "not a plain name"})) << message;
  }
  std::string message;
  ASSERT_TRUE(parse_fails(replaced(flat_text(), "  cic:\n", "  \"c i c\":\n    law: cic\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "controllers.c i c", "not a plain name"})) << message;
}

}  // namespace

// hostile YAML, oversized files and runs, and values outside their physical ranges
namespace {

// a name must also start with a letter or a digit: a leading dot hides the folder, a dash reads as an option
TEST(ScenarioErrors, NamesStartWithALetterOrADigit) {
  for (const char* bad : {"\".grindforce-files\"", "\"-rf\"", "\".hidden\""}) {
    std::string message;
    ASSERT_TRUE(parse_fails(replaced(flat_text(), "name: paper-6.1-flat\n", std::string("name: ") + bad + "\n"), message))
        << bad;
    EXPECT_TRUE(has_all(message, {kSource, "not a plain name", "starting with a letter or a digit"})) << message;
  }
}

// an alias to the mapping that holds it is refused with its line, instead of recursing until the stack overflows
TEST(ScenarioYaml, RecursiveAliasIsRefusedWithItsLine) {
  const std::string text = flat_text() + "loop: &a {b: *a}\n";
  std::string message;
  ASSERT_TRUE(parse_fails(text, message));
  EXPECT_TRUE(has_all(message, {std::string(kSource) + ":" + std::to_string(line_of(text, "loop:")) + ": key 'loop.b'",
                                "recursive alias"}))
      << message;
}

// 29 levels of {p: *prev, q: *prev} (824 bytes) would expand to 2^29 keys: refused after 10^4
TEST(ScenarioYaml, AnchorBombIsRefusedBeforeItExpands) {
  std::string bomb = "p0: &p0 {x: 1}\n";
  for (int i = 1; i < 30; ++i) {
    const std::string name = std::to_string(i), prev = std::to_string(i - 1);
    bomb.append("p").append(name).append(": &p").append(name);
    bomb.append(" {p: *p").append(prev).append(", q: *p").append(prev).append("}\n");
  }
  ASSERT_LT(bomb.size(), 1000u);
  std::string message;
  ASSERT_TRUE(parse_fails(bomb, message));
  EXPECT_TRUE(has_all(message, {std::string(kSource) + ":", "expands to more than 10000 keys"})) << message;
}

// mappings nested deeper than any scenario's are refused, naming the line
TEST(ScenarioYaml, DeepNestingIsRefused) {
  std::string deep = flat_text() + "deep:\n";
  for (int i = 1; i <= 20; ++i) deep += std::string(2 * static_cast<std::size_t>(i), ' ') + "d:\n";
  deep += std::string(42, ' ') + "x: 1\n";
  std::string message;
  ASSERT_TRUE(parse_fails(deep, message));
  EXPECT_TRUE(has_all(message, {kSource, "nested deeper than 16 levels"})) << message;
}

// a key given twice is refused at every level, not merged: two plant blocks, two controllers, two leaves
TEST(ScenarioErrors, DuplicateKeyIsRefusedAtEveryLevel) {
  const std::string flat = flat_text();
  const int plant = line_of(flat, "plant:");
  std::string message;
  ASSERT_TRUE(parse_fails(flat + "plant:\n  gap: 0.001\n", message));
  EXPECT_TRUE(has_all(message, {kSource, "'plant'", "given twice (first on line " + std::to_string(plant) + ")"}))
      << message;
  ASSERT_TRUE(parse_fails(replaced(flat, "controllers:\n", "controllers:\n  cic: {m: 1.0, b: 20.0}\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'controllers.cic'", "given twice"})) << message;
  ASSERT_TRUE(parse_fails(replaced(flat, "    kp: 0.4\n", "    kp: 0.4\n    kp: 0.5\n"), message));
  EXPECT_TRUE(has_all(message, {kSource, "'controllers.dpavic.kp'", "given twice"})) << message;
}

// a file over the 1 MiB limit is refused by its size, before it is read or parsed
TEST(ScenarioLoad, OversizedFileIsRefusedUnread) {
  TempDir dir;
  const fs::path path = dir.path() / "huge.yaml";
  {
    std::ofstream out(path, std::ios::binary);
    out << flat_text();
    for (int i = 0; out.tellp() <= static_cast<std::streamoff>(grindforce::sim::kMaxScenarioBytes); ++i)
      out << "k" << i << ": 1\n";
  }
  const std::string message = load_error(path.string());
  EXPECT_TRUE(has_all(message, {path.string(), "the scenario file is", "more than the limit of 1048576 bytes"}))
      << message;
  // and the text itself, however it arrives
  std::string text = read_bytes(path);
  std::string parse_message;
  ASSERT_TRUE(parse_fails(text, parse_message));
  EXPECT_TRUE(has_all(parse_message, {kSource, "too large for a scenario"})) << parse_message;
}

// a run whose samples would not fit in memory is refused before anything is allocated, with the
// estimate and the limit
TEST(ScenarioErrors, RunThatWouldNotFitInMemoryIsRefused) {
  const std::string message = load_error("paper-6.1-flat", {{"duration", "1e5"}});
  EXPECT_TRUE(has_all(message, {"100000000 samples", "would hold about 28.4 GiB", "limit of 2 GiB"})) << message;
  // the estimate: ten columns of doubles and the longest CSV row per sample
  const Scenario s = load_scenario("paper-6.1-flat");
  EXPECT_EQ(s.run_memory_bytes(), s.samples() * (10 * sizeof(double) + 9 * 25));
  EXPECT_EQ(load_error("paper-6.1-flat", {{"duration", "3600"}}), "");  // an hour at 1 kHz still runs
}

// a steady window that starts at or after the end would give NaN metrics: refused
TEST(ScenarioErrors, SteadyWindowPastTheEndIsRefused) {
  for (const char* after : {"10", "12"}) {
    const std::string message = load_error("paper-6.1-flat", {{"metrics.steady_after", after}});
    EXPECT_TRUE(has_all(message, {"metrics.steady_after", "out of range", "steady_after <= 9.999"})) << message;
  }
  EXPECT_EQ(load_error("paper-6.1-flat", {{"metrics.steady_after", "9.5"}}), "");
}

// every physical parameter has a physical range: the values the issue found accepted are refused
TEST(ScenarioErrors, PhysicalParametersHavePhysicalRanges) {
  struct Case {
    const char* key;
    const char* value;
    const char* rule;
  };
  const Case cases[] = {
      {"plant.environment.stiffness", "1e300", "1 <= stiffness <= 1000000000"},
      {"plant.environment.stiffness", "1e-300", "1 <= stiffness <= 1000000000"},
      {"plant.environment.damping", "1e9", "0 <= damping <= 100000"},
      {"plant.robot.natural_frequency_hz", "1e9", "0.1 <= natural_frequency_hz <= 10000"},
      {"plant.robot.damping_ratio", "1e6", "0.01 <= damping_ratio <= 10"},
      {"force.desired", "1e300", "-10000 <= desired <= 10000"},
      {"force.step_value", "-1e5", "-10000 <= step_value <= 10000"},
      {"sample_time", "1", "1e-05 <= sample_time <= 0.1"},
      {"controllers.dpavic.m", "1e-300", "0.001 <= m <= 10000"},
      {"controllers.dpavic.b", "1e300", "0.001 <= b <= 1000000"},
      {"controllers.dpavic.kd", "1e9", "0 <= kd <= 10000"},
      {"sensor.range", "1e300", "0.001 <= range <= 100000"},
      {"sensor.noise_std", "1e6", "0 <= noise_std <= 200"},
      {"plant.environment.disturbance.frequency_hz", "1e9", "0.1 <= frequency_hz <= 10000"},
      {"plant.environment.surface.feed_speed", "1e6", "0 <= feed_speed <= 10"},
  };
  for (const auto& c : cases) {
    const std::string message = load_error("paper-6.1-flat", {{c.key, c.value}});
    EXPECT_TRUE(has_all(message, {c.key, "out of range", c.rule})) << c.key << "=" << c.value << ": " << message;
  }
}

}  // namespace

namespace {

using grindforce::sim::parse_override_file;
using grindforce::sim::read_override_file;

// the message of an invalid_argument from `read`, or "" when it reads
template <class Read>
std::string override_error(Read read) {
  try {
    (void)read();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// `--set-file /dev/zero` read until std::bad_alloc
TEST(OverrideFile, RefusesDevZeroUnread) {
  EXPECT_EQ(override_error([] { return read_override_file("/dev/zero"); }),
            "/dev/zero: the override file is a character device, not a regular file");
}

// `--set-file DIR` was ignored silently
TEST(OverrideFile, RefusesADirectory) {
  const TempDir dir;
  EXPECT_EQ(override_error([&] { return read_override_file(dir.path().string()); }),
            dir.path().string() + ": the override file is a directory, not a regular file");
}

// an empty file was taken as no overrides without a word
TEST(OverrideFile, RefusesAnEmptyOrCommentOnlyFile) {
  const TempDir dir;
  const fs::path empty = dir.path() / "empty.yaml";
  grindforce::test::write_bytes(empty, "");
  EXPECT_EQ(override_error([&] { return read_override_file(empty.string()); }),
            empty.string() + ": has no overrides (the file is empty or only comments; give KEY: VALUE lines)");
  for (const char* text : {"# tuned by hand\n\n# nothing yet\n", "~\n", "{}\n", "---\n"})
    EXPECT_TRUE(
        has_all(override_error([&] { return parse_override_file(text, "t.yaml"); }), {"t.yaml: has no overrides"}))
        << text;
}

// a 56 MB override file took 49 s and 2.4 GB; the text is refused by its size
TEST(OverrideFile, RefusesATextAboveTheLimitBeforeParsing) {
  std::string text;
  for (int i = 0; text.size() <= grindforce::io::kMaxOverrideFileBytes; ++i)
    text.append("k").append(std::to_string(i)).append(": 1\n");
  EXPECT_EQ(override_error([&] { return parse_override_file(text, "big.yaml"); }),
            "big.yaml: the override file is " + std::to_string(text.size()) +
                " bytes, more than the limit of 1048576 bytes");
  const TempDir dir;
  grindforce::test::write_bytes(dir.path() / "big.yaml", text);
  EXPECT_TRUE(has_all(override_error([&] { return read_override_file((dir.path() / "big.yaml").string()); }),
                      {"big.yaml: the override file is", "more than the limit of 1048576 bytes (1 MiB)"}));
}

// what the parser keeps is bounded by counts, not by the text
TEST(OverrideFile, RefusesMoreOverridesThanAScenarioHasKeys) {
  std::string text;
  for (std::size_t i = 0; i <= grindforce::sim::kMaxScenarioKeys; ++i)
    text.append("k").append(std::to_string(i)).append(": 1\n");
  EXPECT_EQ(override_error([&] { return parse_override_file(text, "many.yaml"); }),
            "many.yaml:10001: key 'k10000': more than 10000 overrides (a scenario has about a hundred keys)");
  const std::string long_key(grindforce::sim::kMaxOverrideKeyBytes, 'k');
  EXPECT_TRUE(has_all(override_error([&] { return parse_override_file("a:\n  " + long_key + ": 1\n", "long.yaml"); }),
                      {"long.yaml:2: key 'a...': a key of more than 1024 characters"}));
  EXPECT_EQ(override_error([] { return parse_override_file("a: &x [1, 2]\nb: *x\n", "alias.yaml"); }),
            "alias.yaml:2: key 'b': an alias (*name): an override file takes plain values only");
}

// the event reader gives what the tree reader gave: nested and dotted keys, lists and maps as flow
// values, nulls, in file order, each with its file and line
TEST(OverrideFile, ReadsKeysValuesAndTheirLines) {
  const auto o = parse_override_file(
      "controllers:\n  dpavic:\n    b: 7.5\nforce.steps: [[2.0, 10.0]]\nplant:\n  gap:\nsensor: {}\nname: 'a b'\n",
      "t.yaml");
  ASSERT_EQ(o.size(), 5u);
  EXPECT_EQ(o[0].key, "controllers.dpavic.b");
  EXPECT_EQ(o[0].value, "7.5");
  EXPECT_EQ(o[0].origin, "t.yaml:3");
  EXPECT_EQ(o[1].key, "force.steps");
  EXPECT_EQ(o[1].value, "[[2.0, 10.0]]");
  EXPECT_EQ(o[1].origin, "t.yaml:4");
  EXPECT_EQ(o[2].key, "plant.gap");
  EXPECT_EQ(o[2].value, "~");
  EXPECT_EQ(o[3].key, "sensor");
  EXPECT_EQ(o[3].value, "{}");
  EXPECT_EQ(o[4].value, "a b");
  EXPECT_EQ(o[4].origin, "t.yaml:8");
  EXPECT_EQ(override_error([] { return parse_override_file("a: 1\n---\nb: 2\n", "two.yaml"); }),
            "two.yaml: more than one YAML document ('---'); an override file holds one mapping");
  EXPECT_EQ(override_error([] { return parse_override_file("a:\n  b: 1\na.b: 2\n", "dup.yaml"); }),
            "dup.yaml:3: key 'a.b': given twice");
}

// an override file's errors said "--set KEY" instead of the file and the line
TEST(OverrideFile, ErrorsNameTheFileAndLineNotSet) {
  const auto in_file = [](const std::string& yaml) {
    std::string message;
    EXPECT_TRUE(parse_fails(flat_text(), message, parse_override_file(yaml, "out/tuned.yaml")));
    return message;
  };
  EXPECT_EQ(in_file("seed: 1\nplant:\n  environment:\n    stiffness: stiff\n"),
            "out/tuned.yaml:4: key 'plant.environment.stiffness': expected a number, got 'stiff'");
  EXPECT_EQ(in_file("plant.environment.stifness: 5000\n"),
            "out/tuned.yaml:1: key 'plant.environment.stifness': no such key in this scenario; did you mean "
            "'plant.environment.stiffness'?");
  const std::string range = in_file("\nplant.environment.stiffness: -5\n");
  EXPECT_EQ(range.rfind("out/tuned.yaml:2: key 'plant.environment.stiffness': plant.environment.stiffness = -5", 0), 0u)
      << range;
  EXPECT_EQ(in_file("seed: '[1'\n"), "out/tuned.yaml:1: key 'seed': expected an integer, got '[1'");
  // a --set still names itself
  std::string set;
  ASSERT_TRUE(parse_fails(flat_text(), set, {parse_override("plant.environment.stiffness=stiff")}));
  EXPECT_TRUE(has_all(set, {kSource, "--set plant.environment.stiffness"})) << set;
}

// `simulate /dev/zero` read until std::bad_alloc
TEST(ScenarioLoad, RefusesDevZeroUnread) {
  EXPECT_EQ(load_error("/dev/zero"), "/dev/zero: the scenario file is a character device, not a regular file");
}

}  // namespace
