// a law added through the table reaches the scenario keys, the simulator, the comparison and the
// stability analysis without code of their own: admittance with feed-forward in paper-6.1-flat
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/stability_report.hpp"
#include "support/test_support.hpp"

namespace grindforce::sim {
namespace {

using grindforce::test::flat_text;
using grindforce::test::has_all;
using grindforce::test::replaced;

// paper-6.1-flat (300 N/m) with an admittance controller beside the paper's three
std::string with_admittance(const std::string& body) {
  return replaced(flat_text(), "controllers:\n", "controllers:\n  admittance:\n" + body);
}

const std::string kAdmittance =
    "    m: 1.0\n    b: 10.0\n    feedforward_compliance: 0.0033333\n    r: 100.0\n    h: 0.01\n";

TEST(AdmittanceScenario, KeysComeFromTheTable) {
  const Scenario s = parse_scenario(with_admittance(kAdmittance), "test.yaml");
  const ControllerSpec* c = s.find_controller("admittance");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->params.law, ImpedanceLaw::admittance);
  EXPECT_EQ(c->params.feedforward_compliance, 0.0033333);
  EXPECT_TRUE(c->params.use_ntd);  // on by default, as its table row says
  EXPECT_EQ(c->params.r, 100.0);
}

TEST(AdmittanceScenario, MissingAndForeignKeysAreRefused) {
  // the compliance is required for this law
  try {
    parse_scenario(with_admittance("    m: 1.0\n    b: 10.0\n    r: 100.0\n    h: 0.01\n"), "test.yaml");
    FAIL() << "accepted without feedforward_compliance";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has_all(e.what(), {"controllers.admittance.feedforward_compliance", "missing"}));
  }
  // an adaptation rate means nothing to it
  try {
    parse_scenario(with_admittance(kAdmittance + "    sigma: 0.003\n"), "test.yaml");
    FAIL() << "accepted sigma";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has_all(e.what(), {"controllers.admittance.sigma", "unknown key"}));
  }
  // the compliance is named by CIC's key table only for this law
  try {
    parse_scenario(replaced(flat_text(), "    b: 10.0\n", "    b: 10.0\n    feedforward_compliance: 0.01\n"),
                   "test.yaml");
    FAIL() << "CIC accepted a compliance";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has_all(e.what(), {"controllers.cic.feedforward_compliance", "unknown key"}));
  }
}

// the comparison runs it, the verdict covers it, and the feed-forward brings the tool in faster
// and gentler than CIC with the same impedance
TEST(AdmittanceScenario, ComparedAndAnalysedLikeThePapersLaws) {
  const Scenario s = parse_scenario(with_admittance(kAdmittance), "test.yaml");
  const std::vector<ComparisonRow> rows = compare_scenario(s);
  const ComparisonRow* adm = nullptr;
  const ComparisonRow* cic = nullptr;
  for (const auto& r : rows) {
    if (r.controller == "admittance") adm = &r;
    if (r.controller == "cic") cic = &r;
  }
  ASSERT_NE(adm, nullptr);
  ASSERT_NE(cic, nullptr);
  EXPECT_EQ(adm->faults, 0u);
  EXPECT_TRUE(adm->metrics.settled);
  EXPECT_LT(adm->metrics.overshoot_pct, cic->metrics.overshoot_pct);
  EXPECT_LT(adm->metrics.max_abs_error, 0.2);
  const StabilityReport report = stability_report(s, *s.find_controller("admittance"), 10.0, 1e6);
  const StabilityReport same = stability_report(s, *s.find_controller("cic"), 10.0, 1e6);
  EXPECT_TRUE(report.verdict.stable);
  EXPECT_EQ(report.verdict.spectral_radius, same.verdict.spectral_radius);
  EXPECT_FALSE(stability_refusal(s, *s.find_controller("admittance")).has_value());
}

}  // namespace
}  // namespace grindforce::sim
