#include "grindforce/sim/panda_plant.hpp"

#include <algorithm>
#include <array>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/sim/helper_thread.hpp"
#include "grindforce/sim/simulation.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::sim {

namespace {

// the torque noise of the F/T sensor per newton of force noise: a 10 mm lever [m]
constexpr double kTorqueNoiseLever = 0.01;
// the calibration's disc height above the path's start, beyond the gap [m], and its IK iterations
constexpr double kCalibrationHeight = 0.1;
constexpr int kCalibrationIkIterations = 500;

}  // namespace

PandaPlant::PandaPlant(const Scenario& scenario)
    : environment_(scenario.plant.environment),
      sample_time_(scenario.sample_time),
      substeps_(scenario.plant.panda.physics_substeps),
      friction_(scenario.plant.panda.friction_ratio),
      gap_(scenario.plant.gap),
      feed_speed_(scenario.plant.environment.surface.feed_speed),
      noisy_(scenario.sensor.model == SensorModelKind::realistic && scenario.sensor.noise_std > 0.0),
      force_noise_(scenario.sensor.noise_std),
      torque_noise_(scenario.sensor.noise_std * kTorqueNoiseLever),
      seed_(scenario.seed),
      gravity_(scenario.sensor.gravity) {
  const PlantParams& plant = scenario.plant;
  plant.panda.validate("plant.panda");
  environment_.validate("plant.environment");
  wall_.configure(environment_.thin_wall);
  arm_ = std::make_unique<PandaArm>(scenario.sample_time / plant.panda.physics_substeps);
  // the workpiece from the surface profile
  const SurfaceParams& surf = plant.environment.surface;
  if (surf.profile == SurfaceProfile::sinusoid)
    throw std::invalid_argument("plant.environment.surface.profile: 'sinusoid' is not available with plant.model: panda");
  if (surf.profile == SurfaceProfile::arc && !surf.convex)
    throw std::invalid_argument(
        "plant.environment.surface.convex: only a convex cylinder is available with plant.model: panda");
  workpiece_.profile = surf.profile;
  workpiece_.start = Eigen::Vector3d(plant.panda.path_start[0], plant.panda.path_start[1], plant.panda.path_start[2]);
  workpiece_.angle = surf.profile == SurfaceProfile::slope ? surf.angle_deg * std::numbers::pi / 180.0 : 0.0;
  workpiece_.radius = surf.radius;
  workpiece_.center = surf.center;
  workpiece_.heading = plant.panda.feed_heading_deg * std::numbers::pi / 180.0;
  // the start pose: the disc `gap` above the path's start, tool axis along the inward normal
  const Eigen::Vector3d n0 = workpiece_.normal(0.0);
  const Eigen::Matrix3d down = arm_->tcp_pose().linear();
  R_start_ = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(down.col(2)), -n0).toRotationMatrix() * down;
  const double ik_error = arm_->solve_ik(workpiece_.point(0.0) + plant.gap * n0, R_start_, 2000);
  if (ik_error > 1e-4) {
    std::string message = "plant.panda.path_start: the arm cannot reach the path's start (";
    message.append(std::to_string(ik_error)).append(" m off)");
    throw std::invalid_argument(message);
  }
  q_start_ = arm_->targets();
  // the true tool and drift: the model's weight, Table 1's centre of mass, Table 2's drift, level base
  const PandaToolParams tool;
  truth_ = gravity_.truth;
  truth_.weight = tool.weight;
  truth_.com = tool.com;
  truth_.tilt_x = 0.0;
  truth_.tilt_y = 0.0;
  reset();
}

PandaPlant::~PandaPlant() = default;

void PandaPlant::reset() noexcept {
  // at rest at the start pose, the wall at rest, the clock, the noise and the saturation count restarted
  arm_->set_configuration(q_start_);
  arm_->clear_saturations();
  wall_.reset();
  steps_ = 0;
  rng_.seed(seed_);
  noise_.reset();
  observe(rest_, false);
}

PandaPlant::Contact PandaPlant::contact_now() const noexcept {
  Contact c;
  arm_->tcp_motion(c.position, c.velocity);
  c.distance = workpiece_.distance(c.position, c.normal);
  c.penetration = -c.distance;
  c.rate = -c.normal.dot(c.velocity);
  c.path = workpiece_.path_position(c.position);
  return c;
}

void PandaPlant::command_pose(double t, double x_command, Eigen::Vector3d& p, Eigen::Quaterniond& R) const noexcept {
  // the reference path point, moved along the inward normal; the tool turned with the normal
  const double path = feed_speed_ * t;
  const Eigen::Vector3d normal = workpiece_.normal(path);
  p = workpiece_.point(path) - x_command * normal;
  R = Eigen::Quaterniond(Eigen::Quaterniond::FromTwoVectors(workpiece_.normal(0.0), normal).toRotationMatrix() *
                         R_start_);
}

void PandaPlant::step_axis(double x_command, PandaPlantSample& out) noexcept {
  Eigen::Vector3d p;
  Eigen::Quaterniond R;
  command_pose(time(), x_command, p, R);
  step_pose(p, R, out);
}

void PandaPlant::step_pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& R, PandaPlantSample& out) noexcept {
  const double t = time();
  const double dt = sample_time_ / substeps_;
  // the robot: one differential-IK step to joint targets, then the joint loop at the physics rate
  arm_->ik_step(p, R.toRotationMatrix(), sample_time_);
  for (int j = 0; j < substeps_; ++j) {
    // the contact at the disc centre (the first from the state observe() left, the same contact_now()
    // computed there): the normal force from the wall's model, plus the friction
    const Contact c = j == 0 ? contact_ : contact_now();
    const double ke = environment_.stiffness_at(t, c.path);
    const double fn = wall_.advance(ke, environment_.damping, c.penetration, c.rate, dt);
    Eigen::Vector3d F = Eigen::Vector3d::Zero();
    if (fn > 0.0) {
      const Eigen::Vector3d vt = c.velocity - c.normal.dot(c.velocity) * c.normal;
      constexpr double v_eps = 1e-3;  // [m/s] regularises the friction's direction at rest
      F = fn * c.normal - friction_ * fn * vt / std::sqrt(vt.squaredNorm() + v_eps * v_eps);
    }
    // applied at the (deflected) surface point under the disc centre
    const Eigen::Vector3d point = c.position - c.distance * c.normal - wall_.deflection() * c.normal;
    arm_->physics_step(F, point, j + 1 == substeps_);
  }
  ++steps_;
  observe(out, noisy_);
}

void PandaPlant::observe(PandaPlantSample& out, bool noisy) noexcept {
  // the sensor: MuJoCo's reading, Table 2's drift and the noise of every axis
  out.wrench = arm_->sensor_wrench();
  out.wrench.force += truth_.force_bias;
  out.wrench.torque += truth_.torque_bias;
  if (noisy) {
    for (int a = 0; a < 3; ++a) out.wrench.force(a) += force_noise_ * noise_(rng_);
    for (int a = 0; a < 3; ++a) out.wrench.torque(a) += torque_noise_ * noise_(rng_);
  }
  out.sensor_orientation = arm_->sensor_orientation();
  // the tool along the pressing axis, and the true contact force at this state
  contact_ = contact_now();
  const Contact& c = contact_;
  path_ = c.path;
  stiffness_ = environment_.stiffness_at(time(), c.path);
  out.tcp_position = c.position;
  out.x_measured = c.penetration;
  out.f_contact = wall_.contact_force(stiffness_, environment_.damping, c.penetration, c.rate);
}

GravityIdentification PandaPlant::calibrate(std::uint64_t seed) {
  // the project's well-spread orientations (suggest_poses), each reached by IK with the disc 0.1 m
  // above the path's start, in free air
  RandomEngine rng(seed);
  NormalDistribution force_noise(0.0, gravity_.calibration_force_noise);
  NormalDistribution torque_noise(0.0, gravity_.calibration_torque_noise);
  const auto orientations = suggest_poses(static_cast<std::size_t>(gravity_.calibration_poses),
                                          gravity_.calibration_max_tilt_deg);
  const Eigen::Vector3d above = workpiece_.point(0.0) + (gap_ + kCalibrationHeight) * workpiece_.normal(0.0);
  // each pose's IK from the start pose, independent of the others (PandaArm::ik_targets, solve_ik's
  // numbers): the second half on a helper thread
  std::vector<PandaVector> targets(orientations.size());
  const auto solve = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      targets[i] = arm_->ik_targets(q_start_, above, orientations[i].toRotationMatrix(), kCalibrationIkIterations);
  };
  const std::size_t half = orientations.size() / 2;
  HelperThread second([&] { solve(half, orientations.size()); });
  solve(0, half);
  second.join();
  std::vector<GravityPose> poses;
  for (const PandaVector& q : targets) {
    // the reading is the arm's actual orientation and static wrench, wherever the IK got to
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
  // the identification, then back at rest at the start, also when it refuses the poses
  try {
    GravityIdentification result = identify_gravity(poses);
    reset();
    return result;
  } catch (...) {
    reset();
    throw;
  }
}

namespace {

// the arm behind the plant interface: PandaPlant's samples as readings, its joints in the trace
class PandaArmPlant final : public Plant {
 public:
  // builds the arm, the workpiece and the start pose
  explicit PandaArmPlant(const Scenario& scenario)
      : weight_(scenario.sensor.gravity.enabled),
        calibration_seed_(scenario.sensor.gravity.calibration_seed),
        plant_(scenario) {}
  void reset(PlantReading& out) noexcept override {
    plant_.reset();
    read(plant_.rest_sample(), out);
  }
  double step(const PlantCommand& command, PlantReading& out) noexcept override {
    if (command.pose) {
      plant_.step_pose(command.position, command.orientation, last_);
    } else {
      plant_.step_axis(command.x_command, last_);
    }
    read(last_, out);
    return out.f_sensed;
  }
  double tare() const noexcept override { return -plant_.rest_sample().wrench.force.z(); }
  // with the weight simulated the chain reads the raw wrench, which carries the noise already
  bool noisy_reading() const noexcept override { return weight_; }
  GravityIdentification calibrate() override { return plant_.calibrate(calibration_seed_); }
  bool command_pose(double t, double x_command, Eigen::Vector3d& p, Eigen::Quaterniond& q) const noexcept override {
    plant_.command_pose(t, x_command, p, q);
    return true;
  }
  // the arm's samples, a few MB zeroed at first (in huge pages, Trace::arm's allocator)
  void begin_trace(Trace& trace, std::size_t n) const override {
    if (trace.arm.size() != n) trace.arm.resize(n);
  }
  bool records() const noexcept override { return true; }
  void record(Trace& trace, std::size_t k) const noexcept override { plant_.arm().sample(trace.arm[k]); }
  void end_trace(Trace& trace) const noexcept override { trace.saturations = plant_.arm().saturations(); }

 private:
  // a sample as the sensor chain and the trace read it: the raw z force with the weight, else the contact
  void read(const PandaPlantSample& s, PlantReading& out) const noexcept {
    out.f_contact = s.f_contact;
    out.f_sensed = weight_ ? -s.wrench.force.z() : s.f_contact;
    out.wrench = s.wrench;
    out.sensor_orientation = s.sensor_orientation;
    out.position = s.tcp_position;
    out.x_measured = s.x_measured;
  }

  bool weight_{false};
  std::uint64_t calibration_seed_{1};
  PandaPlant plant_;
  PandaPlantSample last_{};
};

}  // namespace

std::unique_ptr<Plant> make_panda_plant(const Scenario& scenario) { return std::make_unique<PandaArmPlant>(scenario); }

}  // namespace grindforce::sim
