// the 1-D plant: the robot's position loop, the spring-damper contact and the axis sensor's pose
#include "grindforce/sim/one_d_plant.hpp"

#include <numbers>

#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

void AxisSensor::configure(const Scenario& scenario) {
  params_ = scenario.sensor.gravity;
  surface_ = scenario.plant.environment.surface;
  gravity_.configure(params_, surface_);
  truth_ = params_.truth;
  down_ = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  x_start_ = scenario.x_start();
}

void AxisSensor::rest(PlantReading& out) const noexcept {
  // hanging straight down at the nominal start, no weight or drift on any axis
  out.sensor_orientation = down_;
  out.position = Eigen::Vector3d(0.4, 0.0, 0.2);
  out.wrench = Wrench{};
}

double AxisSensor::observe_weight(double t, double f_sensor, PlantReading& out) const noexcept {
  // the weight and drift on every axis at the orientation the surface gives
  out.sensor_orientation = gravity_.orientation(t);
  out.wrench = gravity_wrench(truth_, out.sensor_orientation);
  out.f_sensed = f_sensor + -out.wrench.force.z();
  return out.f_sensed;
}

GravityIdentification AxisSensor::calibrate() const {
  // the identification configure() ran, or one run now from the same synthetic poses
  if (gravity_.calibration()) return *gravity_.calibration();
  SensorGravityParams params = params_;
  params.enabled = true;
  params.compensation = GravityCorrection::identified;
  SensorGravity identified;
  identified.configure(params, surface_);
  return *identified.calibration();
}

namespace {

// robot lag and delay, contact, the tool's mass beyond the sensor, and the axis sensor
class OneDimensionalPlant final : public Plant {
 public:
  // configures every part from the scenario, at rest at the start
  explicit OneDimensionalPlant(const Scenario& scenario)
      : ts_(scenario.sample_time), tool_mass_(scenario.plant.tool_mass) {
    robot_.configure(scenario.plant.robot, ts_);
    environment_.configure(scenario.plant.environment, ts_);
    axis_.configure(scenario);
    PlantReading rest;
    OneDimensionalPlant::reset(rest);
  }
  void reset(PlantReading& out) noexcept override {
    x_ = x1_ = x2_ = axis_.x_start();
    robot_.reset(x_);
    environment_.reset(x_);
    k_ = 0;
    axis_.rest(out);
    observe(out);
  }
  double step(const PlantCommand& command, PlantReading& out) noexcept override {
    x2_ = x1_;
    x1_ = x_;
    x_ = robot_.step(command.x_command);
    ++k_;
    return observe(out);
  }
  double tare() const noexcept override { return axis_.tare(); }
  GravityIdentification calibrate() override { return axis_.calibrate(); }

 private:
  // the contact force from the tool's position and the surface at the current sample; f_sensed
  double observe(PlantReading& out) noexcept {
    const double t = static_cast<double>(k_) * ts_;
    const double f_contact = environment_.contact_force(x_, t);
    out.f_contact = f_contact;
    // the tool beyond the sensor, accelerated: the sensor also carries m_t x''
    if (tool_mass_ == 0.0) return axis_.observe(t, x_, f_contact, out);
    return axis_.observe(t, x_, f_contact + tool_mass_ * tool_acceleration(x_, x1_, x2_, ts_), out);
  }

  double ts_{0.001};
  PositionLoop robot_{};
  Environment environment_{};
  AxisSensor axis_{};
  double tool_mass_{0.0};  // m_t [kg]
  double x_{0.0};          // the tool's position at this sample [m]
  double x1_{0.0};         // ... one sample before [m]
  double x2_{0.0};         // ... two samples before [m]
  std::uint64_t k_{0};
};

}  // namespace

std::unique_ptr<Plant> make_one_d_plant(const Scenario& scenario) {
  return std::make_unique<OneDimensionalPlant>(scenario);
}

}  // namespace grindforce::sim
