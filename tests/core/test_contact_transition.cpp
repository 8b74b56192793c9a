// the contact transition: the gate holds the adaptation until contact, then runs the law as from
// its first sample; the guarded approach meets the surface at its speed
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/second_order_lag.hpp"

namespace grindforce {
namespace {

ImpedanceParams gated_dpavic() {
  ImpedanceParams p = ImpedanceParams::dpavic(1.0, 5.0, 0.0, 0.1, 0.4, 0.1, 0.5, 100.0, 0.01);
  p.use_ntd = false;
  p.adapt_from_contact = true;
  p.contact_threshold = 0.05;
  return p;
}

// before contact Gamma and I are exactly 0 while the PD drive moves the tool; at contact the
// adaptation starts as the law does at k = 0, worked by hand
TEST(ContactTransition, GateHoldsTheAdaptationThenStartsItByHand) {
  ImpedanceController c;
  c.configure(gated_dpavic());
  // three samples of free space: eps = 5, u = 2 (no kick), then u = 2 again
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(c.step(5.0, 0.0), Status::ok);
    EXPECT_EQ(c.state().gamma, 0.0) << k;
    EXPECT_EQ(c.state().integral, 0.0) << k;
    EXPECT_EQ(c.state().phase, ContactPhase::free_space) << k;
  }
  EXPECT_GT(c.command_offset(), 0.0);  // the impedance drove the approach
  // a reading at the threshold is not contact yet
  ASSERT_EQ(c.step(5.0, 0.05), Status::ok);
  EXPECT_EQ(c.state().phase, ContactPhase::free_space);
  EXPECT_EQ(c.state().gamma, 0.0);
  // contact (k_c = 4): eps = 4, I = ts * 4 = 0.004, Gamma = 0 (its previous values are all 0)
  ASSERT_EQ(c.step(5.0, 1.0), Status::ok);
  EXPECT_EQ(c.state().phase, ContactPhase::contact);
  EXPECT_EQ(c.state().contact_sample, 4u);
  EXPECT_EQ(c.state().gamma, 0.0);
  EXPECT_DOUBLE_EQ(c.state().integral, 0.004);
  // k_c + 1: eps = 3, Gamma = -0.1 * (0.4*4 + 0.1*0 + 0.5*0.004) / 5 = -0.03204 (no derivative
  // from the contact sample, as at k = 0), I = 0.004 + 0.003 = 0.007
  ASSERT_EQ(c.step(5.0, 2.0), Status::ok);
  EXPECT_EQ(c.state().phase, ContactPhase::force_control);
  EXPECT_NEAR(c.state().gamma, -0.03204, 1e-15);
  EXPECT_NEAR(c.state().integral, 0.007, 1e-15);
  // k_c + 2: eps = 3 again, epsdot(k_c + 1) = -1000:
  // Gamma = -0.03204 - 0.1 * (0.4*3 + 0.1*(-1000) + 0.5*0.007) / 5 = -0.03204 + 1.97593
  ASSERT_EQ(c.step(5.0, 2.0), Status::ok);
  EXPECT_NEAR(c.state().gamma, -0.03204 + 0.1 * (100.0 - 1.2 - 0.0035) / 5.0, 1e-12);
  // contact stays latched when the force drops again
  ASSERT_EQ(c.step(5.0, 0.0), Status::ok);
  EXPECT_EQ(c.state().phase, ContactPhase::force_control);
}

// after contact the gated law is the ungated one started at k_c with the tool's motion carried over:
// the same Gamma and I, sample by sample, as a law whose adaptation alone starts at k_c
TEST(ContactTransition, GatedLawEqualsTheLawShiftedToContact) {
  ImpedanceParams p = gated_dpavic();
  ImpedanceController gated;
  gated.configure(p);
  p.adapt_from_contact = false;
  // free space for 50 samples, then a force that rises and settles
  std::vector<double> fm(2000, 0.0);
  for (std::size_t k = 50; k < fm.size(); ++k) fm[k] = 5.0 - 4.8 * std::exp(-static_cast<double>(k - 50) / 80.0);
  for (std::size_t k = 0; k < 50; ++k) ASSERT_EQ(gated.step(5.0, fm[k]), Status::ok);
  // the reference: Gamma and I from k_c as the spec's recursion with zero history
  double gamma = 0.0, integral = 0.0, e_prev = 0.0, ed_prev = 0.0, i_prev = 0.0, e_last = 5.0;
  for (std::size_t k = 50; k < fm.size(); ++k) {
    ASSERT_EQ(gated.step(5.0, fm[k]), Status::ok);
    const double e = 5.0 - fm[k];
    const bool first = k == 50;
    const double ed = first ? 0.0 : (e - e_last) / p.ts;
    if (!first) gamma -= p.sigma * (p.kp * e_prev + p.kd * ed_prev + p.ki * i_prev) / p.b;
    integral += p.ts * e;
    ASSERT_NEAR(gated.state().gamma, gamma, 1e-12) << k;
    ASSERT_NEAR(gated.state().integral, integral, 1e-15) << k;
    e_prev = e, ed_prev = ed, i_prev = integral, e_last = e;
  }
}

// without the gate the phase is still tracked, and the law is unchanged
TEST(ContactTransition, UngatedLawTracksThePhaseAndAdaptsFromTheStart) {
  ImpedanceParams p = gated_dpavic();
  p.adapt_from_contact = false;
  ImpedanceController c;
  c.configure(p);
  ASSERT_EQ(c.step(5.0, 0.0), Status::ok);
  ASSERT_EQ(c.step(5.0, 0.0), Status::ok);
  EXPECT_NE(c.state().gamma, 0.0);
  EXPECT_EQ(c.state().phase, ContactPhase::free_space);
}

// a guarded approach moves at its speed in free space; at contact the NTD restarts from the
// measured force; a 30 Hz position loop behind it reaches the surface at that speed within 1 %
TEST(ContactTransition, GuardedApproachMeetsTheSurfaceAtItsSpeed) {
  ImpedanceParams p = ImpedanceParams::dpavic(1.0, 5.0, 0.0, 0.003, 0.4, 0.1, 0.001, 100.0, 0.01);
  p.adapt_from_contact = true;
  p.approach_speed = 0.004;  // 4 mm/s
  ImpedanceController c;
  c.configure(p);
  const SecondOrderLagStep lag = discretize_second_order_lag(30.0, 0.8, p.ts);
  // the tool 3 mm from a 2000 N/m surface; x is the robot's position, v its velocity
  const double gap = 0.003, ke = 2000.0;
  double x = 0.0, v = 0.0, speed_at_contact = -1.0, f_ref_at_contact = -1.0, f_at_contact = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double f = x > gap ? ke * (x - gap) : 0.0;
    ASSERT_EQ(c.step(5.0, f), Status::ok);
    if (c.state().phase == ContactPhase::free_space) {
      EXPECT_DOUBLE_EQ(c.state().dx_rate, 0.004);
      EXPECT_EQ(c.state().f_reference, 0.0);
    }
    if (c.state().phase == ContactPhase::contact) f_ref_at_contact = c.state().f_reference, f_at_contact = f;
    const double u = c.command_offset();
    const double x_next = lag.phi[0][0] * x + lag.phi[0][1] * v + lag.gamma[0] * u;
    v = lag.phi[1][0] * x + lag.phi[1][1] * v + lag.gamma[1] * u;
    if (speed_at_contact < 0.0 && x <= gap && x_next > gap) speed_at_contact = v;
    x = x_next;
  }
  EXPECT_NEAR(speed_at_contact, 0.004, 0.01 * 0.004);
  // the NTD started from the measured force, so the reference did not jump to f_d
  EXPECT_GT(f_at_contact, p.contact_threshold);
  EXPECT_LT(f_ref_at_contact - f_at_contact, 0.01);
  // and the law then holds the force
  EXPECT_NEAR(ke * (x - gap), 5.0, 0.01);
}

// the transition's parameters are validated like the others
TEST(ContactTransition, ParametersAreValidated) {
  ImpedanceParams p = gated_dpavic();
  p.contact_threshold = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.contact_threshold = 0.05;
  p.approach_speed = 2.0;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("approach_speed = 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grindforce
