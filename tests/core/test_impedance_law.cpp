// the table of laws: every consumer reads it, and the admittance law it adds
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/impedance_law.hpp"
#include "grindforce/core/stability.hpp"

namespace grindforce {
namespace {

// each row is its own enumerator's, found again by its name, and the names are distinct
TEST(ImpedanceLawTable, RowsMatchTheirEnumeratorsAndNames) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < kImpedanceLaws.size(); ++i) {
    const LawTraits& t = kImpedanceLaws[i];
    EXPECT_EQ(static_cast<std::size_t>(t.law), i) << t.name;
    EXPECT_EQ(&law_traits(t.law), &t) << t.name;
    EXPECT_EQ(law_from_name(t.name), t.law) << t.name;
    EXPECT_EQ(to_string(t.law), t.name);
    names.insert(t.name);
  }
  EXPECT_EQ(names.size(), kImpedanceLaws.size());
  EXPECT_FALSE(law_from_name("AVIC").has_value());
  EXPECT_EQ(law_names(), "cic | avic | dpavic | admittance");
}

// the gains each law runs on, from its row alone
TEST(ImpedanceLawTable, GainsFollowTheRows) {
  ImpedanceParams p = ImpedanceParams::dpavic(1.0, 5.0, 0.0, 0.003, 0.4, 0.1, 0.001, 100.0, 0.01);
  p.feedforward_compliance = 0.002;
  for (const LawTraits& t : kImpedanceLaws) {
    p.law = t.law;
    const LawGains g = law_gains(p);
    EXPECT_EQ(g.kp, t.pid ? 0.4 : 1.0) << t.name;
    EXPECT_EQ(g.kd, t.pid ? 0.1 : 0.0) << t.name;
    EXPECT_EQ(g.ki, t.pid ? 0.001 : 0.0) << t.name;
    EXPECT_EQ(g.sigma, t.adaptive ? 0.003 : 0.0) << t.name;
    EXPECT_EQ(g.feedforward, t.feedforward ? 0.002 : 0.0) << t.name;
  }
}

// validation reads the rows: a field a law does not read is not checked, one it reads is
TEST(ImpedanceLawTable, ValidationChecksOnlyWhatTheLawReads) {
  ImpedanceParams p = ImpedanceParams::cic(1.0, 10.0, 0.0);
  p.sigma = 5.0;
  p.kp = -1.0;
  p.feedforward_compliance = -1.0;
  EXPECT_NO_THROW(p.validate());
  p.law = ImpedanceLaw::admittance;
  try {
    p.validate();
    FAIL() << "a negative compliance was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ImpedanceParams.feedforward_compliance = -1"), std::string::npos) << e.what();
  }
}

// admittance, sample by sample: CIC's impedance on the error plus c_ff f_r, with the NTD's f_r
TEST(AdmittanceLaw, IsCicPlusTheFeedForwardOfTheReference) {
  const double c_ff = 1.0 / 300.0;
  ImpedanceController adm;
  adm.configure(ImpedanceParams::admittance(1.0, 10.0, 0.0, c_ff, 100.0, 0.01));
  ImpedanceParams cic_params = ImpedanceParams::cic(1.0, 10.0, 0.0);
  cic_params.use_ntd = true;
  cic_params.r = 100.0;
  cic_params.h = 0.01;
  ImpedanceController cic;
  cic.configure(cic_params);
  // the same measured forces: CIC integrates them from rest, admittance only its own part
  for (int k = 0; k < 3000; ++k) {
    const double fm = k < 500 ? 0.0 : 4.0 + std::sin(0.01 * k);
    ASSERT_EQ(adm.step(5.0, fm), Status::ok);
    ASSERT_EQ(cic.step(5.0, fm), Status::ok);
    const ImpedanceState& a = adm.state();
    ASSERT_EQ(a.f_reference, cic.state().f_reference) << k;
    ASSERT_EQ(a.feedforward, c_ff * a.f_reference) << k;
    ASSERT_NEAR(a.dx - a.feedforward, cic.state().dx, 1e-12) << k;
    ASSERT_EQ(a.dx_rate, cic.state().dx_rate) << k;
  }
  EXPECT_GT(adm.state().feedforward, 0.016);
}

// on a spring of the compliance it assumes, an ideal loop needs no impedance motion at all
TEST(AdmittanceLaw, MatchedFeedForwardHoldsTheForceWithoutError) {
  const double ke = 300.0;
  ImpedanceController adm;
  adm.configure(ImpedanceParams::admittance(1.0, 10.0, 0.0, 1.0 / ke, 100.0, 0.01));
  // the tool starts on the surface; the robot follows the command exactly
  double x = 0.0;
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(adm.step(5.0, ke * x), Status::ok);
    worst = std::max(worst, std::abs(adm.state().dx - adm.state().feedforward));
    x = adm.command_offset();
  }
  // the impedance sees only the reference's change over one sample of lag: its own motion stays
  // below 1 % of the 16.7 mm the feed-forward supplies
  EXPECT_LT(worst, 0.01 * 5.0 / ke);
  EXPECT_NEAR(ke * x, adm.state().f_reference, 1e-6);
  EXPECT_NEAR(adm.state().f_reference, 5.0, 1e-5);
}

// the feed-forward acts outside the loop: the verdict is CIC's with the same impedance
TEST(AdmittanceLaw, StabilityIsCicsAndRouthIsTheSecondOrderOne) {
  LoopPlant loop;
  loop.stiffness = 3000.0;
  loop.robot_second_order = true;
  loop.robot_natural_frequency_hz = 50.0;
  loop.robot_delay_samples = 2;
  const ImpedanceParams adm = ImpedanceParams::admittance(1.0, 10.0, 0.0, 1.0 / 3000.0, 100.0, 0.01);
  const ImpedanceParams cic = ImpedanceParams::cic(1.0, 10.0, 0.0);
  const StabilityVerdict a = analyze_stability(adm, loop), c = analyze_stability(cic, loop);
  EXPECT_EQ(a.spectral_radius, c.spectral_radius);
  EXPECT_EQ(a.states, c.states);
  EXPECT_EQ(paper_routh_verdict(adm, 3000.0).degree, 2);
  EXPECT_FALSE(largest_stable_sigma(adm, loop).has_value());
}

// one sample time: the verdict is taken at the law's own ts, so changing it changes the verdict
TEST(StabilitySampleTime, TheVerdictRunsAtTheLawsSampleTime) {
  // AVIC on an ideal robot: stable for sigma < ts b / m, so at 1 ms (0.008) but not at 0.25 ms
  LoopPlant loop;
  loop.stiffness = 300.0;
  ImpedanceParams p = ImpedanceParams::avic(1.0, 8.0, 0.0, 0.003);
  const StabilityVerdict at_1ms = analyze_stability(p, loop);
  // the slowest time constant is in the law's seconds: -ts / ln(rho)
  ASSERT_TRUE(at_1ms.stable);
  EXPECT_NEAR(at_1ms.slowest_time_constant_s, -0.001 / std::log(at_1ms.spectral_radius), 1e-12);
  p.ts = 0.00025;
  EXPECT_FALSE(analyze_stability(p, loop).stable);
}

}  // namespace
}  // namespace grindforce
