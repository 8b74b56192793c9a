// The `process:` section: read from the built-in 6.4 scenarios, every refusal naming the key, the
// value and the range, and scenarios without one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "grindforce/process/process_params.hpp"
#include "grindforce/process/process_result.hpp"
#include "grindforce/process/profile_filter.hpp"
#include "grindforce/sim/override_file.hpp"

namespace {

using grindforce::process::read_process_params;
using grindforce::sim::load_scenario;
using grindforce::sim::Override;

std::string refusal(const std::string& scenario, const std::vector<Override>& overrides) {
  try {
    const auto s = load_scenario(scenario, overrides);
    (void)read_process_params(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ProcessSection, BuiltinGrindingScenariosHaveTable4) {
  for (const char* name : {"paper-6.4-grinding", "panda-6.4-grinding"}) {
    const auto p = read_process_params(load_scenario(name));
    ASSERT_TRUE(p.has_value()) << name;
    EXPECT_EQ(p->tool_diameter, 0.05);
    EXPECT_EQ(p->contact_diameter, 0.05);  // the face, not given
    EXPECT_EQ(p->spindle_rpm, 3000.0);
    EXPECT_EQ(p->grit, 100);
    EXPECT_EQ(p->cutoff, 0.8e-3);
    EXPECT_EQ(load_scenario(name).plant.environment.surface.feed_speed, 0.015);
  }
  EXPECT_FALSE(read_process_params(load_scenario("paper-6.1-flat")).has_value());
}

TEST(ProcessSection, OverridesAreRead) {
  const auto p = read_process_params(
      load_scenario("paper-6.4-grinding", {{"process.passes", "5"}, {"process.contact_diameter", "0.01"}}));
  EXPECT_EQ(p->passes, 5);
  EXPECT_EQ(p->contact_diameter, 0.01);
  // a scenario without the section gets one from --set
  EXPECT_TRUE(read_process_params(load_scenario("paper-6.1-flat", {{"process.passes", "2"}})).has_value());
}

TEST(ProcessSection, RefusalsNameKeyValueAndRange) {
  const std::string passes = refusal("paper-6.4-grinding", {{"process.passes", "0"}});
  EXPECT_NE(passes.find("--set process.passes"), std::string::npos) << passes;
  EXPECT_NE(passes.find("1 <= passes <= 1000"), std::string::npos) << passes;
  const std::string typo = refusal("paper-6.4-grinding", {{"process.pases", "2"}});
  EXPECT_NE(typo.find("unknown key"), std::string::npos) << typo;
  const std::string text = refusal("paper-6.4-grinding", {{"process.spindle_rpm", "fast"}});
  EXPECT_NE(text.find("expected a number, got 'fast'"), std::string::npos) << text;
  const std::string rpm = refusal("paper-6.4-grinding", {{"process.spindle_rpm", "-1"}});
  EXPECT_NE(rpm.find("process.spindle_rpm"), std::string::npos) << rpm;
  EXPECT_NE(rpm.find("0 <= spindle_rpm <= 100000"), std::string::npos) << rpm;
  const std::string patch = refusal("paper-6.4-grinding", {{"process.contact_diameter", "0.06"}});
  EXPECT_NE(patch.find("<= tool_diameter"), std::string::npos) << patch;
  const std::string form = refusal("paper-6.4-grinding", {{"process.form_cutoff", "0.0005"}});
  EXPECT_NE(form.find("longer than cutoff"), std::string::npos) << form;
  const std::string feed = refusal("paper-6.4-grinding", {{"plant.environment.surface.feed_speed", "0"}});
  EXPECT_NE(feed.find("feed_speed"), std::string::npos) << feed;
  const std::string list = refusal("paper-6.4-grinding", {{"process.grid", "[1, 2]"}});
  EXPECT_NE(list.find("process.grid"), std::string::npos) << list;
}

}  // namespace

namespace {

using grindforce::process::evaluate_process;
using grindforce::process::process_plan;
using grindforce::process::ProcessParams;

// does `message` hold every part?
::testing::AssertionResult holds(const std::string& message, std::initializer_list<std::string> parts) {
  for (const auto& part : parts)
    if (message.find(part) == std::string::npos)
      return ::testing::AssertionFailure() << "no '" << part << "' in: " << message;
  return ::testing::AssertionSuccess();
}

// a run of the scenario's length at a constant contact force
grindforce::sim::Trace constant_force(const grindforce::sim::Scenario& s, double force) {
  grindforce::sim::Trace trace;
  trace.resize(s.samples());
  for (double& f : trace.f_contact) f = force;
  return trace;
}

// duration=600 with profile_step=1e-7 passed a 2.8 GB profile to the run
TEST(ProcessSection, RefusesAProfileAboveTheBound) {
  const std::string m = refusal("paper-6.4-grinding", {{"duration", "600"}, {"process.profile_step", "1e-7"}});
  EXPECT_TRUE(holds(m, {"--set process.profile_step: process.profile_step = 1e-07 m gives a centre-line profile of "
                        "90500001 points over the stroke of 9 m",
                        "more than 10000000: use profile_step >= 9.05e-07 m"}));
}

// form_cutoff=10 built a 1.6 GB kernel for a NaN; a form_cutoff too long
// for the stroke gave NaN waviness with exit 0 and no reason
TEST(ProcessSection, RefusesAFormCutoffTooLongForTheStroke) {
  const std::string m = refusal("paper-6.4-grinding", {{"process.form_cutoff", "10"}});
  // the evaluated part: from 3 s of feed plus the patch radius to the stroke less it, 0.07..0.125 m
  EXPECT_TRUE(holds(m, {"--set process.form_cutoff: process.form_cutoff = 10 m is too long for the stroke of 0.15 m",
                        "the evaluated part of the centre line is 0.055 m (551 points from x = 0.07 to 0.125 m",
                        "so form_cutoff must be < 0.0276 m"}));
}

// the limit stated is exact: just below it the waviness is evaluated (finite), at it refused
TEST(ProcessSection, FormCutoffLimitIsTheLongestThatEvaluates) {
  const auto s = load_scenario("paper-6.4-grinding", {{"process.cutoff", "0.001"}});
  const auto p = read_process_params(s);
  const auto plan = process_plan(*p, s.plant.environment.surface.feed_speed, s.sample_time, s.samples(),
                                 s.metrics.steady_after);
  const double limit = plan.form_cutoff_limit(p->profile_step);
  EXPECT_NEAR(limit, 0.0276, 1e-12);
  const auto below = load_scenario("paper-6.4-grinding", {{"process.form_cutoff", "0.02759"}});
  const auto r = evaluate_process(*read_process_params(below), below, constant_force(below, 5.0));
  EXPECT_GT(r.waviness.count, 0u);
  EXPECT_TRUE(std::isfinite(r.waviness.wq));
  EXPECT_NE(refusal("paper-6.4-grinding", {{"process.form_cutoff", "0.0276"}}).find("must be < 0.0276 m"),
            std::string::npos);
}

// a run that ends before the footprint has passed the steady start had NaN everywhere
TEST(ProcessSection, RefusesARunThatLeavesNothingToEvaluate) {
  const std::string m = refusal("paper-6.4-grinding", {{"duration", "3.5"}});
  EXPECT_TRUE(holds(m, {"the stroke of 0.0525 m (plant.environment.surface.feed_speed x duration) leaves no part of "
                        "the centre line to evaluate: it is evaluated from x = 0.07 m",
                        "to x = 0.0275 m"}));
}

// the filter's work is estimated too (a long profile under a long form filter)
TEST(ProcessSection, RefusesAFilterTooCostly) {
  const std::string m = refusal("paper-6.4-grinding",
                                {{"duration", "600"}, {"process.profile_step", "1e-6"}, {"process.form_cutoff", "1"}});
  EXPECT_TRUE(holds(m, {"process.form_cutoff = 1 m at process.profile_step = 1e-06 m costs", "multiply-adds",
                        "more than 1e+10"}));
}

// a process key from an override file is named by the file and its line
TEST(ProcessSection, OverrideFileRefusalsNameTheFileAndLine) {
  const auto o = grindforce::sim::parse_override_file("# tuned\nprocess:\n  form_cutoff: 10\n", "out/tuned.yaml");
  EXPECT_TRUE(holds(refusal("paper-6.4-grinding", o),
                    {"out/tuned.yaml:3: key 'process.form_cutoff': process.form_cutoff = 10 m is too long"}));
  const auto passes = grindforce::sim::parse_override_file("process.passes: 0\n", "p.yaml");
  EXPECT_TRUE(holds(refusal("paper-6.4-grinding", passes), {"p.yaml:1: key 'process.passes'", "1 <= passes"}));
}

// the plan counts what evaluate_process allocates: the profile's points and the evaluated part
TEST(ProcessPlan, CountsThePointsEvaluateProcessLaysOut) {
  for (const char* step : {"1e-4", "3e-5", "7.7e-5"})
    for (const char* steady : {"3.0", "0.0", "2.345"}) {
      const auto s = load_scenario("paper-6.4-grinding",
                                   {{"process.profile_step", step}, {"metrics.steady_after", steady}});
      const auto p = read_process_params(s);
      const auto plan = process_plan(*p, s.plant.environment.surface.feed_speed, s.sample_time, s.samples(),
                                     s.metrics.steady_after);
      const auto r = evaluate_process(*p, s, constant_force(s, 5.0));
      std::size_t evaluated = 0;
      for (const double x : r.profile_x) evaluated += x >= r.eval_begin && x <= r.eval_end;
      EXPECT_EQ(plan.profile_points, static_cast<double>(r.profile.size())) << step << " " << steady;
      EXPECT_EQ(plan.evaluated, evaluated) << step << " " << steady;
      EXPECT_EQ(r.waviness.first, plan.first + static_cast<std::size_t>(plan.form_half)) << step << " " << steady;
      EXPECT_EQ(plan.map_cells, static_cast<double>(r.map.nx * r.map.ny));
    }
}

// a profile too short for the kernel gets NaN without building the kernel
TEST(GaussianFilter, TooShortAProfileBuildsNoKernel) {
  const std::vector<double> z(100, 1.0);
  // 2e8 weights (1.6 GB) if it were built
  EXPECT_THROW((void)grindforce::process::gaussian_weights(1e-7, 10.0), std::invalid_argument);
  const auto mean = grindforce::process::gaussian_mean_line(z, 1e-7, 10.0);
  ASSERT_EQ(mean.size(), z.size());
  EXPECT_TRUE(std::isnan(mean[50]));
  EXPECT_EQ(grindforce::process::waviness(z, 1e-7, 0.8e-3, 10.0).count, 0u);
}

}  // namespace
