// the Panda model in MuJoCo against the published kinematics and an independent inverse dynamics,
// the simulated F/T sensor in free air, and the arm grinding the built-in Panda scenarios
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/simulation.hpp"

#ifdef GRINDFORCE_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#endif

namespace grindforce::sim {
namespace {

// a random configuration inside the joint limits
PandaVector random_configuration(RandomEngine& rng) {
  const PandaLimits lim = panda_limits();
  PandaVector q{};
  for (std::size_t j = 0; j < kPandaJoints; ++j) q[j] = lim.q_min[j] + (lim.q_max[j] - lim.q_min[j]) * uniform_open01(rng);
  return q;
}

// the flange of the MuJoCo model sits where the modified-DH forward kinematics puts it
TEST(PandaModel, FlangePoseEqualsTheModifiedDhKinematics) {
  PandaArm arm(0.0005);
  RandomEngine rng(5);
  double worst_p = 0.0, worst_r = 0.0;
  for (int i = 0; i < 200; ++i) {
    const PandaVector q = random_configuration(rng);
    arm.set_configuration(q);
    const Eigen::Isometry3d model = arm.flange_pose();
    const Eigen::Isometry3d dh = panda_mdh_flange(q);
    worst_p = std::max(worst_p, (model.translation() - dh.translation()).norm());
    worst_r = std::max(worst_r, (model.linear() - dh.linear()).norm());
  }
  std::printf("flange: worst position error %.3g m, worst rotation error %.3g\n", worst_p, worst_r);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
}

#ifdef GRINDFORCE_HAVE_KDL
// the published chain in KDL: segment i turns about its frame's z at the MDH placement
KDL::Chain kdl_panda(const PandaToolParams& tool) {
  const auto mdh = panda_mdh();
  const auto links = panda_gaz_inertia();
  KDL::Chain chain;
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    const KDL::Frame place(KDL::Rotation::RotX(mdh[i].alpha), KDL::Vector(mdh[i].a, 0.0, 0.0));
    const KDL::Joint joint("j", place.p, place.M * KDL::Vector(0.0, 0.0, 1.0), KDL::Joint::RotAxis);
    const auto& l = links[i];
    const auto& I = l.inertia;
    const KDL::RotationalInertia Ic(I[0], I[1], I[2], I[3], I[4], I[5]);
    const KDL::RigidBodyInertia inertia(l.mass, KDL::Vector(l.com.x(), l.com.y(), l.com.z()), Ic);
    chain.addSegment(KDL::Segment(joint, place * KDL::Frame(KDL::Vector(0.0, 0.0, mdh[i].d)), inertia));
  }
  // the flange, then the tool as a point mass at its centre of mass (its inertia does not load gravity)
  const double mass = tool.weight / tool.gravity;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0.0, 0.0, mdh[kPandaJoints].d)),
                                KDL::RigidBodyInertia(mass, KDL::Vector(tool.com.x(), tool.com.y(), tool.com.z()))));
  return chain;
}

// gravity torques of the MuJoCo model equal KDL's recursive Newton-Euler on the published parameters
TEST(PandaModel, GravityTorquesEqualKdlRecursiveNewtonEuler) {
  const PandaToolParams tool;
  PandaArm arm(0.0005, tool);
  const KDL::Chain chain = kdl_panda(tool);
  KDL::ChainIdSolver_RNE rne(chain, KDL::Vector(0.0, 0.0, -tool.gravity));
  KDL::JntArray q(kPandaJoints), zero(kPandaJoints), tau(kPandaJoints);
  KDL::Wrenches external(chain.getNrOfSegments(), KDL::Wrench::Zero());
  RandomEngine rng(6);
  double worst = 0.0, largest = 0.0;
  for (int i = 0; i < 200; ++i) {
    const PandaVector qv = random_configuration(rng);
    for (std::size_t j = 0; j < kPandaJoints; ++j) q(static_cast<unsigned>(j)) = qv[j];
    ASSERT_GE(rne.CartToJnt(q, zero, zero, external, tau), 0);
    arm.set_configuration(qv);
    const PandaVector g = arm.gravity_torques();
    for (std::size_t j = 0; j < kPandaJoints; ++j) {
      worst = std::max(worst, std::abs(g[j] - tau(static_cast<unsigned>(j))));
      largest = std::max(largest, std::abs(g[j]));
    }
  }
  std::printf("gravity torques: worst difference %.3g N*m (largest torque %.1f N*m)\n", worst, largest);
  EXPECT_GT(largest, 10.0);
  EXPECT_LT(worst, 1e-6);
}
#endif

// in free air the sensor reads the tool's weight as the compensation model says; identified from
// noisy static poses, the compensation leaves less than 0.1 N
TEST(PandaSensor, FreeAirReadingMatchesTheModelAndCompensatesBelowATenthOfANewton) {
  const PandaToolParams tool;
  PandaArm arm(0.0005, tool);
  GravityParams truth = GravityParams::paper();
  truth.weight = tool.weight;
  truth.com = tool.com;
  truth.tilt_x = truth.tilt_y = 0.0;
  RandomEngine rng(7);
  NormalDistribution noise(0.0, 0.05);
  std::vector<GravityPose> poses;
  double model_error = 0.0;
  for (int i = 0; i < 20; ++i) {
    arm.set_configuration(random_configuration(rng));
    GravityPose pose{arm.sensor_orientation(), arm.sensor_wrench()};
    pose.wrench.force += truth.force_bias;
    pose.wrench.torque += truth.torque_bias;
    const Wrench expected = gravity_wrench(truth, pose.orientation);
    model_error = std::max({model_error, (pose.wrench.force - expected.force).norm(), (pose.wrench.torque - expected.torque).norm()});
    for (int a = 0; a < 3; ++a) pose.wrench.force(a) += noise(rng);
    poses.push_back(pose);
  }
  EXPECT_LT(model_error, 1e-9);
  GravityCompensator compensator;
  compensator.configure(identify_gravity(poses).params);
  double residual = 0.0;
  for (int i = 0; i < 20; ++i) {
    arm.set_configuration(random_configuration(rng));
    Wrench raw = arm.sensor_wrench(), contact;
    raw.force += truth.force_bias;
    raw.torque += truth.torque_bias;
    ASSERT_EQ(compensator.compensate(arm.sensor_orientation(), raw, contact), Status::ok);
    residual = std::max(residual, contact.force.norm());
  }
  std::printf("free air: model error %.3g, compensated residual %.3f N\n", model_error, residual);
  EXPECT_LT(residual, 0.1);
}

// every sample of an arm run stays inside the Panda's position, velocity and torque limits
void expect_within_limits(const Trace& trace) {
  const PandaLimits lim = panda_limits();
  ASSERT_EQ(trace.arm.size(), trace.size());
  EXPECT_EQ(trace.saturations, 0u);
  for (const ArmSample& a : trace.arm)
    for (std::size_t j = 0; j < kPandaJoints; ++j) {
      ASSERT_GE(a.q[j], lim.q_min[j]) << "joint " << j + 1;
      ASSERT_LE(a.q[j], lim.q_max[j]) << "joint " << j + 1;
      ASSERT_LE(std::abs(a.qd[j]), lim.qd_max[j]) << "joint " << j + 1;
      ASSERT_LE(std::abs(a.tau[j]), lim.tau_max[j]) << "joint " << j + 1;
    }
}

// runs a scenario's DPAVIC and checks it settles at 5 N within 3 s, stays within +-0.2 N, has no
// fault and keeps inside the joint limits; returns the trace for the scenario's own checks
Trace dpavic_settles_in_the_band(const char* name) {
  const Scenario s = load_scenario(name);
  Simulation sim(s, *s.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  const auto steps = evaluate(s, trace);
  std::printf("%s dpavic: overshoot %.2f %%, settling %.3f s, max |error| %.3f N, RMS %.3f N\n", name,
              steps[0].overshoot_pct, steps[0].settling_time, steps[0].max_abs_error, steps[0].rms_error);
  EXPECT_TRUE(steps[0].settled) << name;
  EXPECT_LT(steps[0].settling_time, 3.0) << name;
  EXPECT_LT(steps[0].max_abs_error, 0.2) << name;
  EXPECT_NEAR(trace.f_contact.back(), 5.0, 0.2) << name;
  EXPECT_EQ(trace.faults, 0u) << name;
  expect_within_limits(trace);
  return trace;
}

// on the flat plate DPAVIC settles at 5 N and stays within +-0.2 N, inside the joint limits
TEST(PandaScenario, DpavicOnTheFlatPlateSettlesAndStaysWithinTheBand) {
  const Trace trace = dpavic_settles_in_the_band("panda-6.1-flat");
  if (HasFailure()) return;
  // the tool travelled the 0.3 m along x
  EXPECT_NEAR(trace.arm.back().tool[0] - trace.arm.front().tool[0], 0.3, 0.01);
}

// on the cylinder DPAVIC settles at 5 N and stays within +-0.2 N while the tool turns with the normal
TEST(PandaScenario, DpavicOnTheCylinderSettlesAndStaysWithinTheBand) {
  const Trace trace = dpavic_settles_in_the_band("panda-6.3-curvature");
  if (HasFailure()) return;
  // the tool axis rolled with the normal by 34 degrees each way: its y component went from sin to -sin
  const auto axis_y = [](const ArmSample& a) {
    const Eigen::Quaterniond q(a.tool[3], a.tool[4], a.tool[5], a.tool[6]);
    return (q * Eigen::Vector3d::UnitZ()).y();
  };
  EXPECT_NEAR(axis_y(trace.arm.front()), std::sin(0.6), 0.01);
  EXPECT_NEAR(axis_y(trace.arm.back()), -std::sin(0.6), 0.01);
}

// every controller of every built-in Panda scenario keeps the arm inside its limits
TEST(PandaScenario, EveryControllerStaysWithinTheJointLimits) {
  std::size_t scenarios = 0;
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    if (s.plant.model != PlantModel::panda) continue;
    ++scenarios;
    for (const auto& c : s.controllers) {
      SCOPED_TRACE(std::string(name) + " " + c.name);
      Simulation sim(s, c);
      Trace trace;
      sim.run(trace);
      expect_within_limits(trace);
    }
  }
  EXPECT_EQ(scenarios, 6u);
}

// the same scenario and seed give bit-identical runs
TEST(PandaScenario, RunsAreDeterministic) {
  const Scenario s = load_scenario("panda-6.2-slope", {{"duration", "1.0"}});
  Trace a, b;
  Simulation(s, s.controllers.back()).run(a);
  Simulation(s, s.controllers.back()).run(b);
  EXPECT_EQ(a.f_contact, b.f_contact);
  EXPECT_EQ(a.f_measured, b.f_measured);
}

}  // namespace
}  // namespace grindforce::sim
