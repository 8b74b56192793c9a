#include "grindforce/sim/panda_arm.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <optional>
#include <stdexcept>

#include "grindforce/sim/chain_kinematics.hpp"
#include "grindforce/sim/huge_pages.hpp"
#include "grindforce/sim/ldlt_inverse.hpp"
#include "grindforce/sim/panda_compiled_model.hpp"

namespace grindforce::sim {

bool panda_available() noexcept { return true; }

// ---------------------------------------------------------------------------------------------
// the workpiece

namespace {

// a vector of the workpiece's frame (x along the feed, z up) in the base frame
Eigen::Vector3d to_base(double heading, const Eigen::Vector3d& v) noexcept {
  return Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) * v;
}

}  // namespace

Eigen::Vector3d Workpiece::point(double s) const noexcept {
  // a plate and a slope: a straight path along the feed, descending by the slope angle
  if (profile != SurfaceProfile::arc)
    return start + to_base(heading, Eigen::Vector3d(std::cos(angle) * s, 0.0, -std::sin(angle) * s));
  // a cylinder across the feed whose apex is `center` along the path: the path is an arc of radius R
  const double phi0 = -center / radius;
  const double phi = (s - center) / radius;
  const Eigen::Vector3d local(std::sin(phi) - std::sin(phi0), 0.0, std::cos(phi) - std::cos(phi0));
  return start + to_base(heading, radius * local);
}

Eigen::Vector3d Workpiece::normal(double s) const noexcept {
  if (profile != SurfaceProfile::arc) return to_base(heading, Eigen::Vector3d(std::sin(angle), 0.0, std::cos(angle)));
  const double phi = (s - center) / radius;
  return to_base(heading, Eigen::Vector3d(std::sin(phi), 0.0, std::cos(phi)));
}

double Workpiece::distance(const Eigen::Vector3d& p, Eigen::Vector3d& n) const noexcept {
  // a plane through the start
  if (profile != SurfaceProfile::arc) {
    n = normal(0.0);
    return n.dot(p - start);
  }
  // the cylinder: radial distance from its axis
  const Eigen::Vector3d c = point(center) - radius * normal(center);
  const Eigen::Vector3d axis = to_base(heading, Eigen::Vector3d::UnitY());
  Eigen::Vector3d r = p - c;
  r -= axis.dot(r) * axis;
  const double rho = r.norm();
  n = rho > 0.0 ? Eigen::Vector3d(r / rho) : Eigen::Vector3d::UnitZ();
  return rho - radius;
}

double Workpiece::path_position(const Eigen::Vector3d& p) const noexcept {
  // a plate and a slope: the projection on the path's direction
  if (profile != SurfaceProfile::arc)
    return to_base(heading, Eigen::Vector3d(std::cos(angle), 0.0, -std::sin(angle))).dot(p - start);
  // the cylinder: the angle about its axis from the apex, in the workpiece's frame
  const Eigen::Vector3d c = point(center) - radius * normal(center);
  const Eigen::Vector3d r = to_base(-heading, p - c);
  return center + radius * std::atan2(r.x(), r.z());
}

// ---------------------------------------------------------------------------------------------
// the arm in MuJoCo

struct PandaArm::Impl {
  mjModel* m{nullptr};
  mjData* d{nullptr};
  std::optional<SerialChainKinematics> chain;  // the IK's kinematics and most of each physics step
  SiteKinematics targets_site;                 // the TCP's at the targets `targets_q`, from the last physics step
  PandaVector targets_q{};                     // the targets targets_site is of
  bool targets_known{false};                   // targets_site holds them
  int tcp{-1};
  int ft{-1};
  int tool{-1};
  int flange{-1};
  int force_adr{0};
  int torque_adr{0};
  PandaVector tau{};
  PandaLimits limits{panda_limits()};
  bool precompiled{false};  // the model came from compiled_panda_model()
};

PandaVector PandaArm::stiffness() { return {4000.0, 4000.0, 4000.0, 4000.0, 1000.0, 1000.0, 400.0}; }
PandaVector PandaArm::damping() { return panda_joint_damping(); }
PandaVector PandaArm::rest_posture() {
  return {0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483};
}

PandaArm::PandaArm(double timestep, const PandaToolParams& tool) : impl_(std::make_unique<Impl>()) {
  // the project's MJCF, or the model the build compiled from this very text with this MuJoCo
  // (panda_compiled_model.hpp), loaded from memory through a virtual file system: 2 MB of names
  // that mj_defaultVFS zeroes, so allocated uninitialised in whole huge pages (a page fault or two,
  // not 500)
  const std::string xml = panda_mjcf(tool, timestep, damping());
  const CompiledPandaModel& compiled = compiled_panda_model();
  const bool precompiled = xml == compiled.mjcf && mj_version() == compiled.mujoco_version;
  constexpr std::size_t huge_page = kHugePageBytes;
  constexpr std::size_t vfs_bytes = (sizeof(mjVFS) + huge_page - 1) / huge_page * huge_page;
  const std::unique_ptr<mjVFS, decltype(&std::free)> vfs(static_cast<mjVFS*>(std::aligned_alloc(huge_page, vfs_bytes)),
                                                         &std::free);
  if (vfs == nullptr) throw std::bad_alloc();
  advise_huge_pages(vfs.get(), vfs_bytes);
  mj_defaultVFS(vfs.get());
  const char* name = precompiled ? "panda.mjb" : "panda.xml";
  const std::size_t size = precompiled ? compiled.mjb.size() : xml.size();
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(size)) != 0)
    throw std::runtime_error("MuJoCo: cannot create the in-memory model file");
  void* data = vfs->filedata[mj_findFileVFS(vfs.get(), name)];
  char error[1000] = "";
  if (precompiled) {
    std::memcpy(data, compiled.mjb.data(), size);
    impl_->m = mj_loadModel(name, vfs.get());
    if (impl_->m == nullptr) std::snprintf(error, sizeof error, "the compiled model does not load");
  } else {
    std::memcpy(data, xml.data(), size);
    impl_->m = mj_loadXML(name, vfs.get(), error, static_cast<int>(sizeof error));
  }
  mj_deleteVFS(vfs.get());
  if (impl_->m == nullptr) throw std::runtime_error(std::string("MuJoCo: the Panda model does not load: ") + error);
  impl_->precompiled = precompiled;
  // the state in the capacities the MJCF sizes for this arm
  impl_->d = mj_makeData(impl_->m);
  // the names the model defines, and the chain to the TCP for the IK
  Impl& s = *impl_;
  s.tcp = mj_name2id(s.m, mjOBJ_SITE, "tcp");
  s.chain.emplace(s.m, s.tcp);
  s.ft = mj_name2id(s.m, mjOBJ_SITE, "ft_site");
  s.tool = mj_name2id(s.m, mjOBJ_BODY, "tool");
  s.flange = mj_name2id(s.m, mjOBJ_BODY, "flange");
  s.force_adr = s.m->sensor_adr[mj_name2id(s.m, mjOBJ_SENSOR, "ft_force")];
  s.torque_adr = s.m->sensor_adr[mj_name2id(s.m, mjOBJ_SENSOR, "ft_torque")];
  set_configuration(rest_posture());
}

bool PandaArm::precompiled() const noexcept { return impl_->precompiled; }

PandaArm::~PandaArm() {
  mj_deleteData(impl_->d);
  mj_deleteModel(impl_->m);
}

void PandaArm::set_configuration(const PandaVector& q) noexcept {
  Impl& s = *impl_;
  mj_resetData(s.m, s.d);
  for (int j = 0; j < kPandaJoints; ++j) s.d->qpos[j] = q[static_cast<std::size_t>(j)];
  q_ref_ = q;
  qd_ref_.fill(0.0);
  // held static: gravity compensation applied, so the sensor reads the weight alone
  mj_forward(s.m, s.d);
  for (int j = 0; j < kPandaJoints; ++j) s.d->qfrc_applied[j] = s.d->qfrc_bias[j];
  mj_forward(s.m, s.d);
  for (int j = 0; j < kPandaJoints; ++j) s.tau[static_cast<std::size_t>(j)] = s.d->qfrc_bias[j];
}

namespace {

// a MuJoCo position and row-major rotation matrix as a pose
Eigen::Isometry3d pose_of(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mat);
  return T;
}

}  // namespace

Eigen::Isometry3d PandaArm::flange_pose() const noexcept {
  const Impl& s = *impl_;
  return pose_of(s.d->xpos + 3 * s.flange, s.d->xmat + 9 * s.flange);
}

Eigen::Isometry3d PandaArm::tcp_pose() const noexcept {
  const Impl& s = *impl_;
  return pose_of(s.d->site_xpos + 3 * s.tcp, s.d->site_xmat + 9 * s.tcp);
}

Eigen::Quaterniond PandaArm::sensor_orientation() const noexcept {
  const Impl& s = *impl_;
  return Eigen::Quaterniond(pose_of(s.d->site_xpos + 3 * s.ft, s.d->site_xmat + 9 * s.ft).linear()).normalized();
}

PandaVector PandaArm::gravity_torques() noexcept {
  Impl& s = *impl_;
  // inverse dynamics at zero velocity and acceleration
  mju_zero(s.d->qvel, s.m->nv);
  mj_forward(s.m, s.d);
  mjtNum result[kPandaJoints];
  mj_rne(s.m, s.d, 0, result);
  PandaVector g{};
  for (int j = 0; j < kPandaJoints; ++j) g[static_cast<std::size_t>(j)] = result[j];
  return g;
}

Wrench PandaArm::sensor_wrench() const noexcept {
  // MuJoCo reports the flange's force on the tool; the sensor reads the tool's on the flange
  const mjtNum* f = impl_->d->sensordata + impl_->force_adr;
  const mjtNum* t = impl_->d->sensordata + impl_->torque_adr;
  Wrench w;
  w.force = -Eigen::Vector3d(f[0], f[1], f[2]);
  w.torque = -Eigen::Vector3d(t[0], t[1], t[2]);
  return w;
}

Wrench PandaArm::static_sensor_wrench() noexcept {
  PandaVector q{};
  for (int j = 0; j < kPandaJoints; ++j) q[static_cast<std::size_t>(j)] = impl_->d->qpos[j];
  set_configuration(q);
  return sensor_wrench();
}

namespace {

// one differential-IK step of the targets q_ref (and their rates qd_ref) towards (p, R) over dt,
// from `site`, the TCP's kinematics at q_ref (mj_kinematics, mj_comPos and mj_jacSite's numbers)
void dls_step(const SiteKinematics& site, const PandaLimits& limits, const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
              double dt, PandaVector& q_ref, PandaVector& qd_ref) noexcept {
  const Eigen::Isometry3d T = pose_of(site.position.data(), site.rotation.data());
  using Rows = Eigen::Matrix<double, 3, kPandaJoints, Eigen::RowMajor>;
  Eigen::Matrix<double, 6, kPandaJoints> J;
  J.topRows<3>() = Eigen::Map<const Rows>(site.jacp.data());
  J.bottomRows<3>() = Eigen::Map<const Rows>(site.jacr.data());
  // the pose error: position, then orientation as a rotation vector in the base frame
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = p - T.translation();
  const Eigen::AngleAxisd aa(R * T.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  // damped least squares
  constexpr double lambda = 0.02;
  const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, kPandaJoints, 6> Jpinv = J.transpose() * ldlt_inverse(Eigen::LDLT<Matrix6d>(A));
  Eigen::Matrix<double, kPandaJoints, 1> dq = Jpinv * e;
  // the null space: towards the rest posture, away from the joint limits
  constexpr double k_posture = 0.5;  // [1/s]
  constexpr double k_limit = 2.0;    // [rad/s] at the limit
  constexpr double margin = 0.3;     // [rad]
  const PandaVector rest = PandaArm::rest_posture();
  Eigen::Matrix<double, kPandaJoints, 1> z;
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    z(i) = k_posture * (rest[j] - q_ref[j]);
    const double lo = limits.q_min[j] + margin - q_ref[j];
    const double hi = q_ref[j] - (limits.q_max[j] - margin);
    if (lo > 0.0) z(i) += k_limit * lo / margin;
    if (hi > 0.0) z(i) -= k_limit * hi / margin;
  }
  const Eigen::Matrix<double, kPandaJoints, kPandaJoints> N =
      Eigen::Matrix<double, kPandaJoints, kPandaJoints>::Identity() - Jpinv * J;
  dq += N * z * dt;
  // the new targets, within the velocity and position limits
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double step_max = 0.9 * limits.qd_max[j] * dt;
    const double step = std::clamp(dq(i), -step_max, step_max);
    const double q = std::clamp(q_ref[j] + step, limits.q_min[j] + 0.01, limits.q_max[j] - 0.01);
    qd_ref[j] = (q - q_ref[j]) / dt;
    q_ref[j] = q;
  }
}

}  // namespace

void PandaArm::ik_step(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, double dt) noexcept {
  Impl& s = *impl_;
  // the targets' kinematics, kept from the last physics step when it evaluated these very targets
  SiteKinematics evaluated;
  const bool known = s.targets_known && std::memcmp(s.targets_q.data(), q_ref_.data(), sizeof q_ref_) == 0;
  if (!known) s.chain->evaluate(q_ref_, evaluated);
  dls_step(known ? s.targets_site : evaluated, s.limits, p, R, dt, q_ref_, qd_ref_);
}

PandaVector PandaArm::ik_targets(const PandaVector& q, const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                                 int iterations) const noexcept {
  // the DLS steps on a copy of the targets, their kinematics evaluated afresh each time
  const Impl& s = *impl_;
  PandaVector q_ref = q;
  PandaVector qd_ref{};
  SiteKinematics site;
  for (int i = 0; i < iterations; ++i) {
    s.chain->evaluate(q_ref, site);
    dls_step(site, s.limits, p, R, 0.01, q_ref, qd_ref);
  }
  return q_ref;
}

double PandaArm::solve_ik(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, int iterations) noexcept {
  // iterate the differential IK on the targets, then put the arm there at rest
  set_configuration(ik_targets(q_ref_, p, R, iterations));
  return (tcp_pose().translation() - p).norm();
}

void PandaArm::tcp_motion(Eigen::Vector3d& p, Eigen::Vector3d& v) const noexcept {
  const Impl& s = *impl_;
  p = Eigen::Vector3d(s.d->site_xpos + 3 * s.tcp);
  mjtNum vel[6];
  mj_objectVelocity(s.m, s.d, mjOBJ_SITE, s.tcp, vel, 0);
  v = Eigen::Vector3d(vel[3], vel[4], vel[5]);
}

void PandaArm::physics_step(const Eigen::Vector3d& force, const Eigen::Vector3d& point, bool sense) noexcept {
  Impl& s = *impl_;
  // the external force on the tool, with its moment about the tool's centre of mass
  const Eigen::Vector3d com(s.d->xipos + 3 * s.tool);
  const Eigen::Vector3d M = (point - com).cross(force);
  mjtNum* xfrc = s.d->xfrc_applied + 6 * s.tool;
  for (int i = 0; i < 3; ++i) xfrc[i] = force(i), xfrc[3 + i] = M(i);
  // the joint PD (damping integrated implicitly as joint damping) with gravity compensation
  const PandaVector kp = stiffness();
  const PandaVector kd = damping();
  for (int j = 0; j < kPandaJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const double qd = s.d->qvel[j];
    const double pd = kp[u] * (q_ref_[u] - s.d->qpos[j]) + kd[u] * qd_ref_[u] + s.d->qfrc_bias[j];
    const double total = pd - kd[u] * qd;
    const double limited = std::clamp(total, -s.limits.tau_max[u], s.limits.tau_max[u]);
    if (limited != total) ++saturations_;
    s.d->qfrc_applied[j] = limited + kd[u] * qd;
    s.tau[u] = limited;
  }
  // integrate (the F/T sensor computed only when it is read), then the new state's positions,
  // velocities and bias forces; the sensors change no other state, so the physics is the same
  if (!sense) s.m->opt.disableflags |= mjDSBL_SENSOR;
  s.chain->step2(s.m, s.d);
  s.m->opt.disableflags &= ~mjDSBL_SENSOR;
  // the next step's positions and velocities; after the sample's last step also the targets' TCP
  // frame and Jacobian, which the next IK step reads
  s.targets_known = sense;
  if (sense) {
    s.targets_q = q_ref_;
    s.chain->step1(s.m, s.d, &q_ref_, &s.targets_site);
  } else {
    s.chain->step1(s.m, s.d);
  }
}

void PandaArm::sample(ArmSample& out) const noexcept {
  const Impl& s = *impl_;
  for (int j = 0; j < kPandaJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    out.q[u] = s.d->qpos[j];
    out.qd[u] = s.d->qvel[j];
    out.tau[u] = s.tau[u];
  }
  const Eigen::Isometry3d T = tcp_pose();
  const Eigen::Quaterniond q(T.linear());
  out.tool = {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

}  // namespace grindforce::sim
