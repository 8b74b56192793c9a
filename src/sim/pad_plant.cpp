// the tool-pad plant: the 1-D robot, a compliant pad with a small face mass, the Kelvin–Voigt workpiece
#include "grindforce/sim/pad_plant.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/core/validation.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/one_d_plant.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

void PadPlantParams::validate(std::string_view prefix) const {
  grindforce::validation::require_fields(prefix, *this, kPadParameters);
}

void pad_loop(const PlantParams& plant, LoopPlant& loop) {
  // the pad in series with the contact, its face mass left out: the series impedance
  // Z = Z_pad Z_e / (Z_pad + Z_e) of Z = k + c s, to first order in s
  const double kp = plant.pad.stiffness, cp = plant.pad.damping;
  const double ke = loop.stiffness, ce = loop.damping;
  const double sum = kp + ke;
  loop.stiffness = kp * ke / sum;
  loop.damping = (cp * ke * ke + ce * kp * kp) / (sum * sum);
}

namespace {

// the robot's position loop moves the tool; the pad's face, of mass m, between the tool and the workpiece
class PadPlant final : public Plant {
 public:
  // configures the robot, the workpiece, the pad and the axis sensor, at rest at the start
  explicit PadPlant(const Scenario& scenario)
      : ts_(scenario.sample_time), pad_(scenario.plant.pad), feed_speed_(scenario.plant.environment.surface.feed_speed) {
    pad_.validate("plant.pad");
    if (scenario.plant.environment.thin_wall.enabled)
      throw std::invalid_argument("plant.environment.thin_wall.enabled: true is not available with plant.model: pad");
    robot_.configure(scenario.plant.robot, ts_);
    environment_.configure(scenario.plant.environment, ts_);
    axis_.configure(scenario);
    PlantReading rest;
    PadPlant::reset(rest);
  }
  void reset(PlantReading& out) noexcept override {
    // the tool at its start, the pad's face on it, at rest
    x_ = axis_.x_start();
    tool_rate_ = 0.0;
    face_ = x_;
    face_rate_ = 0.0;
    robot_.reset(x_);
    k_ = 0;
    axis_.rest(out);
    observe(out);
  }
  double step(const PlantCommand& command, PlantReading& out) noexcept override {
    // the tool moves over the sample; the pad's face follows it in substeps
    const double x0 = x_;
    x_ = robot_.step(command.x_command);
    tool_rate_ = (x_ - x0) / ts_;
    advance_face(x0);
    ++k_;
    return observe(out);
  }
  double tare() const noexcept override { return axis_.tare(); }
  GravityIdentification calibrate() override { return axis_.calibrate(); }

 private:
  // the face's motion over one sample, backward Euler: the pad's spring and damper pull it towards
  // the tool, the workpiece pushes it back while it presses in (the contact held for a substep)
  void advance_face(double x0) noexcept {
    const double t = static_cast<double>(k_) * ts_;
    const double surface = environment_.surface_position(t);
    const double surface_rate = (environment_.surface_position(t + ts_) - surface) / ts_;
    const double ke = environment_.params().stiffness_at(t, feed_speed_ * t);
    const double ce = environment_.params().damping;
    const double m = pad_.mass, kp = pad_.stiffness, cp = pad_.damping;
    const double dt = ts_ / pad_.substeps;
    for (int j = 1; j <= pad_.substeps; ++j) {
      const double x = x0 + (x_ - x0) * j / pad_.substeps;
      const double inertia = m / dt;
      const double free = inertia * face_rate_ + kp * (x - face_) + cp * tool_rate_;
      double rate = free / (inertia + kp * dt + cp);
      // in contact, unless the workpiece would pull the face
      if (face_ > surface) {
        const double pressed = (free - ke * (face_ - surface) + ce * surface_rate) /
                               (inertia + kp * dt + cp + ke * dt + ce);
        if (ke * (face_ + dt * pressed - surface) + ce * (pressed - surface_rate) > 0.0) rate = pressed;
      }
      face_rate_ = rate;
      face_ += dt * rate;
    }
  }
  // the contact on the workpiece and the force in the pad, which the sensor reads: f_sensed
  double observe(PlantReading& out) noexcept {
    const double t = static_cast<double>(k_) * ts_;
    const double surface = environment_.surface_position(t);
    const double surface_rate = (environment_.surface_position(t + ts_) - surface) / ts_;
    const double ke = environment_.params().stiffness_at(t, feed_speed_ * t);
    const double penetration = face_ - surface;
    out.f_contact = penetration > 0.0
                        ? std::max(0.0, ke * penetration + environment_.params().damping * (face_rate_ - surface_rate))
                        : 0.0;
    const double f_pad = pad_.stiffness * (x_ - face_) + pad_.damping * (tool_rate_ - face_rate_);
    return axis_.observe(t, x_, f_pad, out);
  }

  double ts_{0.001};
  PadPlantParams pad_{};
  double feed_speed_{0.0};
  PositionLoop robot_{};
  Environment environment_{};
  AxisSensor axis_{};
  double x_{0.0};          // the tool [m]
  double tool_rate_{0.0};  // its rate over the last sample [m/s]
  double face_{0.0};       // the pad's face [m]
  double face_rate_{0.0};  // its rate [m/s]
  std::uint64_t k_{0};
};

}  // namespace

std::unique_ptr<Plant> make_pad_plant(const Scenario& scenario) { return std::make_unique<PadPlant>(scenario); }

}  // namespace grindforce::sim
