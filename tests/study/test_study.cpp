// grindforce study: the protocols against compare and tune, the paired statistics, the held-out
// evaluation, a law unstable everywhere, strict family files, and independence of --jobs
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/sim/comparison.hpp"
#include "grindforce/study/study.hpp"
#include "grindforce/tune/tuner.hpp"

namespace grindforce::study {
namespace {

// a family on paper-6.1-flat with the given parameters block
std::string family_yaml(const std::string& parameters) {
  return "name: test-family\nbase: paper-6.1-flat\nparameters:\n" + parameters;
}

// one fixed cell: the paper's own with a stiffer contact and a slower loop
const std::string kFixedCell =
    "  plant.environment.stiffness: {distribution: fixed, value: 600.0}\n"
    "  plant.robot.natural_frequency_hz: {distribution: fixed, value: 120.0}\n"
    "  plant.robot.delay_samples: {distribution: fixed, value: 2}\n";

// a family that draws
const std::string kDrawn =
    "  plant.environment.stiffness: {distribution: log_uniform, lo: 150.0, hi: 3000.0}\n"
    "  plant.robot.damping_ratio: {distribution: uniform, lo: 0.4, hi: 1.0}\n"
    "  plant.robot.delay_samples: {distribution: integer, lo: 0, hi: 3}\n";

// the fixed cell's overrides, as `simulate --set` takes them
std::vector<sim::Override> fixed_overrides() {
  return {{"plant.environment.stiffness", "600", ""},
          {"plant.robot.natural_frequency_hz", "120", ""},
          {"plant.robot.delay_samples", "2", ""}};
}

// expects parse_family to refuse `yaml` with every fragment in the message
void expect_refused(const std::string& yaml, const std::vector<std::string>& fragments) {
  try {
    parse_family(yaml, "bad.yaml");
    FAIL() << "accepted:\n" << yaml;
  } catch (const std::invalid_argument& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(Study, GivenSetsOnOneFixedCellEqualCompare) {
  const Family family = parse_family(family_yaml(kFixedCell), "fixed.yaml");
  StudyOptions options;
  options.laws = {"cic", "avic", "dpavic"};
  options.protocols = {Protocol::given};
  options.cells = 1;
  const StudyResult r = run_study(family, options);
  // compare on `simulate paper-6.1-flat --set ...` of the same cell
  const auto rows = sim::compare_scenario(sim::load_scenario("paper-6.1-flat", fixed_overrides()));
  for (const auto& law : options.laws) {
    const Outcome* o = r.find(Protocol::given, 0, law);
    ASSERT_NE(o, nullptr) << law;
    const sim::ComparisonRow* row = nullptr;
    for (const auto& x : rows)
      if (x.controller == law) row = &x;
    ASSERT_NE(row, nullptr) << law;
    ASSERT_TRUE(o->stable) << law << ": " << o->reason;
    EXPECT_EQ(o->metrics.overshoot_pct, row->metrics.overshoot_pct) << law;
    EXPECT_EQ(o->metrics.max_abs_error, row->metrics.max_abs_error) << law;
    EXPECT_EQ(o->metrics.rms_error, row->metrics.rms_error) << law;
    EXPECT_EQ(std::isnan(o->metrics.settling_time), std::isnan(row->metrics.settling_time)) << law;
    if (!std::isnan(row->metrics.settling_time)) {
      EXPECT_EQ(o->metrics.settling_time, row->metrics.settling_time);
    }
  }
}

TEST(Study, TunedPerCellOnOneFixedCellEqualsTune) {
  const Family family = parse_family(family_yaml(kFixedCell), "fixed.yaml");
  StudyOptions options;
  options.laws = {"cic", "dpavic"};
  options.protocols = {Protocol::per_cell};
  options.cells = 1;
  options.evaluations = 30;
  options.jobs = 2;
  const StudyResult r = run_study(family, options);
  const sim::Scenario cell = sim::load_scenario("paper-6.1-flat", fixed_overrides());
  for (const auto& law : options.laws) {
    // `tune paper-6.1-flat --set ... --controller LAW --evaluations 30 --seed 1`
    tune::TuneOptions t;
    t.controller = law;
    t.evaluations = 30;
    t.seed = options.seed;
    t.jobs = 1;
    const tune::TuneResult tuned = tune::tune(cell, t);
    const Outcome* o = r.find(Protocol::per_cell, 0, law);
    ASSERT_NE(o, nullptr);
    ASSERT_EQ(o->set.size(), tuned.space.size());
    for (std::size_t i = 0; i < tuned.space.size(); ++i)
      EXPECT_EQ(std::stod(o->set[i].value), tuned.tuned().values[i]) << law << " " << tuned.space[i].key;
    EXPECT_EQ(o->evaluations, tuned.candidates.size());
    ASSERT_EQ(o->stable, tuned.tuned().feasible) << o->reason;
    if (!o->stable) continue;
    EXPECT_EQ(o->metrics.overshoot_pct, tuned.tuned().outcomes.front().overshoot_pct) << law;
    EXPECT_EQ(o->metrics.max_abs_error, tuned.tuned().outcomes.front().max_error) << law;
  }
}

TEST(Paired, MatchesAHandComputedCase) {
  // cells: A wins, tie, A unstable, B unstable, A loses; differences over cells 0, 1, 4: -1, 0, 2
  const std::vector<std::optional<double>> a{1.0, 2.0, std::nullopt, 5.0, 3.0};
  const std::vector<std::optional<double>> b{2.0, 2.0, 1.0, std::nullopt, 1.0};
  const Paired p = paired(a, b, 2000, 5);
  EXPECT_EQ(p.cells, 5u);
  EXPECT_EQ(p.wins, 2.0);
  EXPECT_EQ(p.losses, 2.0);
  EXPECT_EQ(p.ties, 1.0);
  EXPECT_DOUBLE_EQ(p.win_rate, 0.5);
  EXPECT_EQ(p.both, 3u);
  EXPECT_DOUBLE_EQ(p.mean_diff, 1.0 / 3.0);
  // the bootstrap means lie between the smallest and the largest difference, around the mean
  EXPECT_GE(p.lo, -1.0);
  EXPECT_LE(p.hi, 2.0);
  EXPECT_LT(p.lo, p.mean_diff);
  EXPECT_GT(p.hi, p.mean_diff);
  EXPECT_EQ(p.verdict(), "no difference shown");
  // a constant difference: the interval is that difference, and it excludes zero
  const Paired c = paired({1.0, 1.5, 2.0}, {2.0, 2.5, 3.0}, 500, 1);
  EXPECT_EQ(c.lo, -1.0);
  EXPECT_EQ(c.hi, -1.0);
  EXPECT_EQ(c.win_rate, 1.0);
  EXPECT_EQ(c.verdict(), "better");
  EXPECT_EQ(paired({2.0, 2.0}, {1.0, 1.0}, 500, 1).verdict(), "worse");
  // the same seed, the same interval
  const Paired again = paired(a, b, 2000, 5);
  EXPECT_EQ(again.lo, p.lo);
  EXPECT_EQ(again.hi, p.hi);
}

TEST(Spread, MatchesAHandComputedCase) {
  // 1..10: median between 5 and 6, p90 at 9.1 by linear interpolation
  const Spread s = spread({10, 9, 8, 7, 6, 5, 4, 3, 2, 1});
  EXPECT_EQ(s.n, 10u);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.p90, 9.1);
  EXPECT_EQ(s.worst, 10.0);
  // a run that never settles is the worst
  const Spread never = spread({3.0, 1.0, 2.0, std::nan("")});
  EXPECT_DOUBLE_EQ(never.median, 2.5);
  EXPECT_TRUE(std::isinf(never.p90));
  EXPECT_TRUE(std::isinf(never.worst));
}

TEST(Study, HeldOutEvaluationNeverSeesItsTrainingCells) {
  const Family family = parse_family(family_yaml(kDrawn), "drawn.yaml");
  StudyOptions options;
  options.laws = {"cic"};
  options.protocols = {Protocol::family};
  options.cells = 4;
  options.training = 3;
  options.evaluations = 20;
  const StudyResult r = run_study(family, options);
  ASSERT_EQ(r.training.size(), 3u);
  for (const auto& t : r.training) {
    EXPECT_TRUE(t.training);
    for (const auto& c : r.cells) {
      EXPECT_FALSE(c.training);
      EXPECT_NE(t.values, c.values) << "training cell " << t.index << " is study cell " << c.index;
    }
  }
  // every outcome is of a study cell; a cell is drawn the same whatever the sample's size
  for (const auto& o : r.outcomes) EXPECT_LT(o.cell, options.cells);
  EXPECT_EQ(draw_cell(family, options.seed, 2).values, r.cells[2].values);
  EXPECT_EQ(draw_cell(family, options.seed, 1, true).values, r.training[1].values);
  // the family-wide set is what every held-out cell ran
  ASSERT_EQ(r.family_sets.size(), 1u);
  for (const auto& o : r.outcomes) EXPECT_EQ(o.set.size(), r.family_sets[0].set.size());
}

TEST(Study, ReportsALawUnstableEverywhere) {
  // a stiff contact behind a slow, late loop: the paper's CIC and AVIC sets diverge there
  const Family family = parse_family(family_yaml(
                                         "  plant.environment.stiffness: {distribution: uniform, lo: 2900, hi: 3000}\n"
                                         "  plant.robot.natural_frequency_hz: {distribution: fixed, value: 30}\n"
                                         "  plant.robot.delay_samples: {distribution: fixed, value: 3}\n"),
                                     "stiff.yaml");
  StudyOptions options;
  options.laws = {"cic", "avic"};
  options.protocols = {Protocol::given};
  options.cells = 3;
  const StudyResult r = run_study(family, options);
  // reported, not dropped: a row per cell, each with its verdict
  std::size_t rows = 0;
  for (const auto& o : r.outcomes) {
    ++rows;
    EXPECT_FALSE(o.stable) << o.law;
    EXPECT_FALSE(o.with_margin) << o.law;
    EXPECT_NE(o.reason.find("spectral radius"), std::string::npos) << o.reason;
  }
  EXPECT_EQ(rows, 6u);
  const std::string md = study_markdown(r);
  EXPECT_NE(md.find("| cic | 0/3 (0 %) **on no cell** | 0/3 (0 %) **unstable on every cell** |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| avic | 0/3 (0 %) **on no cell** | 0/3 (0 %) **unstable on every cell** |"), std::string::npos)
      << md;
  const std::string html = study_html(r, false);
  EXPECT_NE(html.find("<td>cic</td><td>0/3 (0 %) **on no cell**</td>"), std::string::npos) << html;
  const std::string csv = study_csv(r);
  EXPECT_NE(csv.find("a,2,avic,avic,"), std::string::npos) << csv;
}

// the family reads through the key reader: a key it does not know, at the top or in a parameter, is
// named with its line; a distribution's name is one of the table's
TEST(Family, UnknownKeyIsRefusedWithItsLine) {
  const std::string drawn = "  plant.gap: {distribution: uniform, lo: 0, hi: 0.01}\n";
  std::string message;
  try {
    parse_family(family_yaml(drawn) + "cels: 3\n", "lines.yaml");
    ADD_FAILURE() << "an unknown key accepted";
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("lines.yaml:5: key 'cels': unknown key"), std::string::npos) << message;
  try {
    parse_family(family_yaml("  plant.gap: {distribution: uniform, lo: 0, hi: 0.01, hj: 1}\n"), "lines.yaml");
    ADD_FAILURE() << "an unknown member accepted";
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("lines.yaml:4: key 'parameters.plant.gap.hj': unknown key"), std::string::npos) << message;
  try {
    parse_family(family_yaml("  plant.gap: {distribution: gaussian, lo: 0, hi: 0.01}\n"), "lines.yaml");
    ADD_FAILURE() << "an unknown distribution accepted";
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("lines.yaml:4: key 'parameters.plant.gap.distribution'"), std::string::npos) << message;
  EXPECT_NE(message.find("uniform | log_uniform | integer | fixed"), std::string::npos) << message;
}

TEST(Family, RefusesBadFamiliesNamingTheKey) {
  // a reversed (negative) range
  expect_refused(family_yaml("  plant.environment.damping: {distribution: uniform, lo: 30, hi: -5}\n"),
                 {"plant.environment.damping", "empty or reversed", "30", "-5"});
  // an unknown parameter
  expect_refused(family_yaml("  plant.environment.stifness: {distribution: uniform, lo: 1, hi: 2}\n"),
                 {"plant.environment.stifness", "unknown parameter", "plant.environment.stiffness"});
  // outside the physical range
  expect_refused(family_yaml("  plant.robot.damping_ratio: {distribution: uniform, lo: 0.4, hi: 20}\n"),
                 {"plant.robot.damping_ratio", "outside the physical range", "[0.01, 10]"});
  expect_refused(family_yaml("  plant.environment.stiffness: {distribution: log_uniform, lo: 0.5, hi: 300}\n"),
                 {"plant.environment.stiffness", "outside the physical range"});
  // a log-uniform range from zero, a fractional delay, an unknown distribution and member
  expect_refused(family_yaml("  plant.environment.damping: {distribution: log_uniform, lo: 0, hi: 30}\n"),
                 {"plant.environment.damping", "lo > 0"});
  expect_refused(family_yaml("  plant.robot.delay_samples: {distribution: integer, lo: 0, hi: 2.5}\n"),
                 {"plant.robot.delay_samples", "whole numbers"});
  expect_refused(family_yaml("  plant.gap: {distribution: normal, lo: 0, hi: 1}\n"),
                 {"plant.gap.distribution", "normal"});
  expect_refused(family_yaml("  plant.gap: {distribution: uniform, lo: 0, hi: 0.01, mean: 1}\n"),
                 {"plant.gap.mean", "unknown key"});
  // an unknown key of the family, a law the base lacks
  expect_refused("name: x\nbase: paper-6.1-flat\ncells: 3\nparameters:\n" + kDrawn, {"cells", "unknown key"});
  expect_refused("name: x\nbase: no-such-scenario\nparameters:\n" + kDrawn, {"base", "no-such-scenario"});
  const Family f = parse_family(family_yaml(kDrawn), "ok.yaml");
  try {
    controller_for(f, "admittance");
    FAIL() << "found an admittance controller in paper-6.1-flat";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("admittance"), std::string::npos);
  }
  try {
    controller_for(f, "foo");
    FAIL() << "took 'foo' for a law";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'foo' is not a law"), std::string::npos) << e.what();
  }
}

TEST(Family, BuiltInFamiliesLoad) {
  for (const auto& name : builtin_family_names()) {
    const Family f = load_family(name);
    EXPECT_EQ(f.name, name);
    for (const auto& law : {"cic", "avic", "dpavic", "admittance"}) EXPECT_NO_THROW(controller_for(f, law)) << name;
  }
  EXPECT_EQ(builtin_family_names(), (std::vector<std::string>{"paper-cells", "panda-cells"}));
}

TEST(Study, SameSeedGivesTheSameCsvWithOneAndTwoJobs) {
  const Family family = parse_family(family_yaml(kDrawn), "drawn.yaml");
  StudyOptions options;
  options.laws = {"cic", "dpavic"};
  options.cells = 3;
  options.training = 2;
  options.evaluations = 20;
  options.seed = 7;
  options.jobs = 1;
  const std::string one = study_csv(run_study(family, options));
  options.jobs = 2;
  const std::string two = study_csv(run_study(family, options));
  EXPECT_EQ(one, two);
  // and another seed draws other cells
  options.seed = 8;
  EXPECT_NE(study_csv(run_study(family, options)), one);
}

}  // namespace
}  // namespace grindforce::study
