#include "grindforce/sim/panda_arm.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "grindforce/core/random.hpp"
#include "grindforce/sim/simulation.hpp"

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

// ---------------------------------------------------------------------------------------------
// the arm in MuJoCo

struct PandaArm::Impl {
  mjModel* m{nullptr};
  mjData* d{nullptr};
  mjData* ik{nullptr};  // the joint targets' kinematics, for the differential IK
  int tcp{-1};
  int ft{-1};
  int tool{-1};
  int flange{-1};
  int force_adr{0};
  int torque_adr{0};
  PandaVector tau{};
  PandaLimits limits{panda_limits()};
};

PandaVector PandaArm::stiffness() { return {4000.0, 4000.0, 4000.0, 4000.0, 1000.0, 1000.0, 400.0}; }
PandaVector PandaArm::damping() { return {120.0, 120.0, 100.0, 100.0, 20.0, 15.0, 6.0}; }
PandaVector PandaArm::rest_posture() {
  return {0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483};
}

PandaArm::PandaArm(double timestep, const PandaToolParams& tool) : impl_(std::make_unique<Impl>()) {
  // the project's MJCF, loaded from memory through a virtual file system
  const std::string xml = panda_mjcf(tool, timestep, damping());
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "panda.xml", static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot create the in-memory model file");
  const int file = mj_findFileVFS(vfs.get(), "panda.xml");
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());
  char error[1000] = "";
  impl_->m = mj_loadXML("panda.xml", vfs.get(), error, static_cast<int>(sizeof error));
  mj_deleteVFS(vfs.get());
  if (impl_->m == nullptr) throw std::runtime_error(std::string("MuJoCo: the Panda model does not load: ") + error);
  impl_->d = mj_makeData(impl_->m);
  impl_->ik = mj_makeData(impl_->m);
  // the names the model defines
  Impl& s = *impl_;
  s.tcp = mj_name2id(s.m, mjOBJ_SITE, "tcp");
  s.ft = mj_name2id(s.m, mjOBJ_SITE, "ft_site");
  s.tool = mj_name2id(s.m, mjOBJ_BODY, "tool");
  s.flange = mj_name2id(s.m, mjOBJ_BODY, "flange");
  s.force_adr = s.m->sensor_adr[mj_name2id(s.m, mjOBJ_SENSOR, "ft_force")];
  s.torque_adr = s.m->sensor_adr[mj_name2id(s.m, mjOBJ_SENSOR, "ft_torque")];
  set_configuration(rest_posture());
}

PandaArm::~PandaArm() {
  mj_deleteData(impl_->ik);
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

void PandaArm::ik_step(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, double dt) noexcept {
  Impl& s = *impl_;
  // the targets' kinematics and the TCP Jacobian there
  for (int j = 0; j < kPandaJoints; ++j) s.ik->qpos[j] = q_ref_[static_cast<std::size_t>(j)];
  mj_kinematics(s.m, s.ik);
  mj_comPos(s.m, s.ik);
  const Eigen::Isometry3d T = pose_of(s.ik->site_xpos + 3 * s.tcp, s.ik->site_xmat + 9 * s.tcp);
  Eigen::Matrix<double, 3, kPandaJoints, Eigen::RowMajor> jacp, jacr;
  mj_jacSite(s.m, s.ik, jacp.data(), jacr.data(), s.tcp);
  Eigen::Matrix<double, 6, kPandaJoints> J;
  J.topRows<3>() = jacp;
  J.bottomRows<3>() = jacr;
  // the pose error: position, then orientation as a rotation vector in the base frame
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = p - T.translation();
  const Eigen::AngleAxisd aa(R * T.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  // damped least squares
  constexpr double lambda = 0.02;
  const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, kPandaJoints, 6> Jpinv = J.transpose() * A.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  Eigen::Matrix<double, kPandaJoints, 1> dq = Jpinv * e;
  // the null space: towards the rest posture, away from the joint limits
  constexpr double k_posture = 0.5;  // [1/s]
  constexpr double k_limit = 2.0;    // [rad/s] at the limit
  constexpr double margin = 0.3;     // [rad]
  const PandaVector rest = rest_posture();
  Eigen::Matrix<double, kPandaJoints, 1> z;
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    z(i) = k_posture * (rest[j] - q_ref_[j]);
    const double lo = s.limits.q_min[j] + margin - q_ref_[j];
    const double hi = q_ref_[j] - (s.limits.q_max[j] - margin);
    if (lo > 0.0) z(i) += k_limit * lo / margin;
    if (hi > 0.0) z(i) -= k_limit * hi / margin;
  }
  const Eigen::Matrix<double, kPandaJoints, kPandaJoints> N =
      Eigen::Matrix<double, kPandaJoints, kPandaJoints>::Identity() - Jpinv * J;
  dq += N * z * dt;
  // the new targets, within the velocity and position limits
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double step_max = 0.9 * s.limits.qd_max[j] * dt;
    const double step = std::clamp(dq(i), -step_max, step_max);
    const double q = std::clamp(q_ref_[j] + step, s.limits.q_min[j] + 0.01, s.limits.q_max[j] - 0.01);
    qd_ref_[j] = (q - q_ref_[j]) / dt;
    q_ref_[j] = q;
  }
}

double PandaArm::solve_ik(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, int iterations) noexcept {
  // iterate the differential IK on the targets, then put the arm there at rest
  for (int i = 0; i < iterations; ++i) ik_step(p, R, 0.01);
  set_configuration(q_ref_);
  return (tcp_pose().translation() - p).norm();
}

double PandaArm::physics_step(const Workpiece& workpiece, double ke, double ce, double mu) noexcept {
  Impl& s = *impl_;
  // positions, velocities and bias forces of the current state
  mj_step1(s.m, s.d);
  // the penalty contact at the disc centre, along the surface normal, plus the grinding friction
  const Eigen::Vector3d p(s.d->site_xpos + 3 * s.tcp);
  Eigen::Vector3d n;
  const double dist = workpiece.distance(p, n);
  mjtNum vel[6];
  mj_objectVelocity(s.m, s.d, mjOBJ_SITE, s.tcp, vel, 0);
  const Eigen::Vector3d v(vel[3], vel[4], vel[5]);
  double fn = 0.0;
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  if (dist < 0.0) {
    fn = std::max(0.0, ke * -dist - ce * n.dot(v));
    const Eigen::Vector3d vt = v - n.dot(v) * n;
    constexpr double v_eps = 1e-3;  // [m/s] regularises the friction's direction at rest
    F = fn * n - mu * fn * vt / std::sqrt(vt.squaredNorm() + v_eps * v_eps);
  }
  const Eigen::Vector3d contact_point = p - dist * n;
  const Eigen::Vector3d com(s.d->xipos + 3 * s.tool);
  const Eigen::Vector3d M = (contact_point - com).cross(F);
  mjtNum* xfrc = s.d->xfrc_applied + 6 * s.tool;
  for (int i = 0; i < 3; ++i) xfrc[i] = F(i), xfrc[3 + i] = M(i);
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
  mj_step2(s.m, s.d);
  return fn;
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

// ---------------------------------------------------------------------------------------------
// one scenario's run on the arm

PandaRun::PandaRun(const Scenario& scenario, const ImpedanceParams& params) : scenario_(scenario), params_(params) {
  const PlantParams& plant = scenario.plant;
  params_.ts = scenario.sample_time;
  controller_.configure(params_);
  sensor_.configure(scenario.sensor, scenario.sample_time);
  arm_ = std::make_unique<PandaArm>(scenario.sample_time / plant.panda.physics_substeps);
  // the workpiece from the surface profile
  const SurfaceParams& surf = plant.environment.surface;
  if (surf.profile == SurfaceProfile::sinusoid)
    throw std::invalid_argument("plant.environment.surface.profile: 'sinusoid' is not available with plant.model: panda");
  if (surf.profile == SurfaceProfile::arc && !surf.convex)
    throw std::invalid_argument("plant.environment.surface.convex: only a convex cylinder is available with plant.model: panda");
  workpiece_.profile = surf.profile;
  workpiece_.start = Eigen::Vector3d(plant.panda.path_start[0], plant.panda.path_start[1], plant.panda.path_start[2]);
  workpiece_.angle = surf.profile == SurfaceProfile::slope ? surf.angle_deg * 3.14159265358979323846 / 180.0 : 0.0;
  workpiece_.radius = surf.radius;
  workpiece_.center = surf.center;
  workpiece_.heading = plant.panda.feed_heading_deg * 3.14159265358979323846 / 180.0;
  // the start pose: the disc `gap` above the path's start, tool axis along the inward normal
  const Eigen::Vector3d n0 = workpiece_.normal(0.0);
  const Eigen::Matrix3d down = arm_->tcp_pose().linear();
  R_start_ = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(down.col(2)), -n0).toRotationMatrix() * down;
  const double ik_error = arm_->solve_ik(workpiece_.point(0.0) + plant.gap * n0, R_start_, 2000);
  if (ik_error > 1e-4)
    throw std::invalid_argument("plant.panda.path_start: the arm cannot reach the path's start (" +
                                std::to_string(ik_error) + " m off)");
  q_start_ = arm_->targets();
  // the true tool and drift: the model's weight, Table 1's centre of mass, Table 2's drift, level base
  const SensorGravityParams& g = scenario.sensor.gravity;
  const PandaToolParams tool;
  truth_ = g.truth;
  truth_.weight = tool.weight;
  truth_.com = tool.com;
  truth_.tilt_x = 0.0;
  truth_.tilt_y = 0.0;
  // the calibration on the arm: static wrist poses around the start, noisy readings, identification
  if (g.enabled && g.compensation == GravityCorrection::identified) {
    RandomEngine rng(g.calibration_seed);
    NormalDistribution force_noise(0.0, g.calibration_force_noise), torque_noise(0.0, g.calibration_torque_noise);
    const PandaLimits lim = panda_limits();
    const std::array<double, kPandaJoints> spread{0.0, 0.0, 0.0, 0.4, 1.2, 0.9, 1.5};
    std::vector<GravityPose> poses;
    for (int i = 0; i < g.calibration_poses; ++i) {
      PandaVector q = q_start_;
      for (std::size_t j = 0; j < kPandaJoints; ++j)
        q[j] = std::clamp(q[j] + spread[j] * (2.0 * uniform_open01(rng) - 1.0), lim.q_min[j] + 0.05, lim.q_max[j] - 0.05);
      arm_->set_configuration(q);
      GravityPose pose;
      pose.orientation = arm_->sensor_orientation();
      pose.wrench = arm_->sensor_wrench();
      for (int a = 0; a < 3; ++a) {
        pose.wrench.force(a) += truth_.force_bias(a) + force_noise(rng);
        pose.wrench.torque(a) += truth_.torque_bias(a) + torque_noise(rng);
      }
      poses.push_back(pose);
    }
    calibration_ = identify_gravity(poses);
    compensator_.configure(calibration_->params);
    arm_->set_configuration(q_start_);
  }
}

PandaRun::~PandaRun() = default;

void PandaRun::run(Trace& trace) {
  const Scenario& s = scenario_;
  const std::size_t n = s.samples();
  if (trace.size() != n) trace.resize(n);
  if (trace.arm.size() != n) trace.arm.resize(n);
  trace.faults = 0;
  const bool weight = s.sensor.gravity.enabled;
  const GravityCorrection correction = s.sensor.gravity.compensation;
  const EnvironmentParams& env = s.plant.environment;
  const double mu = s.plant.panda.friction_ratio;
  const int substeps = s.plant.panda.physics_substeps;
  const double gap = s.plant.gap;

  // start at rest at the start pose, the sensor settled on the weight and drift
  arm_->set_configuration(q_start_);
  Wrench drift{truth_.force_bias, truth_.torque_bias};
  const double f0 = weight ? -(arm_->sensor_wrench().force.z() + drift.force.z()) : 0.0;
  tare_ = f0;
  sensor_.reset(s.seed, f0);
  controller_.reset(0.0);
  const Eigen::Vector3d n0 = workpiece_.normal(0.0);
  double f_last = 0.0;

  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * s.sample_time;
    const double path = env.surface.feed_speed * t;
    // 1-2. the sensor's reading (the last physics step's), weight and drift corrected
    Wrench raw = arm_->sensor_wrench();
    raw.force += drift.force;
    raw.torque += drift.torque;
    double f_measured = sensor_.measure(weight ? -raw.force.z() : f_last);
    Status corrected = Status::ok;
    if (weight && correction == GravityCorrection::tare) f_measured -= tare_;
    if (weight && correction == GravityCorrection::identified) {
      raw.force.z() = -f_measured;
      Wrench contact;
      corrected = compensator_.compensate(arm_->sensor_orientation(), raw, contact);
      if (corrected == Status::ok) f_measured = -contact.force.z();
    }
    // 3. the control step, then the Cartesian command along the surface normal
    const double f_desired = s.force.at(t);
    if ((controller_.step(f_desired, f_measured) != Status::ok) | (corrected != Status::ok)) ++trace.faults;
    const ImpedanceState& c = controller_.state();
    const Eigen::Vector3d normal = workpiece_.normal(path);
    const Eigen::Vector3d x_r = workpiece_.point(path) + gap * normal;
    const Eigen::Vector3d x_c = x_r - c.dx * normal;
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(n0, normal).toRotationMatrix() * R_start_;
    // 4. the robot: differential IK to joint targets, then the joint loop at the physics rate
    arm_->ik_step(x_c, R, s.sample_time);
    double f_contact = 0.0;
    for (int j = 0; j < substeps; ++j) {
      f_last = arm_->physics_step(workpiece_, env.stiffness_at(t), env.damping, mu);
      if (j == 0) f_contact = f_last;
    }
    // record the sample (positions along the pressing axis, as the 1-D plant's)
    trace.t[k] = t;
    trace.f_desired[k] = f_desired;
    trace.f_reference[k] = c.f_reference;
    trace.f_measured[k] = f_measured;
    trace.f_contact[k] = f_contact;
    trace.x_reference[k] = -gap;
    trace.x_command[k] = -gap + c.dx;
    trace.dx[k] = c.dx;
    trace.gamma[k] = c.gamma;
    trace.delta_b[k] = c.delta_b;
    arm_->sample(trace.arm[k]);
  }
  trace.saturations = arm_->saturations();
}

}  // namespace grindforce::sim
