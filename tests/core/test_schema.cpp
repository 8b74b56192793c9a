// the parameter schema: kImpedanceParameters and the plant's and process's tables, as validate(), the
// tuner and the docs read them
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "grindforce/core/impedance_params.hpp"
#include "grindforce/core/stability.hpp"
#include "grindforce/core/validation.hpp"
#include "grindforce/process/process_params.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/pad_plant.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// the message validate() throws for `p`, or "" when it accepts it
std::string refusal(const ImpedanceParams& p) {
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// the law parameter called `key`
const LawParameter& entry(std::string_view key) {
  for (const LawParameter& f : kImpedanceParameters)
    if (f.key == key) return f;
  throw std::logic_error("no law parameter " + std::string(key));
}

// the keys are distinct, each has a description, and the defaults are the struct's
TEST(ParameterSchema, EveryLawParameterIsDescribedWithTheStructsDefault) {
  std::set<std::string_view> keys;
  const ImpedanceParams defaults;
  for (const LawParameter& f : kImpedanceParameters) {
    keys.insert(f.key);
    EXPECT_FALSE(f.description.empty()) << f.key;
    EXPECT_EQ(f.default_value(), defaults.*f.field) << f.key;
    // a field end names ts, the only one validate() resolves
    EXPECT_TRUE(f.allowed.lo_ref.empty() || f.allowed.lo_ref == "ts") << f.key;
    EXPECT_TRUE(f.allowed.hi_ref.empty()) << f.key;
  }
  EXPECT_EQ(keys.size(), kImpedanceParameters.size());
  EXPECT_EQ(entry("m").unit, "kg");
  EXPECT_EQ(entry("sigma").unit, "");
  EXPECT_EQ(kSampleTimeParameter.default_value(), 0.001);
}

// tune searches what it searched before the schema held its bounds, and only inside the allowed range
TEST(ParameterSchema, TunableBoundsAreTheTunersAndLieInTheAllowedRange) {
  struct Bound {
    const char* key;
    double lo;
    double hi;
  };
  const Bound bounds[] = {{"m", 0.05, 20.0},
                          {"b", 0.2, 200.0},
                          {"sigma", 1e-4, 0.5},
                          {"kp", 0.01, 5.0},
                          {"kd", 1e-4, 1.0},
                          {"ki", 1e-5, 0.1},
                          {"r", 1.0, 2000.0},
                          {"h", 0.001, 0.1},
                          {"feedforward_compliance", 1e-5, 0.1},
                          {"contact_threshold", 0.05, 1.0}};
  std::size_t tunable = 0;
  for (const LawParameter& f : kImpedanceParameters) tunable += f.tunable.tunable() ? 1 : 0;
  EXPECT_EQ(tunable, std::size(bounds));
  for (const Bound& b : bounds) {
    const LawParameter& f = entry(b.key);
    EXPECT_EQ(f.tunable.lo, b.lo) << b.key;
    EXPECT_EQ(f.tunable.hi, b.hi) << b.key;
    // both ends of the search are values validate() accepts (h's own lower end is ts = 0.001 s)
    for (const double v : {f.tunable.lo, f.tunable.hi}) {
      ImpedanceParams p;
      p.law = f.group == LawParameterGroup::feedforward ? ImpedanceLaw::admittance : ImpedanceLaw::dpavic;
      p.*f.field = v;
      EXPECT_EQ(refusal(p), "") << b.key << " = " << v;
    }
  }
}

// the messages keep their form (field, value, range) and add the unit where there is one
TEST(ParameterSchema, MessagesNameFieldValueRangeAndUnit) {
  ImpedanceParams p;
  p.sigma = 1.5;
  EXPECT_EQ(refusal(p), "ImpedanceParams.sigma = 1.5 is out of range: must satisfy 0 < sigma < 1");
  p = ImpedanceParams{};
  p.m = 0.0;
  EXPECT_EQ(refusal(p), "ImpedanceParams.m = 0 is out of range: must satisfy 0.001 <= m <= 10000 kg");
  p = ImpedanceParams{};
  p.h = 0.0005;
  EXPECT_EQ(refusal(p), "ImpedanceParams.h = 0.0005 is out of range: must be finite and satisfy h >= 0.001 s");
  p = ImpedanceParams{};
  p.gamma_limit = 0.0;
  EXPECT_EQ(refusal(p), "ImpedanceParams.gamma_limit = 0 is out of range: must be > 0 m/s (use inf for no limit)");
  p = ImpedanceParams{};
  p.kp = 0.0;
  EXPECT_EQ(refusal(p), "ImpedanceParams.kp = 0 is out of range: must satisfy 0 < kp <= 10000");
  p = ImpedanceParams{};
  p.ts = 1.0;
  EXPECT_EQ(refusal(p), "ImpedanceParams.ts = 1 is out of range: must satisfy 1e-05 <= ts <= 0.1 s");
}

// every end as validate() checked it before the schema: open ends refused, closed ends accepted
TEST(ParameterSchema, EndsAreOpenOrClosedAsBefore) {
  struct Case {
    const char* key;
    double value;
    bool accepted;
  };
  const Case cases[] = {
      {"m", 1e-3, true},
      {"m", 1e4, true},
      {"m", 1.0001e4, false},
      {"b", 1e-3, true},
      {"b", 9.99e-4, false},
      {"k", 0.0, true},
      {"k", -1e-9, false},
      {"k", 1e9, true},
      {"sigma", 0.0, false},
      {"sigma", 1.0, false},
      {"sigma", 0.999, true},
      {"kp", 1e4, true},
      {"kp", 1e-9, true},
      {"kd", 0.0, true},
      {"ki", 1e4, true},
      {"ki", 1.0001e4, false},
      {"r", 0.0, false},
      {"r", kInf, false},
      {"h", 0.001, true},
      {"lambda", 0.0, false},
      {"approach_speed", 1.0, true},
      {"approach_speed", 1.0001, false},
      {"contact_threshold", 0.0, false},
      {"force_limit", kInf, true},
      {"force_limit", -kInf, false},
      {"integral_limit", std::nan(""), false},
      {"displacement_limit", 1e-9, true},
  };
  for (const Case& c : cases) {
    ImpedanceParams p;
    p.*entry(c.key).field = c.value;
    EXPECT_EQ(refusal(p).empty(), c.accepted) << c.key << " = " << c.value << ": " << refusal(p);
  }
}

// a law's unread groups are not checked, but the anti-windup limits are, whatever the law
TEST(ParameterSchema, UnreadGroupsAreSkippedAndLimitsCheckedAlways) {
  ImpedanceParams p = ImpedanceParams::cic(1.0, 10.0, 0.0);
  p.sigma = 5.0;
  p.kp = -1.0;
  p.r = -1.0;
  EXPECT_EQ(refusal(p), "");
  p.integral_limit = -1.0;
  EXPECT_NE(refusal(p).find("ImpedanceParams.integral_limit = -1"), std::string::npos) << refusal(p);
}

// a plant table's ends that name another field read that field's value, and 0 switches off where allowed
TEST(ParameterSchema, PlantEndsReadOtherFieldsAndZeroSwitchesOff) {
  sim::SensorParams s;
  s.range = 10.0;
  s.bias = -10.0;
  s.noise_std = 10.0;
  EXPECT_NO_THROW(s.validate());
  s.bias = -10.5;
  try {
    s.validate();
    ADD_FAILURE() << "bias beyond -range accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "sensor.bias = -10.5 is out of range: must satisfy -10 <= bias <= 10 N");
  }
  s.bias = 0.0;
  s.bits = 0;
  s.cutoff_hz = 0.0;
  EXPECT_NO_THROW(s.validate());
  s.bits = 3;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  // the position loop's lag is checked only when it is modelled
  sim::PositionLoopParams loop;
  loop.natural_frequency_hz = 0.0;
  EXPECT_NO_THROW(loop.validate());
  loop.model = sim::PositionLoopKind::second_order;
  EXPECT_THROW(loop.validate(), std::invalid_argument);
  // the patch's edge is bounded by its length
  sim::EnvironmentParams env;
  env.patch.edge = env.patch.length;
  EXPECT_NO_THROW(env.validate());
  env.patch.edge = 1.01 * env.patch.length;
  EXPECT_THROW(env.validate(), std::invalid_argument);
}

// every default of every table is a value its validate() accepts, and its text names the key
TEST(ParameterSchema, DefaultsAreAllowedAndRulesNameTheirKeys) {
  EXPECT_EQ(refusal(ImpedanceParams{}), "");
  EXPECT_NO_THROW(sim::SensorParams{}.validate());
  EXPECT_NO_THROW(sim::EnvironmentParams{}.validate());
  EXPECT_NO_THROW(sim::PositionLoopParams{}.validate());
  EXPECT_NO_THROW(process::ProcessParams{}.validate());
  for (const auto& f : sim::kSensorParameters)
    EXPECT_NE(validation::describe(f.spec).find(f.spec.key), std::string::npos) << f.spec.key;
  EXPECT_EQ(validation::describe(sim::kSensorParameters[2].spec), "-range <= bias <= range");
  EXPECT_EQ(validation::describe(sim::kSensorParameters[3].spec), "4 <= bits <= 24, or be 0 (off)");
  EXPECT_EQ(validation::describe({"h", "s", entry("h").allowed, ""}), "h >= ts");
  EXPECT_EQ(validation::describe({"gamma_limit", "m/s", entry("gamma_limit").allowed, ""}), "> 0 (use inf for no limit)");
}

// the message validate() throws for `p` of a plant table, or "" when it accepts it
template <class P>
std::string plant_refusal(const P& p) {
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// the pad's, the arm's and the gravity's tables: their defaults pass, each row's key, range and unit
// is what validate() says
TEST(ParameterSchema, PadArmAndGravityTablesAreWhatValidateChecks) {
  EXPECT_EQ(plant_refusal(sim::PadPlantParams{}), "");
  EXPECT_EQ(plant_refusal(sim::PandaPlantParams{}), "");
  EXPECT_EQ(plant_refusal(sim::SensorGravityParams{}), "");
  sim::PadPlantParams pad;
  pad.damping = 2e5;
  EXPECT_EQ(plant_refusal(pad), "plant.pad.damping = 200000 is out of range: must satisfy 0 <= damping <= 100000 N*s/m");
  pad = {};
  pad.substeps = 0;
  EXPECT_EQ(plant_refusal(pad), "plant.pad.substeps = 0 is out of range: must satisfy 1 <= substeps <= 1000");
  sim::PandaPlantParams arm;
  arm.path_start[1] = std::nan("");
  EXPECT_EQ(plant_refusal(arm), "plant.panda.path_start = nan is out of range: must be finite");
  sim::SensorGravityParams gravity;
  gravity.calibration_max_tilt_deg = 0.0;
  EXPECT_EQ(plant_refusal(gravity),
            "sensor.gravity.calibration_max_tilt_deg = 0 is out of range: must satisfy 0 < calibration_max_tilt_deg "
            "<= 180 deg");
  gravity = {};
  gravity.calibration_poses = 2;
  EXPECT_EQ(plant_refusal(gravity),
            "sensor.gravity.calibration_poses = 2 is out of range: must satisfy 3 <= calibration_poses <= 1000");
  // each table's defaults are its struct's
  EXPECT_EQ(sim::kPadParameters[2].default_value(), 0.01);
  EXPECT_EQ(sim::kPandaPlantParameters[1].default_value(), 2.0);
  EXPECT_EQ(sim::kSensorGravityParameters[0].default_value(), 10.0);
  EXPECT_EQ(sim::kForceParameters[0].default_value(), 5.0);
  EXPECT_EQ(sim::kScenarioParameters[1].spec.allowed.lo, kSampleTimeParameter.allowed.lo);
}

// the stability analysis's plant: its own table, each field named by its scenario key with its unit,
// the lag checked only when modelled and the delays' sum bounded by the analysis's size
TEST(ParameterSchema, LoopPlantTableNamesScenarioKeysRangesAndUnits) {
  EXPECT_EQ(plant_refusal(LoopPlant{}), "");
  LoopPlant loop;
  loop.stiffness = 0.0;
  EXPECT_EQ(plant_refusal(loop),
            "plant.environment.stiffness = 0 is out of range: must satisfy 1 <= stiffness <= 1000000000 N/m");
  loop = {};
  loop.robot_natural_frequency_hz = 0.0;
  EXPECT_EQ(plant_refusal(loop), "");
  loop.robot_second_order = true;
  EXPECT_EQ(plant_refusal(loop),
            "plant.robot.natural_frequency_hz = 0 is out of range: must satisfy 0.1 <= natural_frequency_hz <= 10000 Hz");
  loop = {};
  loop.sensor_cutoff_hz = 0.05;
  EXPECT_EQ(plant_refusal(loop),
            "sensor.cutoff_hz = 0.05 is out of range: must satisfy 0.1 <= cutoff_hz <= 10000 Hz, or be 0 (off)");
  loop = {};
  loop.robot_delay_samples = 20;
  loop.sensor_delay_samples = 20;
  EXPECT_NE(plant_refusal(loop).find("plant.robot.delay_samples + sensor.delay_samples = 40"), std::string::npos);
  loop.sensor_delay_samples = 31;
  EXPECT_EQ(plant_refusal(loop),
            "sensor.delay_samples = 31 is out of range: must satisfy 0 <= delay_samples <= 30 samples");
}

// the Nyquist rule of the sensor's cut-off, stated once: the sensor's configure() and the scenario both
// read it, with the bound 0.5 / ts in Hz
TEST(ParameterSchema, SensorCutoffAboveNyquistIsRefusedWithItsBoundAndUnit) {
  sim::SensorParams s;
  s.model = sim::SensorModelKind::realistic;
  s.cutoff_hz = 500.0;
  try {
    sim::require_cutoff_below_nyquist(s, 0.001);
    ADD_FAILURE() << "a cutoff at the Nyquist frequency accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "sensor.cutoff_hz = 500 is out of range: must satisfy 0 < cutoff_hz < 500 Hz");
  }
  EXPECT_NO_THROW(sim::require_cutoff_below_nyquist(s, 0.0005));
  s.model = sim::SensorModelKind::ideal;
  EXPECT_NO_THROW(sim::require_cutoff_below_nyquist(s, 0.001));
  s.model = sim::SensorModelKind::realistic;
  sim::ForceSensor sensor;
  EXPECT_THROW(sensor.configure(s, 0.001), std::invalid_argument);
}

}  // namespace
}  // namespace grindforce
