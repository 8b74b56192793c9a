// the safety supervisor: each fault ends in its documented safe state within a stated number of cycles
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grindforce/core/safety_supervisor.hpp"

namespace grindforce {
namespace {

// limits used below: 1 kHz, 50 N, 20 cycles of silence, 50 cycles of hold, gap 10
SafetyParams params() {
  SafetyParams p;
  p.timeout_cycles = 20;
  p.hold_cycles = 50;
  return p;
}

// a healthy input: in contact at 5 N, dx = 1 mm
SafetyInput healthy(double dx = 0.001) {
  SafetyInput in;
  in.f_measured = 5.0;
  in.dx = dx;
  in.x_reference = -0.002;
  return in;
}

// a supervisor that has run 100 healthy cycles, settled on its command
SafetySupervisor settled() {
  SafetySupervisor s;
  s.configure(params());
  s.reset(-0.001);
  for (int k = 0; k < 100; ++k) s.step(healthy());
  return s;
}

// runs `n` cycles of `in` and returns the last command
double run(SafetySupervisor& s, const SafetyInput& in, int n) {
  double x = s.command();
  for (int k = 0; k < n; ++k) x = s.step(in);
  return x;
}

// healthy cycles follow x_r + dx and stay active
TEST(SafetySupervisor, FollowsWhenHealthy) {
  SafetySupervisor s = settled();
  EXPECT_EQ(s.state(), SafetyState::active);
  EXPECT_EQ(s.cause(), FaultCause::none);
  EXPECT_DOUBLE_EQ(s.command(), -0.001);
}

// limits are validated: the force limit may not exceed the sensor's 200 N
TEST(SafetySupervisor, ValidatesLimits) {
  SafetyParams p;
  p.force_limit = 250.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = SafetyParams{};
  p.command_rate_limit = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_NO_THROW(SafetyParams{}.validate());
}

// a force spike: latched on the same cycle, retracting from the next command on
TEST(SafetySupervisor, ForceSpikeRetractsAtOnce) {
  SafetySupervisor s = settled();
  SafetyInput spike = healthy();
  spike.f_measured = 80.0;
  const double before = s.command();
  const double x = s.step(spike);
  EXPECT_EQ(s.state(), SafetyState::retract);
  EXPECT_EQ(s.cause(), FaultCause::force_limit);
  EXPECT_EQ(s.fault_cycle(), 100u);
  EXPECT_LT(x, before);
  // retracts to retract_distance behind, at most retract_speed, then stays
  const double end = run(s, healthy(), 2000);
  EXPECT_NEAR(end, before - s.params().retract_distance, 1e-12);
  EXPECT_EQ(s.cause(), FaultCause::force_limit);
}

// the worst of a cycle's records (f_peak) trips the limit even when the newest is normal; a peak
// within the limit does not
TEST(SafetySupervisor, PeakForceOfTheCycleRetracts) {
  SafetySupervisor s = settled();
  SafetyInput in = healthy();
  in.f_peak = 49.0;
  s.step(in);
  EXPECT_EQ(s.state(), SafetyState::active);
  in.f_peak = -120.0;
  s.step(in);
  EXPECT_EQ(s.cause(), FaultCause::force_limit);
  EXPECT_EQ(s.state(), SafetyState::retract);
  SafetySupervisor t = settled();
  in.f_peak = std::numeric_limits<double>::quiet_NaN();
  t.step(in);
  EXPECT_EQ(t.cause(), FaultCause::non_finite);
}

// an operator's stop retracts at once from active (latched as interrupted) and from hold (the
// cause kept), rate-limited to retract_distance behind; retracted() tells when it is there
TEST(SafetySupervisor, InterruptRetracts) {
  SafetySupervisor s = settled();
  const double before = s.command();
  s.interrupt();
  EXPECT_EQ(s.state(), SafetyState::retract);
  EXPECT_EQ(s.cause(), FaultCause::interrupted);
  EXPECT_FALSE(s.retracted());
  const double step = std::min(s.params().retract_speed, s.params().command_rate_limit) * s.params().ts;
  EXPECT_NEAR(s.step(healthy()), before - step, 1e-15);
  const int cycles = static_cast<int>(std::ceil(s.params().retract_distance / step));
  run(s, healthy(), cycles - 2);
  EXPECT_FALSE(s.retracted());
  run(s, healthy(), 2);
  EXPECT_TRUE(s.retracted());
  EXPECT_NEAR(s.command(), before - s.params().retract_distance, 1e-12);
  // from hold: the latched cause stays, the retract starts now
  SafetySupervisor h = settled();
  SafetyInput stale = healthy();
  stale.fresh = false;
  run(h, stale, 21);
  ASSERT_EQ(h.state(), SafetyState::hold);
  const double held = h.command();
  h.interrupt();
  EXPECT_EQ(h.state(), SafetyState::retract);
  EXPECT_EQ(h.cause(), FaultCause::sensor_timeout);
  EXPECT_NEAR(h.step(stale), held - step, 1e-15);  // a hold of 49 more cycles would have kept it
}

// NaN anywhere: latched on that cycle, command finite and moving away
TEST(SafetySupervisor, NonFiniteFaultsAndCommandStaysFinite) {
  for (int which = 0; which < 3; ++which) {
    SafetySupervisor s = settled();
    SafetyInput in = healthy();
    (which == 0 ? in.f_measured : which == 1 ? in.dx : in.x_reference) = std::numeric_limits<double>::quiet_NaN();
    const double x = s.step(in);
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_EQ(s.cause(), FaultCause::non_finite) << which;
    EXPECT_EQ(s.state(), SafetyState::retract);
    EXPECT_TRUE(std::isfinite(run(s, in, 100)));
  }
}

// silence: on the 21st cycle without fresh data (timeout_cycles = 20) the fault latches in hold;
// the hold lasts hold_cycles = 50 cycles counting that one, then the command retracts
TEST(SafetySupervisor, SilenceHoldsThenRetracts) {
  SafetySupervisor s = settled();
  SafetyInput stale = healthy();
  stale.fresh = false;
  const double held = s.command();
  run(s, stale, 20);
  EXPECT_EQ(s.state(), SafetyState::active);
  s.step(stale);
  EXPECT_EQ(s.state(), SafetyState::hold);
  EXPECT_EQ(s.cause(), FaultCause::sensor_timeout);
  EXPECT_EQ(run(s, healthy(0.005), 49), held);
  EXPECT_EQ(s.state(), SafetyState::hold);
  EXPECT_LT(s.step(healthy()), held);
  EXPECT_EQ(s.state(), SafetyState::retract);
}

// a sequence gap beyond the tolerance latches in hold; within it nothing happens
TEST(SafetySupervisor, SequenceGap) {
  SafetySupervisor s = settled();
  SafetyInput in = healthy();
  in.sequence_gap = 10;
  s.step(in);
  EXPECT_EQ(s.state(), SafetyState::active);
  in.sequence_gap = 11;
  s.step(in);
  EXPECT_EQ(s.state(), SafetyState::hold);
  EXPECT_EQ(s.cause(), FaultCause::sequence_gap);
}

// a robot reporting an error holds on that cycle (the command stops moving), then retracts
// hold_cycles later, as a silent robot does
TEST(SafetySupervisor, RobotErrorHoldsThenRetracts) {
  SafetySupervisor s = settled();
  SafetyInput in = healthy();
  const double held = s.step(in);
  in.robot_error = true;
  EXPECT_EQ(s.step(in), held);
  EXPECT_EQ(s.state(), SafetyState::hold);
  EXPECT_EQ(s.cause(), FaultCause::robot_status);
  EXPECT_EQ(run(s, in, 49), held);
  EXPECT_EQ(s.state(), SafetyState::hold);
  EXPECT_LT(s.step(in), held);
  EXPECT_EQ(s.state(), SafetyState::retract);
}

// dx beyond its limit, or moving faster than its rate limit, retracts at once
TEST(SafetySupervisor, DisplacementLimits) {
  SafetySupervisor s = settled();
  s.step(healthy(0.06));
  EXPECT_EQ(s.cause(), FaultCause::displacement_limit);
  SafetySupervisor r = settled();
  r.step(healthy(0.001 + 0.2 * 0.001));
  EXPECT_EQ(r.cause(), FaultCause::displacement_rate_limit);
  EXPECT_EQ(r.state(), SafetyState::retract);
}

// sensor status and controller faults retract at once
TEST(SafetySupervisor, SensorAndControllerFaults) {
  SafetySupervisor s = settled();
  SafetyInput in = healthy();
  in.sensor_error = true;
  s.step(in);
  EXPECT_EQ(s.cause(), FaultCause::sensor_status);
  SafetySupervisor c = settled();
  in = healthy();
  in.controller_status = Status::output_out_of_range;
  c.step(in);
  EXPECT_EQ(c.cause(), FaultCause::controller_fault);
}

// the fault is latched: healthy cycles do not clear it, only reset() does; the first cause stays
TEST(SafetySupervisor, LatchedUntilReset) {
  SafetySupervisor s = settled();
  SafetyInput spike = healthy();
  spike.f_measured = -60.0;
  s.step(spike);
  SafetyInput nan = healthy();
  nan.f_measured = std::nan("");
  s.step(nan);
  run(s, healthy(), 500);
  EXPECT_EQ(s.cause(), FaultCause::force_limit);
  EXPECT_EQ(s.fault_cycle(), 100u);
  s.reset(-0.002);
  EXPECT_EQ(s.state(), SafetyState::active);
  EXPECT_EQ(s.cause(), FaultCause::none);
  EXPECT_EQ(s.cycles(), 0u);
}

// contact lost while force is wanted: detected after contact_loss_cycles (50) cycles below
// contact_force, counted once, reported without a fault; regained contact clears the flag
TEST(SafetySupervisor, ContactLossIsReported) {
  SafetySupervisor s = settled();
  SafetyInput in = healthy();
  in.f_desired = 5.0;
  s.step(in);
  in.f_measured = 0.1;
  run(s, in, 50);
  EXPECT_FALSE(s.contact_lost());
  s.step(in);
  EXPECT_TRUE(s.contact_lost());
  run(s, in, 100);
  EXPECT_EQ(s.contact_losses(), 1u);
  EXPECT_EQ(s.state(), SafetyState::active);
  in.f_measured = 5.0;
  s.step(in);
  EXPECT_FALSE(s.contact_lost());
  // without a wanted force, low force is no loss
  SafetySupervisor idle = settled();
  in.f_desired = 0.0;
  in.f_measured = 0.0;
  run(idle, in, 500);
  EXPECT_EQ(idle.contact_losses(), 0u);
}

// a jump of the target is rate-limited: at most command_rate_limit * ts per cycle
TEST(SafetySupervisor, CommandIsRateLimited) {
  SafetyParams p = params();
  p.displacement_rate_limit = 100.0;
  SafetySupervisor s;
  s.configure(p);
  s.reset(0.0);
  const double step = p.command_rate_limit * p.ts;
  SafetyInput in = healthy(0.0);
  in.x_reference = 0.0;
  s.step(in);
  in.dx = 0.015;
  double prev = s.command();
  for (int k = 0; k < 200; ++k) {
    const double x = s.step(in);
    EXPECT_LE(std::abs(x - prev), step + 1e-15);
    prev = x;
  }
  EXPECT_NEAR(prev, 0.015, 1e-12);
  EXPECT_EQ(s.state(), SafetyState::active);
}

// a loop that cannot hold its period: a burst of missed deadlines up to the budget passes, one
// more latches deadline_overrun in hold; a sustained miss rate above 10 % does too, one below it never
TEST(SafetySupervisor, DeadlineOverrunBeyondItsBudgetHolds) {
  // a burst: 50 missed at once is within the budget of 50, the 51st is not
  SafetySupervisor burst = settled();
  SafetyInput late = healthy();
  late.deadlines_missed = 50;
  burst.step(late);
  EXPECT_EQ(burst.state(), SafetyState::active);
  late.deadlines_missed = 1;
  burst.step(late);
  EXPECT_EQ(burst.state(), SafetyState::hold);
  EXPECT_EQ(burst.cause(), FaultCause::deadline_overrun);
  // sustained: one miss every 5 cycles (20 %) faults
  SafetySupervisor sustained = settled();
  int k = 0;
  for (; k < 20000 && sustained.state() == SafetyState::active; ++k) {
    SafetyInput in = healthy();
    in.deadlines_missed = k % 5 == 0 ? 1 : 0;
    sustained.step(in);
  }
  EXPECT_EQ(sustained.cause(), FaultCause::deadline_overrun);
  EXPECT_LT(k, 20000);
  // one miss every 20 cycles (5 %) drains faster than it fills: never a fault
  SafetySupervisor tolerated = settled();
  for (int n = 0; n < 100000; ++n) {
    SafetyInput in = healthy();
    in.deadlines_missed = n % 20 == 0 ? 1 : 0;
    tolerated.step(in);
  }
  EXPECT_EQ(tolerated.state(), SafetyState::active);
  EXPECT_EQ(tolerated.cause(), FaultCause::none);
}

}  // namespace
}  // namespace grindforce
