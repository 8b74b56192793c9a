#include "grindforce/sim/panda_run.hpp"

#include <string>

#include "grindforce/sim/panda_plant.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

PandaRun::PandaRun(const Scenario& scenario, const ImpedanceParams& params) : scenario_(scenario), params_(params) {
  params_.ts = scenario.sample_time;
  controller_.configure(params_);
  // the sensor chain after the transducer: with the weight simulated the plant's wrench is noisy already
  const SensorGravityParams& g = scenario.sensor.gravity;
  SensorParams chain = scenario.sensor;
  if (g.enabled) chain.noise_std = 0.0;
  sensor_.configure(chain, scenario.sample_time);
  plant_ = std::make_unique<PandaPlant>(scenario);
  // the calibration on the arm: static wrist poses around the start, noisy readings, identification
  if (g.enabled && g.compensation == GravityCorrection::identified) {
    calibration_ = plant_->calibrate(g.calibration_seed);
    compensator_.configure(calibration_->params);
  }
}

PandaRun::~PandaRun() = default;

const Workpiece& PandaRun::workpiece() const noexcept { return plant_->workpiece(); }

void PandaRun::run(Trace& trace) {
  const Scenario& s = scenario_;
  const std::size_t n = s.samples();
  if (trace.size() != n) trace.resize(n);
  if (trace.arm.size() != n) trace.arm.resize(n);
  trace.faults = 0;
  const bool weight = s.sensor.gravity.enabled;
  const GravityCorrection correction = s.sensor.gravity.compensation;
  const double x_reference = s.x_start();

  // start at rest at the start pose, the sensor settled on the weight and drift
  plant_->reset();
  PandaPlantSample last = plant_->rest_sample();
  PandaPlantSample next;
  const double tare = weight ? -last.wrench.force.z() : 0.0;
  sensor_.reset(s.seed, tare);
  controller_.reset(0.0);

  for (std::size_t k = 0; k < n; ++k) {
    // 0. a caller that asked to stop ends the run here (simulation.hpp, CancelScope)
    if (k % kCancelPollSamples == 0 && cancel_requested())
      throw Cancelled(s.name + ": run cancelled at sample " + std::to_string(k) + " of " + std::to_string(n));
    const double t = static_cast<double>(k) * s.sample_time;
    // 1-2. the last sample's reading through the sensor chain, the weight and drift corrected
    Wrench raw = last.wrench;
    double f_measured = sensor_.measure(weight ? -raw.force.z() : last.f_contact);
    Status corrected = Status::ok;
    if (weight && correction == GravityCorrection::tare) f_measured -= tare;
    if (weight && correction == GravityCorrection::identified) {
      raw.force.z() = -f_measured;
      Wrench contact;
      corrected = compensator_.compensate(last.sensor_orientation, raw, contact);
      if (corrected == Status::ok) f_measured = -contact.force.z();
    }
    // 3. the control step
    const double f_desired = s.force.at(t);
    if ((controller_.step(f_desired, f_measured) != Status::ok) | (corrected != Status::ok)) ++trace.faults;
    const ImpedanceState& c = controller_.state();
    // 4. the robot: the command along the surface normal, one control sample of the arm
    const double x_command = x_reference + c.dx;
    plant_->step_axis(x_command, next);
    // record the sample (positions along the pressing axis, as the 1-D plant's)
    trace.t[k] = t;
    trace.f_desired[k] = f_desired;
    trace.f_reference[k] = c.f_reference;
    trace.f_measured[k] = f_measured;
    trace.f_contact[k] = last.f_contact;
    trace.x_reference[k] = x_reference;
    trace.x_command[k] = x_command;
    trace.dx[k] = c.dx;
    trace.gamma[k] = c.gamma;
    trace.delta_b[k] = c.delta_b;
    plant_->arm().sample(trace.arm[k]);
    last = next;
  }
  trace.saturations = plant_->arm().saturations();
}

}  // namespace grindforce::sim
