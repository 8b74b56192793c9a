// the Panda model in MuJoCo against the published kinematics and an independent inverse dynamics,
// the simulated F/T sensor in free air, and the arm grinding the built-in Panda scenarios
#include <gtest/gtest.h>
#include <mujoco/mjxmacro.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/sim/chain_kinematics.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/panda_compiled_model.hpp"
#include "grindforce/sim/panda_plant.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"
#include "support/test_support.hpp"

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
  for (std::size_t j = 0; j < kPandaJoints; ++j)
    q[j] = lim.q_min[j] + (lim.q_max[j] - lim.q_min[j]) * uniform_open01(rng);
  return q;
}

// the names of what differs between two states of one model: every array of mjData's buffer, bit
// for bit, and the counts, time, energies, warnings and solver figures of its header (the timers
// and the stack's high-water mark are statistics of the calls made, not of the state)
std::vector<std::string> state_differences(const mjModel* m, const mjData* a, const mjData* b) {
  std::vector<std::string> out;
  const auto differ = [&](const void* x, const void* y, std::size_t bytes, const char* name) {
    if (std::memcmp(x, y, bytes) != 0) out.emplace_back(name);
  };
  MJDATA_POINTERS_PREAMBLE(m)
#define X(type, name, nr, nc) \
  differ(a->name, b->name, sizeof(type) * static_cast<std::size_t>(m->nr) * static_cast<std::size_t>(nc), #name);
  MJDATA_POINTERS
#undef X
  const auto scalar = [&](auto x, auto y, const char* name) {
    if (std::memcmp(&x, &y, sizeof x) != 0) out.emplace_back(name);
  };
  scalar(a->ne, b->ne, "ne");
  scalar(a->nf, b->nf, "nf");
  scalar(a->nefc, b->nefc, "nefc");
  scalar(a->ncon, b->ncon, "ncon");
  scalar(a->time, b->time, "time");
  scalar(a->pstack, b->pstack, "pstack");
  scalar(a->maxuse_con, b->maxuse_con, "maxuse_con");
  scalar(a->maxuse_efc, b->maxuse_efc, "maxuse_efc");
  scalar(a->solver_iter, b->solver_iter, "solver_iter");
  scalar(a->solver_nnz, b->solver_nnz, "solver_nnz");
  differ(a->energy, b->energy, sizeof a->energy, "energy");
  differ(a->solver_fwdinv, b->solver_fwdinv, sizeof a->solver_fwdinv, "solver_fwdinv");
  differ(a->solver, b->solver, sizeof a->solver, "solver");
  differ(a->warning, b->warning, sizeof a->warning, "warning");
  return out;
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

// an MJCF text compiled by MuJoCo (through a file of the test's own)
std::unique_ptr<mjModel, decltype(&mj_deleteModel)> compile(const std::string& xml, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / (name + ".xml");
  std::ofstream(path) << xml;
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, static_cast<int>(sizeof error));
  std::filesystem::remove(path);
  EXPECT_NE(m, nullptr) << error;
  return {m, &mj_deleteModel};
}

// a state of model m, as mj_makeData makes it
using DataPtr = std::unique_ptr<mjData, decltype(&mj_deleteData)>;
DataPtr make_data(const mjModel* m) { return {mj_makeData(m), &mj_deleteData}; }

// the model the build compiled is what its MJCF compiles to here, byte for byte, and that MJCF is
// the arm's at the physics step of every built-in arm scenario, which therefore loads it; at another
// step, or with another tool, the arm compiles its own MJCF
TEST(PandaModel, TheCompiledModelIsItsMjcfCompiledHere) {
  const CompiledPandaModel& compiled = compiled_panda_model();
  EXPECT_EQ(std::string(compiled.mjcf), panda_mjcf({}, kCompiledPandaTimestep, PandaArm::damping()));
  EXPECT_EQ(compiled.mujoco_version, mj_version());
  const auto m = compile(std::string(compiled.mjcf), "grindforce-test-compiled");
  ASSERT_NE(m, nullptr);
  std::vector<unsigned char> here(static_cast<std::size_t>(mj_sizeModel(m.get())));
  mj_saveModel(m.get(), nullptr, here.data(), static_cast<int>(here.size()));
  ASSERT_EQ(here.size(), compiled.mjb.size());
  EXPECT_TRUE(std::equal(here.begin(), here.end(), compiled.mjb.begin())) << "the compiled model is not the MJCF's";
  EXPECT_TRUE(PandaArm(kCompiledPandaTimestep).precompiled());
  EXPECT_FALSE(PandaArm(0.001).precompiled());
  PandaToolParams heavier;
  heavier.weight = 10.0;
  EXPECT_FALSE(PandaArm(kCompiledPandaTimestep, heavier).precompiled());
  int arms = 0;
  for (const auto& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    if (s.plant.model != PlantKind::panda) continue;
    ++arms;
    EXPECT_EQ(s.sample_time / s.plant.panda.physics_substeps, kCompiledPandaTimestep) << name;
  }
  EXPECT_GT(arms, 0);
}

// the IK's kinematics are MuJoCo's own numbers: the TCP's frame and Jacobian from
// SerialChainKinematics equal mj_kinematics + mj_comPos + mj_jacSite's bit for bit, at random
// configurations inside and beyond the joint limits, at zero and at the rest posture
TEST(PandaModel, ChainKinematicsAreMujocosBitForBit) {
  const auto m = compile(panda_mjcf({}, 0.0005, PandaArm::damping()), "grindforce-test-chain");
  ASSERT_NE(m, nullptr);
  const int tcp = mj_name2id(m.get(), mjOBJ_SITE, "tcp");
  const SerialChainKinematics chain(m.get(), tcp);
  const DataPtr d = make_data(m.get());
  RandomEngine rng(11);
  int differ = 0;
  double worst = 0.0;
  for (int i = 0; i < 5000; ++i) {
    // the configuration: zero, the rest posture, then random, every fifth one beyond the limits
    PandaVector q{};
    if (i == 1) q = PandaArm::rest_posture();
    if (i > 1) q = random_configuration(rng);
    if (i > 1 && i % 5 == 0)
      for (double& qj : q) qj = 2.0 * qj + 0.25;
    // MuJoCo's calls, then the chain's
    for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q[static_cast<std::size_t>(j)];
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    std::array<mjtNum, 3 * kPandaJoints> jacp{}, jacr{};
    mj_jacSite(m.get(), d.get(), jacp.data(), jacr.data(), tcp);
    SiteKinematics site;
    chain.evaluate(q, site);
    // every double the same, bit for bit
    const bool same = std::memcmp(site.position.data(), d->site_xpos + 3 * tcp, sizeof site.position) == 0 &&
                      std::memcmp(site.rotation.data(), d->site_xmat + 9 * tcp, sizeof site.rotation) == 0 &&
                      std::memcmp(site.jacp.data(), jacp.data(), sizeof site.jacp) == 0 &&
                      std::memcmp(site.jacr.data(), jacr.data(), sizeof site.jacr) == 0;
    if (!same) ++differ;
    for (std::size_t k = 0; k < site.jacp.size(); ++k) worst = std::max(worst, std::abs(site.jacp[k] - jacp[k]));
  }
  EXPECT_EQ(differ, 0) << "of 5000 configurations; the largest Jacobian difference " << worst;
}

// the position stage is MuJoCo's own numbers: everything mj_kinematics and mj_comPos write,
// SerialChainKinematics::forward writes the same, bit for bit, at random configurations
TEST(PandaModel, ChainPositionStageIsMujocosBitForBit) {
  const auto m = compile(panda_mjcf({}, 0.0005, PandaArm::damping()), "grindforce-test-chain-forward");
  ASSERT_NE(m, nullptr);
  const SerialChainKinematics chain(m.get(), mj_name2id(m.get(), mjOBJ_SITE, "tcp"));
  const DataPtr ours = make_data(m.get()), theirs = make_data(m.get());
  // what the two stages write, array by array (name, ours, theirs, length)
  const int nb = m->nbody, nj = m->njnt;
  const auto arrays = [&](mjData* d) {
    return std::vector<std::pair<const mjtNum*, int>>{{d->xpos, 3 * nb},
                                                      {d->xquat, 4 * nb},
                                                      {d->xmat, 9 * nb},
                                                      {d->xipos, 3 * nb},
                                                      {d->ximat, 9 * nb},
                                                      {d->xanchor, 3 * nj},
                                                      {d->xaxis, 3 * nj},
                                                      {d->geom_xpos, 3 * m->ngeom},
                                                      {d->geom_xmat, 9 * m->ngeom},
                                                      {d->site_xpos, 3 * m->nsite},
                                                      {d->site_xmat, 9 * m->nsite},
                                                      {d->subtree_com, 3 * nb},
                                                      {d->cinert, 10 * nb},
                                                      {d->cdof, 6 * m->nv}};
  };
  const char* names[] = {"xpos",      "xquat",     "xmat",      "xipos",     "ximat",       "xanchor", "xaxis",
                         "geom_xpos", "geom_xmat", "site_xpos", "site_xmat", "subtree_com", "cinert",  "cdof"};
  RandomEngine rng(12);
  std::vector<int> differ(std::size(names), 0);
  for (int i = 0; i < 2000; ++i) {
    // random configurations, every fifth beyond the limits; the arrays dirtied first
    PandaVector q = random_configuration(rng);
    if (i % 5 == 0)
      for (double& qj : q) qj = 2.0 * qj - 0.25;
    for (mjData* d : {ours.get(), theirs.get()}) {
      for (const auto& [p, n] : arrays(d)) std::fill(const_cast<mjtNum*>(p), const_cast<mjtNum*>(p) + n, 7.0);
      for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q[static_cast<std::size_t>(j)];
    }
    mj_kinematics(m.get(), theirs.get());
    mj_comPos(m.get(), theirs.get());
    chain.forward(ours.get());
    const auto a = arrays(ours.get()), b = arrays(theirs.get());
    for (std::size_t k = 0; k < a.size(); ++k)
      if (std::memcmp(a[k].first, b[k].first, sizeof(mjtNum) * static_cast<std::size_t>(a[k].second)) != 0) ++differ[k];
  }
  for (std::size_t k = 0; k < differ.size(); ++k)
    EXPECT_EQ(differ[k], 0) << names[k] << " differs in 2000 configurations";
}

// a physics step by the chain is MuJoCo's: two states stepped side by side, one by mj_step2 +
// mj_step1, the other by SerialChainKinematics::step2 + step1, under a joint PD, joint springs, a
// force on the tool and, in the second half, a joint driven through its limit (the constraint
// solver active); the whole state is the same, bit for bit, every step
TEST(PandaModel, ChainPhysicsStepIsMujocosBitForBit) {
  const auto m = compile(panda_mjcf({}, 0.0005, PandaArm::damping()), "grindforce-test-chain-step");
  ASSERT_NE(m, nullptr);
  const SerialChainKinematics chain(m.get(), mj_name2id(m.get(), mjOBJ_SITE, "tcp"));
  const DataPtr ours = make_data(m.get()), theirs = make_data(m.get());
  const int tool = mj_name2id(m.get(), mjOBJ_BODY, "tool");
  const PandaVector q0 = PandaArm::rest_posture();
  const PandaVector kp = PandaArm::stiffness();
  const PandaLimits lim = panda_limits();
  // joint springs too (the arm has none): the passive forces' every term
  for (int j = 0; j < kPandaJoints; ++j) {
    m->jnt_stiffness[j] = 0.5 + 0.25 * j;
    m->qpos_spring[j] = q0[static_cast<std::size_t>(j)] + 0.1;
  }
  for (mjData* d : {ours.get(), theirs.get()}) {
    for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q0[static_cast<std::size_t>(j)];
    mj_forward(m.get(), d);
  }
  int constrained = 0;
  std::set<std::string> differing;
  for (int k = 0; k < 4000; ++k) {
    // the targets: a slow sweep, in the second half joint 4 driven 0.3 rad past its upper limit
    PandaVector target = q0;
    for (std::size_t j = 0; j < kPandaJoints; ++j) target[j] += 0.2 * std::sin(0.003 * k + static_cast<double>(j));
    if (k >= 2000) target[3] = lim.q_max[3] + 0.3;
    for (mjData* d : {ours.get(), theirs.get()}) {
      for (int j = 0; j < kPandaJoints; ++j) {
        const auto u = static_cast<std::size_t>(j);
        d->qfrc_applied[j] = d->qfrc_bias[j] + kp[u] * (target[u] - d->qpos[j]);
      }
      // a force and a torque on the tool, each axis varying
      for (int a = 0; a < 3; ++a) {
        d->xfrc_applied[6 * tool + a] = (a == 2 ? 5.0 : 0.5) + 2.0 * std::sin(0.01 * k + a);
        d->xfrc_applied[6 * tool + 3 + a] = 0.1 * std::cos(0.02 * k + a);
      }
    }
    if (k % 2 == 0) m->opt.disableflags |= mjDSBL_SENSOR;
    mj_step2(m.get(), theirs.get());
    chain.step2(m.get(), ours.get());
    m->opt.disableflags &= ~mjDSBL_SENSOR;
    mj_step1(m.get(), theirs.get());
    chain.step1(m.get(), ours.get());
    // every array and count of the two states; each one that differs, with the first step it does
    for (const std::string& name : state_differences(m.get(), ours.get(), theirs.get()))
      if (differing.insert(name).second) ADD_FAILURE() << name << " first differs at step " << k;
    if (ours->nefc > 0) ++constrained;
  }
  EXPECT_TRUE(differing.empty()) << differing.size() << " of the state's arrays and counts differ";
  EXPECT_GT(constrained, 100) << "the joint limit was never active: the constraint path went untested";
}

// the checks and the constraints of a step by the chain are MuJoCo's where they decide: a joint a
// few ulps either side of its limit (margin 0 and 0.01 rad), and a position or a velocity that is
// NaN or beyond mjMAXVAL (MuJoCo's warning and reset); the whole state after mj_step1 against
// SerialChainKinematics::step1 from the same state, then after a step2 and a step1 more
TEST(PandaModel, ChainChecksAndLimitsAreMujocosAtTheirEdges) {
  const auto m = compile(panda_mjcf({}, 0.0005, PandaArm::damping()), "grindforce-test-chain-edges");
  ASSERT_NE(m, nullptr);
  const SerialChainKinematics chain(m.get(), mj_name2id(m.get(), mjOBJ_SITE, "tcp"));
  const DataPtr ours = make_data(m.get()), theirs = make_data(m.get());
  const PandaVector q0 = PandaArm::rest_posture();
  int cases = 0, constrained = 0, reset = 0;
  std::vector<std::string> failures;
  const auto run = [&](const std::string& what, int joint, double q, double qd) {
    // the same start for both, then one step1, a step2 and a step1 each
    for (mjData* d : {ours.get(), theirs.get()}) {
      mj_resetData(m.get(), d);
      for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q0[static_cast<std::size_t>(j)];
      d->qpos[joint] = q;
      d->qvel[joint] = qd;
    }
    mj_step1(m.get(), theirs.get());
    chain.step1(m.get(), ours.get());
    const auto after_step1 = state_differences(m.get(), ours.get(), theirs.get());
    if (theirs->nefc > 0) ++constrained;
    if (theirs->warning[mjWARN_BADQPOS].number + theirs->warning[mjWARN_BADQVEL].number > 0) ++reset;
    mj_step2(m.get(), theirs.get());
    chain.step2(m.get(), ours.get());
    mj_step1(m.get(), theirs.get());
    chain.step1(m.get(), ours.get());
    const auto after_step = state_differences(m.get(), ours.get(), theirs.get());
    for (const auto& name : after_step1) failures.push_back(what + ": " + name + " after step1");
    for (const auto& name : after_step) failures.push_back(what + ": " + name + " after a step");
    ++cases;
  };
  for (const double margin : {0.0, 0.01}) {
    for (int j = 0; j < m->njnt; ++j) m->jnt_margin[j] = margin;
    for (int j = 0; j < kPandaJoints; ++j) {
      for (int side = 0; side < 2; ++side) {
        // the distance to the limit at 0 and a few ulps either side of the margin
        const double limit = m->jnt_range[2 * j + side];
        const double edge = side == 0 ? limit + margin : limit - margin;
        double q = edge;
        for (int k = 0; k < 3; ++k) q = std::nextafter(q, -1e9);
        for (int k = 0; k < 7; ++k, q = std::nextafter(q, 1e9))
          run("joint " + std::to_string(j) + " at its limit " + std::to_string(side) + ", margin " +
                  std::to_string(margin) + ", ulp " + std::to_string(k - 3),
              j, q, 0.0);
      }
    }
  }
  for (int j = 0; j < m->njnt; ++j) m->jnt_margin[j] = 0.0;
  // the bad values MuJoCo's checks reset (their warnings kept off the test's output)
  void (*const warn)(const char*) = mju_user_warning;
  mju_user_warning = [](const char*) {};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : {nan, 2e10, -2e10, std::numeric_limits<double>::infinity()}) {
    run("position " + std::to_string(bad), 2, bad, 0.0);
    run("velocity " + std::to_string(bad), 2, q0[2], bad);
  }
  mju_user_warning = warn;
  for (const std::string& f : failures) ADD_FAILURE() << f;
  EXPECT_EQ(cases, 2 * kPandaJoints * 2 * 7 + 8);
  EXPECT_GT(constrained, 2 * kPandaJoints * 2) << "no limit was ever met: the constraint path went untested";
  EXPECT_EQ(reset, 8) << "MuJoCo did not reset every bad state";
}

// the arm given another controller runs as a new arm with that controller: the trace, the joints
// and the saturation count bit for bit (a saturating run first: its count is not carried over)
TEST(PandaScenario, AnotherControllerOnTheSameArmRunsAsANewOne) {
  const Scenario s = load_scenario("panda-6.1-flat", {{"duration", "1.0"}, {"metrics.steady_after", "0.5"}});
  ControllerSpec hard = *s.find_controller("dpavic");
  hard.params.kp *= 2000.0;
  hard.params.b *= 0.01;
  const ControllerSpec& tuned = *s.find_controller("dpavic_tuned");
  Trace fresh, reused;
  Simulation(s, tuned).run(fresh);
  Simulation sim(s, hard);
  sim.run(reused);
  const std::size_t hard_saturations = reused.saturations;
  EXPECT_GT(hard_saturations, 0U) << "the first set was to saturate the joints";
  sim.set_controller(tuned);
  sim.run(reused);
  EXPECT_TRUE(reused.f_contact == fresh.f_contact);
  EXPECT_TRUE(reused.f_measured == fresh.f_measured);
  ASSERT_EQ(reused.arm.size(), fresh.arm.size());
  EXPECT_EQ(std::memcmp(reused.arm.data(), fresh.arm.data(), sizeof(ArmSample) * fresh.arm.size()), 0);
  EXPECT_EQ(reused.saturations, fresh.saturations);
}

// the arm's trace.csv and joints.csv written beside the run are the files formatted after it; a
// trace with arm samples and no joints.csv to write is refused before the thread starts
TEST(PandaOutput, StreamedFilesAreTheFilesAfterTheRun) {
  const grindforce::test::TempDir dir("grindforce-panda-stream-");
  const Scenario s = load_scenario("panda-6.1-flat");
  Simulation sim(s, *s.find_controller("dpavic_tuned"));
  Trace streamed;
  sim.prepare(streamed);
  grindforce::io::OutputBatch batch;
  grindforce::io::StagedFile& trace_file = batch.open(dir.path() / "trace.csv");
  EXPECT_THROW(TraceCsvStream(streamed, trace_file, nullptr), std::invalid_argument);
  grindforce::io::StagedFile& joints_file = batch.open(dir.path() / "joints.csv");
  {
    TraceCsvStream stream(streamed, trace_file, &joints_file);
    sim.run(streamed, stream.progress());
    stream.finish();
  }
  batch.commit();
  std::string expected_csv, expected_joints;
  append_trace_csv(streamed, expected_csv);
  append_joints_csv(streamed, expected_joints);
  const std::string csv = grindforce::test::read_bytes(dir.path() / "trace.csv");
  const std::string joints = grindforce::test::read_bytes(dir.path() / "joints.csv");
  EXPECT_GT(joints.size(), 1000000U);
  EXPECT_TRUE(csv == expected_csv);
  EXPECT_TRUE(joints == expected_joints);
}

// a model that is not a serial chain of seven hinges to the site is refused, saying why
TEST(PandaModel, ChainKinematicsRefuseAnotherModel) {
  const auto m = compile(
      "<mujoco><worldbody><body name=\"a\"><joint type=\"hinge\"/><geom size=\"0.1\" mass=\"1\"/>"
      "<site name=\"s\"/></body></worldbody></mujoco>",
      "grindforce-test-chain-other");
  ASSERT_NE(m, nullptr);
  try {
    const SerialChainKinematics chain(m.get(), mj_name2id(m.get(), mjOBJ_SITE, "s"));
    FAIL() << "a one-body model was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 bodies, not 11"), std::string::npos) << e.what();
  }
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
    model_error = std::max(
        {model_error, (pose.wrench.force - expected.force).norm(), (pose.wrench.torque - expected.torque).norm()});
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

// the contact transition on the arm: the hand-tuned DPAVIC (kp 0.8, r 10, adapting from contact),
// or what `grindforce tune` found where that one misses, overshoots at most 2 % at contact and holds
// +-0.2 N after settling, disturbances included (tune's target on the arm)
TEST(PandaScenario, TunedDpavicWithTheTransitionMeetsTheSurfaceGently) {
  std::size_t scenarios = 0;
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    if (s.plant.model != PlantKind::panda) continue;
    ++scenarios;
    // the set `grindforce tune` found where the hand-tuned one misses, else the hand-tuned one
    const ControllerSpec* c = s.find_controller("dpavic_autotuned");
    if (c == nullptr) c = s.find_controller("dpavic_tuned");
    ASSERT_NE(c, nullptr) << name;
    EXPECT_TRUE(c->params.adapt_from_contact) << name;
    Simulation sim(s, *c);
    Trace trace;
    sim.run(trace);
    const auto steps = evaluate(s, trace);
    // the overshoot is the contact's: the peak before a stiffness disturbance starts
    std::printf("%s %s: overshoot %.2f %%, disturbance peak %.2f %%, max |error| %.3f N\n", name.c_str(), c->name.c_str(),
                steps[0].overshoot_pct, steps[0].disturbance_peak_pct, steps[0].max_abs_error);
    EXPECT_LE(steps[0].overshoot_pct, 2.0) << name;
    EXPECT_TRUE(steps[0].settled) << name;
    EXPECT_LT(steps[0].max_abs_error, 0.2) << name;
    EXPECT_EQ(trace.faults, 0u) << name;
  }
  EXPECT_EQ(scenarios, 7u);
}

// every controller of every built-in Panda scenario keeps the arm inside its limits
TEST(PandaScenario, EveryControllerStaysWithinTheJointLimits) {
  std::size_t scenarios = 0;
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    if (s.plant.model != PlantKind::panda) continue;
    ++scenarios;
    for (const auto& c : s.controllers) {
      SCOPED_TRACE(std::string(name) + " " + c.name);
      Simulation sim(s, c);
      Trace trace;
      sim.run(trace);
      expect_within_limits(trace);
    }
  }
  EXPECT_EQ(scenarios, 7u);
}

// the plant fed the offline run's commands gives the run's contact force, sample for sample; step_pose
// with command_pose is step_axis; holding the last command gives the run's final contact
TEST(PandaPlant, StepAxisGivesTheContactTheRunSees) {
  const Scenario s = load_scenario("panda-6.1-flat", {{"duration", "3.0"}, {"metrics.steady_after", "2.0"}});
  Simulation sim(s, *s.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  PandaPlant axis(s), pose(s);
  PandaPlantSample a, b;
  double worst = 0.0, worst_pose = 0.0;
  for (std::size_t k = 0; k + 1 < trace.size(); ++k) {
    axis.step_axis(trace.x_command[k], a);
    Eigen::Vector3d p;
    Eigen::Quaterniond R;
    pose.command_pose(pose.time(), trace.x_command[k], p, R);
    pose.step_pose(p, R, b);
    worst = std::max(worst, std::abs(a.f_contact - trace.f_contact[k + 1]));
    worst_pose = std::max({worst_pose, std::abs(a.f_contact - b.f_contact), (a.wrench.force - b.wrench.force).norm()});
  }
  EXPECT_EQ(worst, 0.0);
  EXPECT_EQ(worst_pose, 0.0);
  EXPECT_NEAR(axis.time(), 2.999, 1e-12);
  // from rest, the run's last command held for 2 s: the same 5 N on the flat plate, spring law
  axis.reset();
  const double x_hold = trace.x_command.back();
  for (int k = 0; k < 2000; ++k) axis.step_axis(-s.plant.gap + (x_hold + s.plant.gap) * std::min(1.0, k / 500.0), a);
  std::printf("held x_command %.6f m: f_contact %.4f N (the run ended at %.4f N), x_measured %.6f m\n", x_hold,
              a.f_contact, trace.f_contact.back(), a.x_measured);
  EXPECT_NEAR(a.f_contact, trace.f_contact.back(), 0.05);
  EXPECT_NEAR(a.f_contact, 300.0 * a.x_measured, 0.05);
  EXPECT_NEAR(a.x_measured, x_hold, 1e-3);
}

// the calibration on the plant's arm recovers Table 1's tool and Table 2's drift within the gravity
// compensation's bounds: G 0.05 N, centre of mass 1 mm and tilt 0.2 deg on 20 seeds; the force bias's 0.03 N is
// about 2 sigma of what 10 poses with 0.05 N noise reach (0.05 / sqrt(10) per axis), so, as the gravity
// compensation states, it must hold on the scenarios' seed (1) and on at least 70 % of the seeds (16 of 20
// here; seeds 4, 7, 10 and 19 miss by up to 0.017 N). Then the plant is at rest again.
TEST(PandaPlant, CalibrationRecoversTheToolAndTheDrift) {
  const Scenario s = load_scenario("panda-6.1-flat");
  PandaPlant plant(s);
  const GravityParams& truth = plant.truth();
  PandaPlantSample out;
  for (int k = 0; k < 10; ++k) plant.step_axis(0.0, out);
  int bias_held = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GravityIdentification id = plant.calibrate(seed);
    const GravityParams& p = id.params;
    const double tilt = std::max(std::abs(p.tilt_x), std::abs(p.tilt_y)) * 180.0 / 3.14159265358979323846;
    const double bias = (p.force_bias - truth.force_bias).cwiseAbs().maxCoeff();
    std::printf(
        "calibration seed %d: G %.4f N (true %.4f), CoM off by %.3f mm, tilt %.3f deg, force bias off by %.4f N\n",
        static_cast<int>(seed), p.weight, truth.weight, (p.com - truth.com).norm() * 1e3, tilt, bias);
    EXPECT_NEAR(p.weight, truth.weight, 0.05) << seed;
    EXPECT_LT((p.com - truth.com).norm(), 1e-3) << seed;
    EXPECT_LT(tilt, 0.2) << seed;
    if (seed == 1) {
      EXPECT_LT(bias, 0.03);
    }
    bias_held += bias < 0.03 ? 1 : 0;
  }
  EXPECT_GE(bias_held, 14);
  EXPECT_EQ(plant.time(), 0.0);
  const PandaPlant fresh(s);
  EXPECT_EQ(plant.rest_sample().tcp_position, fresh.rest_sample().tcp_position);
  EXPECT_EQ(plant.rest_sample().wrench.force, fresh.rest_sample().wrench.force);
}

// pressed into the thin-walled plate and held, the wall deflects by F / k_w and the contact spring
// carries the rest of the penetration: F = k_e (x - w), statically F = k_e k_w / (k_e + k_w) x
TEST(PandaPlant, ThinWallDeflectsByTheForceOverItsStiffness) {
  const Scenario s = load_scenario("panda-6.4-grinding");
  const ThinWallParams& wall = s.plant.environment.thin_wall;
  ASSERT_TRUE(wall.enabled);
  PandaPlant plant(s);
  PandaPlantSample out;
  for (int k = 0; k < 3000; ++k) plant.step_axis(-s.plant.gap + 0.022 * std::min(1.0, k / 1000.0), out);
  const double w = plant.thin_wall().deflection();
  const double ke = s.plant.environment.stiffness;
  std::printf("thin wall held: f %.4f N, x %.6f m, deflection %.6f m (F/k_w %.6f m)\n", out.f_contact, out.x_measured, w,
              out.f_contact / wall.stiffness);
  EXPECT_GT(out.f_contact, 3.0);
  EXPECT_NEAR(w, out.f_contact / wall.stiffness, 0.005 * out.f_contact / wall.stiffness);
  EXPECT_NEAR(out.f_contact, ke * (out.x_measured - w), 0.01);
  EXPECT_NEAR(out.f_contact, ke * wall.stiffness / (ke + wall.stiffness) * out.x_measured, 0.02);
}

// the patch's stiffness (force over penetration) is met where the tool reaches the patch's start,
// within a sample's travel, at two feed speeds (so at two different times)
TEST(PandaPlant, PatchIsMetAtItsPlaceNotAtATime) {
  std::vector<double> times;
  for (const char* feed : {"0.03", "0.015"}) {
    const Scenario s = load_scenario("panda-5-patch", {{"plant.environment.patch.edge", "0"},
                                                       {"plant.environment.patch.start", "0.03"},
                                                       {"plant.environment.surface.feed_speed", feed}});
    const double v = s.plant.environment.surface.feed_speed;
    PandaPlant plant(s);
    PandaPlantSample out;
    double s_before = 0.0, s_at = -1.0;
    for (int k = 0; k < 4000 && s_at < 0.0; ++k) {
      plant.step_axis(-s.plant.gap + 0.0045 * std::min(1.0, k / 500.0), out);
      const bool on = out.x_measured > 1e-3 && out.f_contact / out.x_measured > 2500.0;
      if (on) s_at = plant.path_position(), times.push_back(plant.time());
      else
        s_before = plant.path_position();
    }
    std::printf("feed %s m/s: patch met at s = %.6f m (previous sample %.6f m), t = %.3f s\n", feed, s_at, s_before,
                times.empty() ? -1.0 : times.back());
    ASSERT_GT(s_at, 0.0) << feed;
    EXPECT_GE(s_at, 0.03) << feed;
    EXPECT_LT(s_before, 0.03) << feed;
    EXPECT_LT(s_at - 0.03, 2.0 * v * s.sample_time) << feed;
  }
  ASSERT_EQ(times.size(), 2u);
  EXPECT_NEAR(times[1] / times[0], 2.0, 0.05);
}

// the same scenario and seed give bit-identical runs
TEST(PandaScenario, RunsAreDeterministic) {
  const Scenario s = load_scenario("panda-6.2-slope", {{"duration", "1.0"}, {"metrics.steady_after", "0.5"}});
  Trace a, b;
  Simulation(s, s.controllers.back()).run(a);
  Simulation(s, s.controllers.back()).run(b);
  EXPECT_EQ(a.f_contact, b.f_contact);
  EXPECT_EQ(a.f_measured, b.f_measured);
}

// a step's first physics step reads the contact observe() computed at the same state: after a
// calibration (the arm moved through its poses, then reset) the plant steps bit for bit as one that
// never calibrated, so the contact kept is the restored rest's, not the last pose's
TEST(PandaPlant, StaleContactAfterCalibrationIsNotReused) {
  const Scenario s = load_scenario("panda-6.1-flat", {{"duration", "0.5"}, {"metrics.steady_after", "0.4"}});
  PandaPlant calibrated(s), fresh(s);
  (void)calibrated.calibrate(1);
  PandaPlantSample a = calibrated.rest_sample(), b = fresh.rest_sample();
  EXPECT_EQ(a.f_contact, b.f_contact);
  EXPECT_EQ(a.wrench.force, b.wrench.force);
  for (int k = 0; k < 300; ++k) {
    // pressing 10 mm into the plate (about 3 N) after 0.1 s, so the contact force and the friction act
    const double x_command = k < 100 ? -s.plant.gap : 0.01;
    calibrated.step_axis(x_command, a);
    fresh.step_axis(x_command, b);
    ASSERT_EQ(a.f_contact, b.f_contact) << "sample " << k;
    ASSERT_EQ(a.wrench.force, b.wrench.force) << "sample " << k;
    ASSERT_EQ(a.wrench.torque, b.wrench.torque) << "sample " << k;
    ASSERT_EQ(a.tcp_position, b.tcp_position) << "sample " << k;
  }
  EXPECT_GT(a.f_contact, 1.0);
  // and a reset plant repeats its own steps exactly
  calibrated.reset();
  for (int k = 0; k < 300; ++k) calibrated.step_axis(k < 100 ? -s.plant.gap : 0.01, a);
  EXPECT_EQ(a.f_contact, b.f_contact);
  EXPECT_EQ(a.wrench.force, b.wrench.force);
}

// the huge-page hint keeps a buffer's contents (it asks for larger pages, it never discards any):
// a 5 MB string written, advised from an unaligned start, then appended to, reads back whole
TEST(PandaOutput, HugePageHintKeepsTheBufferContents) {
  std::string text;
  text.reserve(5u << 20);
  for (std::size_t i = 0; text.size() + 16 < text.capacity(); ++i) text.append(std::to_string(i % 997)).push_back(',');
  const std::string copy = text;
  advise_huge_pages(text.data() + 3, text.size() - 3);
  advise_huge_pages(text.data(), 100);
  advise_huge_pages(nullptr, 0);
  EXPECT_EQ(text, copy);
  text.append("end");
  EXPECT_EQ(text.compare(0, copy.size(), copy), 0);
  EXPECT_EQ(text.substr(copy.size()), "end");
}

}  // namespace
}  // namespace grindforce::sim
