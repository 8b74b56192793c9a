// the 10 s panda-6.1-flat DPAVIC run on the arm in MuJoCo (real time is 10 s per iteration), what
// building that run costs, and the MuJoCo calls such a run makes, alone
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "grindforce/sim/chain_kinematics.hpp"
#include "grindforce/sim/ldlt_inverse.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/simulation.hpp"

namespace {

using grindforce::sim::kPandaJoints;
using grindforce::sim::Matrix6d;
using grindforce::sim::PandaArm;
using grindforce::sim::PandaVector;
using grindforce::sim::Simulation;
using grindforce::sim::Trace;

// the project's model at 0.5 ms, compiled by MuJoCo through a file; nullptr (the benchmark
// skipped with MuJoCo's message) when it does not load
mjModel* load_panda(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() / "grindforce-bench-panda.xml";
  std::ofstream(path) << grindforce::sim::panda_mjcf({}, 0.0005, PandaArm::damping());
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, static_cast<int>(sizeof error));
  std::filesystem::remove(path);
  if (m == nullptr) state.SkipWithError(error);
  return m;
}

// one whole run, the arm built once (calibration and start pose are configuration)
void BM_PandaFlat10s(benchmark::State& state) {
  const auto scenario = grindforce::sim::load_scenario("panda-6.1-flat");
  Simulation sim(scenario, *scenario.find_controller("dpavic"));
  Trace trace;
  sim.run(trace);
  for (auto _ : state) {
    sim.run(trace);
    benchmark::DoNotOptimize(trace.f_contact.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(scenario.duration * static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PandaFlat10s)->Unit(benchmark::kMillisecond);

// the arm scenario read, its YAML parsed and every value checked (the first step of a `simulate`)
void BM_LoadPandaScenario(benchmark::State& state) {
  for (auto _ : state) {
    const auto scenario = grindforce::sim::load_scenario("panda-6.1-flat");
    benchmark::DoNotOptimize(&scenario);
  }
}
BENCHMARK(BM_LoadPandaScenario)->Unit(benchmark::kMicrosecond);

// what a run costs before its first sample: the model compiled, the start pose by IK and the
// calibration's poses (a `simulate` process does this once, `tune` and `study` once per run)
void BM_PandaFlatSetup(benchmark::State& state) {
  const auto scenario = grindforce::sim::load_scenario("panda-6.1-flat");
  const auto& controller = *scenario.find_controller("dpavic");
  for (auto _ : state) {
    Simulation sim(scenario, controller);
    benchmark::DoNotOptimize(&sim);
  }
}
BENCHMARK(BM_PandaFlatSetup)->Unit(benchmark::kMillisecond);

// the MuJoCo calls of a 10 s run and nothing else: per 1 ms sample two 0.5 ms physics steps (the
// F/T sensor on the second) with a joint PD on a slow ramp; the floor under BM_PandaFlat10s while
// the arm keeps MuJoCo's pipeline (the IK's kinematics are SerialChainKinematics, BM_TcpJacobianChain)
void BM_PandaMujocoCalls10s(benchmark::State& state) {
  mjModel* m = load_panda(state);
  if (m == nullptr) return;
  mjData* d = mj_makeData(m);
  const PandaVector q0 = PandaArm::rest_posture();
  const PandaVector kp = PandaArm::stiffness();
  for (auto _ : state) {
    // at rest in the ready pose, then 10^4 samples, the targets 1e-5 rad further each [rad]
    mj_resetData(m, d);
    for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q0[static_cast<std::size_t>(j)];
    mj_forward(m, d);
    for (int k = 0; k < 10000; ++k) {
      for (int step = 0; step < 2; ++step) {
        for (int j = 0; j < kPandaJoints; ++j) {
          const double target = q0[static_cast<std::size_t>(j)] + 1e-5 * k;
          d->qfrc_applied[j] = d->qfrc_bias[j] + kp[static_cast<std::size_t>(j)] * (target - d->qpos[j]);
        }
        if (step == 0) m->opt.disableflags |= mjDSBL_SENSOR;
        mj_step2(m, d);
        m->opt.disableflags &= ~mjDSBL_SENSOR;
        mj_step1(m, d);
      }
    }
    benchmark::DoNotOptimize(d->qpos);
  }
  state.counters["real_time_factor"] = benchmark::Counter(10.0 * static_cast<double>(state.iterations()),
                                                          benchmark::Counter::kIsRate);
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK(BM_PandaMujocoCalls10s)->Unit(benchmark::kMillisecond);

// the IK's kinematics at one configuration: the TCP's frame and Jacobian by MuJoCo's calls on an
// mjData (mj_kinematics, mj_comPos, mj_jacSite), and by SerialChainKinematics (the same numbers)
void BM_TcpJacobianMujoco(benchmark::State& state) {
  mjModel* m = load_panda(state);
  if (m == nullptr) return;
  mjData* d = mj_makeData(m);
  const int tcp = mj_name2id(m, mjOBJ_SITE, "tcp");
  const PandaVector q0 = PandaArm::rest_posture();
  mjtNum jacp[3 * kPandaJoints];
  mjtNum jacr[3 * kPandaJoints];
  double k = 0.0;
  for (auto _ : state) {
    // the targets 1e-9 rad further each call [rad]
    k += 1e-9;
    for (int j = 0; j < kPandaJoints; ++j) d->qpos[j] = q0[static_cast<std::size_t>(j)] + k;
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_jacSite(m, d, jacp, jacr, tcp);
    benchmark::DoNotOptimize(jacp);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK(BM_TcpJacobianMujoco);

void BM_TcpJacobianChain(benchmark::State& state) {
  mjModel* m = load_panda(state);
  if (m == nullptr) return;
  const grindforce::sim::SerialChainKinematics chain(m, mj_name2id(m, mjOBJ_SITE, "tcp"));
  const PandaVector q0 = PandaArm::rest_posture();
  grindforce::sim::SiteKinematics site;
  double k = 0.0;
  for (auto _ : state) {
    // the targets 1e-9 rad further each call [rad]
    k += 1e-9;
    PandaVector q = q0;
    for (double& qj : q) qj += k;
    chain.evaluate(q, site);
    benchmark::DoNotOptimize(site.jacp.data());
  }
  mj_deleteModel(m);
}
BENCHMARK(BM_TcpJacobianChain);

// the IK's A^-1 for 64 matrices J J^T + lambda^2 I (Jacobian-like entries) taken in turn: Eigen's
// LDLT and its solve against the identity, the same LDLT and ldlt_inverse's loops (the same doubles)
std::vector<Matrix6d> ik_matrices() {
  std::vector<Matrix6d> out;
  for (int n = 0; n < 64; ++n) {
    Eigen::Matrix<double, 6, 7> J;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 7; ++j) J(i, j) = std::sin(1.0 + i + 7.0 * j + 0.1 * n);
    out.push_back(J * J.transpose() + 0.0004 * Matrix6d::Identity());
  }
  return out;
}

// the LDLT of each matrix in turn and `inverse` of it
template <class Inverse>
void run_ik_inverse(benchmark::State& state, Inverse inverse) {
  const std::vector<Matrix6d> A = ik_matrices();
  std::size_t n = 0;
  for (auto _ : state) {
    const Eigen::LDLT<Matrix6d> ldlt(A[n++ % A.size()]);
    const Matrix6d result = inverse(ldlt);
    benchmark::DoNotOptimize(result.data());
  }
}

void BM_IkInverseEigen(benchmark::State& state) {
  run_ik_inverse(state, [](const Eigen::LDLT<Matrix6d>& ldlt) { return Matrix6d(ldlt.solve(Matrix6d::Identity())); });
}
BENCHMARK(BM_IkInverseEigen);

void BM_IkInverseLoops(benchmark::State& state) {
  run_ik_inverse(state, [](const Eigen::LDLT<Matrix6d>& ldlt) { return grindforce::sim::ldlt_inverse(ldlt); });
}
BENCHMARK(BM_IkInverseLoops);

void BM_IkLdltFactor(benchmark::State& state) {
  const std::vector<Matrix6d> A = ik_matrices();
  std::size_t n = 0;
  for (auto _ : state) {
    const Eigen::LDLT<Matrix6d> ldlt(A[n++ % A.size()]);
    benchmark::DoNotOptimize(ldlt.matrixLDLT().data());
  }
}
BENCHMARK(BM_IkLdltFactor);

}  // namespace
