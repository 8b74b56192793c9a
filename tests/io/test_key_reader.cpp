// the one strict key reader: lines, overrides and their origins, typed getters, name tables, unknown
// keys, and the law block read by one function for a scenario's controller and a config's `control:`
#include "grindforce/io/key_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/io/calibration_io.hpp"
#include "grindforce/runtime/config.hpp"
#include "grindforce/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace grindforce::io {
namespace {

using test::has_all;

// the message `f` throws, or "" when it does not
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

enum class Shape { flat, slope, arc };
constexpr NameTable<Shape, 3> kShapes{{{"flat", Shape::flat}, {"slope", Shape::slope}, {"arc", Shape::arc}}};

// a key nobody asked for is named with its line; each one is, one per line, with the nearest known key
TEST(KeyReader, UnknownKeysAreNamedWithTheirLines) {
  KeyReader in("s.yaml", "a: 1\nb:\n  c: 2\n  cc: 3\nzz: 4\n");
  EXPECT_EQ(in.number("a"), 1.0);
  EXPECT_EQ(in.number("b.c", 0.0), 2.0);
  EXPECT_EQ(refusal([&] { in.finish(); }),
            "s.yaml:4: key 'b.cc': unknown key; did you mean 'b.c'?\ns.yaml:5: key 'zz': unknown key");
  // once asked for, nothing is left
  EXPECT_EQ(in.number("b.cc", 0.0), 3.0);
  EXPECT_EQ(in.number("zz", 0.0), 4.0);
  EXPECT_EQ(refusal([&] { in.finish(); }), "");
}

// a --set names itself, an override file's key its file and line, a file's key its line
TEST(KeyReader, OverridesNameTheirOrigins) {
  KeyReader in("s.yaml", "a: 1\nb:\n  c: 2\n", {.document = "scenario"});
  in.apply({"a", "5", ""});
  in.apply({"b.c", "7", "tuned.yaml:3"});
  in.apply({"b.d", "8", "tuned.yaml:4"});
  EXPECT_EQ(in.number("a"), 5.0);
  EXPECT_EQ(in.number("b.c"), 7.0);
  EXPECT_EQ(in.where("a"), "s.yaml: --set a");
  EXPECT_EQ(in.where("b.c"), "tuned.yaml:3: key 'b.c'");
  EXPECT_EQ(in.where("nobody"), "s.yaml: key 'nobody'");
  const std::string unknown = "tuned.yaml:4: key 'b.d': no such key in this scenario; did you mean 'b.c'?";
  EXPECT_EQ(refusal([&] { in.finish(); }), unknown);
  // a range check after reading is named where its key was given
  EXPECT_EQ(in.located("a = 5 is out of range"), "s.yaml: --set a: a = 5 is out of range");
  EXPECT_EQ(in.located("z = 1 is out of range"), "s.yaml: z = 1 is out of range");
  // a value that is not YAML, and a key with an empty part, name who gave them
  EXPECT_TRUE(has_all(refusal([&] { in.apply({"a", "[1", ""}); }), {"s.yaml: --set a=[1", "not YAML"}));
  EXPECT_TRUE(has_all(refusal([&] { in.apply({"a..b", "1", "t.yaml:2"}); }), {"t.yaml:2: key 'a..b'", "empty"}));
  // a key below a value is named as such
  KeyReader below("s.yaml", "a: 1\n");
  below.apply({"a.b", "1", ""});
  (void)below.number("a");
  EXPECT_EQ(refusal([&] { below.finish(); }), "s.yaml: --set a.b: 'a' is a value, not a mapping");
}

// a range refusal names the key (with its line), the value and the range
TEST(KeyReader, RangeErrorsNameKeyValueAndRange) {
  KeyReader in("c.yaml", "safety:\n  hold_ms: 20000\n  cycles: 0\n  gap: -1\n");
  EXPECT_EQ(refusal([&] { (void)in.number("safety.hold_ms", 50.0, 0.0, 10000.0, "[ms]"); }),
            "c.yaml:2: key 'safety.hold_ms': safety.hold_ms = 20000 is out of range: must satisfy 0 <= hold_ms <= "
            "10000 [ms]");
  EXPECT_EQ(refusal([&] { (void)in.integer("safety.cycles", 5, 1, 99); }),
            "c.yaml:3: key 'safety.cycles': safety.cycles = 0 is out of range: must satisfy 1 <= cycles <= 99");
  EXPECT_TRUE(has_all(refusal([&] { (void)in.number("safety.gap", 0.0, 0.0, INFINITY); }),
                      {"c.yaml:4: key 'safety.gap'", "safety.gap = -1", "gap >= 0"}));
  // the fallback when not given, and a wrong type named with what it got
  EXPECT_EQ(in.number("safety.other", 3.0, 0.0, 10.0), 3.0);
  KeyReader typed("c.yaml", "x: fast\ny: [1, 2]\n");
  EXPECT_EQ(refusal([&] { (void)typed.number("x"); }), "c.yaml:1: key 'x': expected a number, got 'fast'");
  EXPECT_EQ(refusal([&] { (void)typed.integer("y", 0, 0, 9); }), "c.yaml:2: key 'y': expected an integer, got a list");
}

// a choice is one of a table's names; a wrong one lists them all; the same table names the value back
TEST(KeyReader, ChoiceErrorsListTheNames) {
  KeyReader in("s.yaml", "surface: arc\nother: round\n");
  EXPECT_EQ(in.choice("surface", kShapes, Shape::flat), Shape::arc);
  EXPECT_EQ(in.choice("missing", kShapes, Shape::slope), Shape::slope);
  EXPECT_EQ(refusal([&] { (void)in.choice("other", kShapes, Shape::flat); }),
            "s.yaml:2: key 'other': 'round' is not one of flat | slope | arc");
  EXPECT_EQ(name_of(kShapes, Shape::slope), "slope");
  EXPECT_EQ(value_named(kShapes, "arc"), Shape::arc);
  EXPECT_FALSE(value_named(kShapes, "round").has_value());
  EXPECT_EQ(table_names(kShapes, ", "), "flat, slope, arc");
  static_assert(name_of(kDampingAdaptationNames, DampingAdaptation::literal_lambda) == "literal_lambda");
}

// a key given twice in one mapping names both lines (yaml-cpp alone would keep the first)
TEST(KeyReader, DuplicateKeysAreRefused) {
  EXPECT_EQ(refusal([] { KeyReader("d.yaml", "a: 1\nb: 2\na: 3\n"); }),
            "d.yaml:3: key 'a': given twice (first on line 1)");
  EXPECT_EQ(refusal([] { KeyReader("d.yaml", "s:\n  f: 1\n  f: 2\n"); }),
            "d.yaml:3: key 's.f': given twice (first on line 2)");
  EXPECT_EQ(refusal([] { KeyReader("d.yaml", "a:\n  b: 1\na.b: 2\n"); }),
            "d.yaml:3: key 'a.b': a key may not contain '.' (it separates the levels of a key)");
}

// the root must be a mapping; an empty document is one only where the reader is told so
TEST(KeyReader, NonMappingRootIsRefused) {
  EXPECT_EQ(refusal([] { KeyReader("l.yaml", "- 1\n- 2\n", {.document = "config"}); }),
            "l.yaml: the config must be a YAML mapping");
  EXPECT_EQ(refusal([] { KeyReader("l.yaml", "just text\n", {.document = "scenario"}); }),
            "l.yaml: the scenario must be a YAML mapping");
  EXPECT_EQ(refusal([] { KeyReader("e.yaml", ""); }), "e.yaml: the document must be a YAML mapping");
  EXPECT_TRUE(KeyReader("e.yaml", "# nothing\n", {.empty_is_mapping = true}).empty());
  EXPECT_TRUE(has_all(refusal([] { KeyReader("x.yaml", "a: [1\n"); }), {"x.yaml:", "YAML syntax error"}));
}

// a calibration is read by the same reader: what calibration_yaml writes besides the parameters is
// ignored, anything else is an unknown key with its line, a wrong count names the key
TEST(KeyReader, CalibrationIsReadStrictly) {
  const std::string good =
      "weight_N: 9.0\ncom_m: [0, 0, 0.05]\ntilt_deg: [1, 2]\nforce_bias_N: [0, 0, 0]\ntorque_bias_Nm: [0, 0, 0]\n"
      "residual_rms: {force_N: [1, 2, 3], torque_Nm: [1, 2, 3]}\nposes: 12\n";
  EXPECT_EQ(parse_calibration_yaml(good, "c.yaml").com.z(), 0.05);
  EXPECT_EQ(refusal([&] { (void)parse_calibration_yaml(good + "extra: 1\n", "c.yaml"); }),
            "c.yaml:8: key 'extra': unknown key");
  EXPECT_EQ(refusal([&] { (void)parse_calibration_yaml(test::replaced(good, "[0, 0, 0.05]", "0.05"), "c.yaml"); }),
            "c.yaml:2: key 'com_m': expected a list of 3 numbers");
  EXPECT_EQ(refusal([&] { (void)parse_calibration_yaml(test::replaced(good, "weight_N: 9.0\n", ""), "c.yaml"); }),
            "c.yaml: key 'weight_N': missing (required)");
}

// one DPAVIC law block, the same lines under a scenario's controller and a config's `control:`
const std::vector<std::string> kLaw{"law: dpavic",
                                    "m: 1.0",
                                    "b: 5.0",
                                    "sigma: 0.003",
                                    "kp: 0.4",
                                    "kd: 0.1",
                                    "ki: 0.001",
                                    "r: 100.0",
                                    "h: 0.01",
                                    "adapt_from_contact: true",
                                    "contact_threshold: 0.1"};

// the block's lines indented by `indent`, one per line
std::string block(const std::vector<std::string>& lines, const std::string& indent) {
  std::string out;
  for (const auto& l : lines) out += indent + l + "\n";
  return out;
}

std::string scenario_text(const std::vector<std::string>& law) {
  return "duration: 1.0\nsample_time: 0.001\nforce: {desired: 5.0}\nplant:\n  environment: {stiffness: 300.0}\n"
         "controllers:\n  cell:\n" +
         block(law, "    ");
}

std::string control_text(const std::vector<std::string>& law) {
  return "control:\n  sample_time: 0.001\n  x_start: -0.002\n  force: {desired: 5.0}\n" + block(law, "  ");
}

// what a refusal says after naming the key: "...key 'k': PROBLEM" (its first line), the block's
// prefix left out of the keys it names
std::string problem(const std::string& message) {
  std::string first = message.substr(0, message.find('\n'));
  const auto at = first.find("': ");
  if (at != std::string::npos) first = first.substr(at + 3);
  for (const std::string prefix : {"controllers.cell.", "control."})
    for (auto p = first.find(prefix); p != std::string::npos; p = first.find(prefix)) first.erase(p, prefix.size());
  return first;
}

// the block `law` refused by the scenario reader and by the config reader
std::pair<std::string, std::string> refusals(const std::vector<std::string>& law) {
  return {refusal([&] { (void)sim::parse_scenario(scenario_text(law), "s.yaml", {}); }),
          refusal([&] { (void)runtime::parse_runtime_config(control_text(law), "cell.yaml"); })};
}

// the lines of kLaw with `from` replaced by `to` (or removed when `to` is empty)
std::vector<std::string> with(const std::string& from, const std::string& to) {
  std::vector<std::string> out;
  for (const auto& l : kLaw)
    if (l != from) out.push_back(l);
    else if (!to.empty())
      out.push_back(to);
  return out;
}

// the scenario's controllers.<name> and the runtime's control: were read by two loops under different
// rules (r and h, an unknown key, a missing one, the adaptation's names): one function reads both now
TEST(LawBlock, ScenarioControllerAndControlSectionReadIdentically) {
  const sim::Scenario s = sim::parse_scenario(scenario_text(kLaw), "s.yaml", {});
  const runtime::RuntimeConfig c = runtime::parse_runtime_config(control_text(kLaw), "cell.yaml");
  ASSERT_EQ(s.controllers.size(), 1u);
  ASSERT_TRUE(c.control.has_value());
  const ImpedanceParams& a = s.controllers[0].params;
  const ImpedanceParams& b = c.control->law;
  EXPECT_EQ(a.law, ImpedanceLaw::dpavic);
  EXPECT_EQ(a.law, b.law);
  for (const LawParameter& f : kImpedanceParameters) EXPECT_EQ(a.*f.field, b.*f.field) << f.key;
  EXPECT_EQ(a.use_ntd, b.use_ntd);
  EXPECT_EQ(a.adapt_from_contact, b.adapt_from_contact);
  EXPECT_TRUE(a.adapt_from_contact);
  EXPECT_EQ(a.adaptation, b.adaptation);
  EXPECT_EQ(a.ts, b.ts);
  // the same refusal in both, apart from where
  const std::vector<std::vector<std::string>> bad{
      with("kp: 0.4", ""),
      with("law: dpavic", "law: pid"),
      with("contact_threshold: 0.1", "bogus: 1"),
      with("adapt_from_contact: true", "adaptation: sideways"),
      with("m: 1.0", "m: heavy"),
      with("h: 0.01", "ntd: maybe"),
  };
  for (const auto& law : bad) {
    const auto [in_scenario, in_control] = refusals(law);
    EXPECT_FALSE(in_scenario.empty()) << block(law, "");
    EXPECT_EQ(problem(in_scenario), problem(in_control)) << in_scenario << "\n" << in_control;
  }
  const auto [missing, missing_control] = refusals(with("kp: 0.4", ""));
  EXPECT_TRUE(has_all(missing, {"s.yaml: key 'controllers.cell.kp'", "missing (required by law dpavic)"}));
  EXPECT_TRUE(has_all(missing_control, {"cell.yaml: key 'control.kp'", "missing (required by law dpavic)"}));
  const auto [choice, choice_control] = refusals(with("adapt_from_contact: true", "adaptation: sideways"));
  EXPECT_TRUE(has_all(choice, {"'sideways' is not one of product | literal_lambda"}));
  // the same range, named by its key
  const auto [range, range_control] = refusals(with("sigma: 0.003", "sigma: 3"));
  EXPECT_EQ(range.substr(range.find("sigma = ")), range_control.substr(range_control.find("sigma = ")));
  EXPECT_TRUE(has_all(range, {"s.yaml:", "sigma = 3 is out of range", "0 < sigma < 1"}));
  // r and h are kept with the NTD off in both (the config refused them as unknown keys)
  const std::vector<std::string> cic{"law: cic", "m: 1.0", "b: 10.0", "r: 50.0", "h: 0.02"};
  const ImpedanceParams from_scenario = sim::parse_scenario(scenario_text(cic), "s.yaml", {}).controllers[0].params;
  const ImpedanceParams from_control = runtime::parse_runtime_config(control_text(cic), "cell.yaml").control->law;
  EXPECT_FALSE(from_control.use_ntd);
  EXPECT_EQ(from_scenario.r, 50.0);
  EXPECT_EQ(from_control.r, 50.0);
  EXPECT_EQ(from_control.h, 0.02);
}

}  // namespace
}  // namespace grindforce::io
