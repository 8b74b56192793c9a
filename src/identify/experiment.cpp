#include "grindforce/identify/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "grindforce/core/validation.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/plant.hpp"

namespace grindforce::identify {

namespace v = grindforce::validation;

namespace {

// the PRBS holds each level for 15..120 ms
constexpr double kMinHold = 0.015;  // [s]
constexpr double kMaxHold = 0.120;  // [s]

}  // namespace

void ExperimentParams::validate(std::string_view prefix) const {
  const std::string p = std::string(prefix) + ".";
  v::require_closed_interval(p + "amplitude", amplitude, 1e-6, 5e-3);
  v::require_greater(p + "travel_limit", travel_limit, amplitude);
  v::require_closed_interval(p + "travel_limit", travel_limit, amplitude, 0.5);
  v::require_closed_interval(p + "approach_speed", approach_speed, 1e-5, 0.1);
  v::require_closed_interval(p + "retract_speed", retract_speed, 1e-4, 0.5);
  v::require_closed_interval(p + "excitation_speed", excitation_speed, 1e-4, 0.1);
  v::require_greater(p + "contact_threshold", contact_threshold, 0.0);
  v::require_finite(p + "contact_threshold", contact_threshold);
  v::require_greater(p + "contact_force", contact_force, contact_threshold);
  v::require_finite(p + "contact_force", contact_force);
  v::require_greater(p + "force_limit", force_limit, contact_force);
  v::require_finite(p + "force_limit", force_limit);
  v::require_closed_interval(p + "rest_time", rest_time, 0.05, 60.0);
  v::require_closed_interval(p + "free_time", free_time, 0.1, 600.0);
  v::require_closed_interval(p + "contact_time", contact_time, 0.1, 600.0);
  v::require_closed_interval(p + "settle_time", settle_time, 0.0, 10.0);
  v::require_closed_interval(p + "free_settle_time", free_settle_time, 0.0, 10.0);
  v::require_closed_interval(p + "approach_ramp_time", approach_ramp_time, 0.0, 10.0);
}

std::string_view outcome_text(ExperimentOutcome outcome) noexcept {
  switch (outcome) {
    case ExperimentOutcome::running: return "running";
    case ExperimentOutcome::completed: return "completed: every phase ran, retracted";
    case ExperimentOutcome::no_contact: return "no contact within the travel limit: retracted";
    case ExperimentOutcome::travel_limit: return "the press reached the travel limit below the contact force: retracted";
    case ExperimentOutcome::force_limit: return "the force went above the force limit: retracted";
  }
  return "running";
}

void IdentificationExperiment::configure(const ExperimentParams& params, double sample_time, double x_start) {
  params.validate();
  v::require_greater("sample_time", sample_time, 0.0);
  v::require_finite("x_start", x_start);
  *this = IdentificationExperiment{};
  p_ = params;
  ts_ = sample_time;
  x0_ = x_start;
  x_ = x_start;
  rng_.seed(params.seed);
}

double IdentificationExperiment::next_prbs(double level_a, double level_b) noexcept {
  // a new level when the last one's hold is over, held 15..120 ms
  if (prbs_left_ == 0) {
    prbs_high_ = !prbs_high_;
    const double hold = kMinHold + (kMaxHold - kMinHold) * uniform_open01(rng_);
    prbs_left_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(hold / ts_)));
  }
  --prbs_left_;
  return prbs_high_ ? level_b : level_a;
}

ExperimentCommand IdentificationExperiment::retract(ExperimentOutcome why) noexcept {
  // the first cause is kept; the retract starts at once
  if (outcome_ == ExperimentOutcome::running) outcome_ = why;
  phase_ = Phase::retract;
  k_ = 0;
  settling_ = false;
  return {x_, phase_, false};
}

ExperimentCommand IdentificationExperiment::step(double f_measured) noexcept {
  const double f = f_measured - rest_mean_;
  const auto samples = [this](double seconds) { return static_cast<std::uint64_t>(std::llround(seconds / ts_)); };
  // a force above the limit retracts from any phase but the retract itself
  if (phase_ != Phase::rest && phase_ != Phase::retract && !(f <= p_.force_limit))
    retract(ExperimentOutcome::force_limit);
  switch (phase_) {
    case Phase::rest: {
      // learn the rest level, then on to the free-space PRBS
      ++rest_n_;
      const double delta = f_measured - rest_mean_;
      rest_mean_ += delta / static_cast<double>(rest_n_);
      rest_m2_ += delta * (f_measured - rest_mean_);
      if (++k_ >= samples(p_.rest_time)) phase_ = Phase::free, k_ = 0;
      x_ = x0_;
      break;
    }
    case Phase::free: {
      // steps between x0 and x0 - amplitude: away from the part only; then x0 held for
      // free_settle_time, so that a tool's inertial force from the last step has rung out before the
      // approach looks for contact in the force
      x_ = k_ < samples(p_.free_time) ? next_prbs(x0_, x0_ - p_.amplitude) : x0_;
      if (++k_ >= samples(p_.free_time) + samples(p_.free_settle_time)) {
        phase_ = Phase::approach;
        k_ = 0;
      }
      break;
    }
    case Phase::approach: {
      // towards the part, up to the approach speed over approach_ramp_time, until the force says contact
      if (f >= p_.contact_threshold) {
        phase_ = Phase::contact;
        k_ = 0;
        x_touch_ = x_;
        pressing_ = true;
        break;
      }
      const double ramp = p_.approach_ramp_time > 0.0
                              ? std::min(1.0, static_cast<double>(++k_) * ts_ / p_.approach_ramp_time)
                              : 1.0;
      x_ = std::min(x_ + ramp * p_.approach_speed * ts_, x0_ + p_.travel_limit);
      if (x_ >= x0_ + p_.travel_limit) return retract(ExperimentOutcome::no_contact);
      break;
    }
    case Phase::contact: {
      // the press: on at the approach speed until the contact force, then settle there
      if (pressing_) {
        if (!settling_ && f >= p_.contact_force) {
          settling_ = true;
          x_press_ = x_;
          k_ = 0;
          // the stiffness from the press (commands, a lower bound of the travel), and the PRBS amplitude it allows
          const double k_est = (p_.contact_force - p_.contact_threshold) / std::max(x_press_ - x_touch_, 1e-9);
          contact_amplitude_ = std::min(p_.amplitude, 0.4 * p_.contact_force / k_est);
        }
        if (!settling_) {
          x_ = x_ + p_.approach_speed * ts_;
          if (x_ >= x0_ + p_.travel_limit) {
            x_ = x0_ + p_.travel_limit;
            return retract(ExperimentOutcome::travel_limit);
          }
        } else if (++k_ >= samples(p_.settle_time)) {
          pressing_ = false;
          settling_ = false;
          k_ = 0;
        }
        break;
      }
      // the PRBS around the press's position, each move a ramp at the excitation speed
      const double level = next_prbs(x_press_ - contact_amplitude_, x_press_ + contact_amplitude_);
      const double ramp = p_.excitation_speed * ts_;
      x_ = std::min(std::clamp(level, x_ - ramp, x_ + ramp), x0_ + p_.travel_limit);
      if (++k_ >= samples(p_.contact_time)) {
        if (outcome_ == ExperimentOutcome::running) outcome_ = ExperimentOutcome::completed;
        phase_ = Phase::retract;
        k_ = 0;
      }
      break;
    }
    case Phase::retract: {
      // back to x0 at the retract speed, then held for the settle time
      const double step = p_.retract_speed * ts_;
      x_ = x_ > x0_ ? std::max(x0_, x_ - step) : std::min(x0_, x_ + step);
      if (x_ == x0_ && ++k_ >= samples(p_.settle_time)) {
        max_travel_ = std::max(max_travel_, std::abs(x_ - x0_));
        return {x_, phase_, true};
      }
      break;
    }
  }
  max_travel_ = std::max(max_travel_, std::abs(x_ - x0_));
  return {x_, phase_, false};
}

IdentificationExperiment identification_experiment(const ExperimentParams& params, double sample_time, double x_start) {
  IdentificationExperiment experiment;
  experiment.configure(params, sample_time, x_start);
  return experiment;
}

IdentificationData simulate_experiment(const sim::Scenario& scenario, const ExperimentParams& params, double max_duration,
                                       ExperimentOutcome* outcome) {
  if (scenario.plant.model != sim::PlantKind::one_d)
    throw std::invalid_argument(scenario.name + ": plant.model: the identification experiment runs on the 1-D plant");
  v::require_closed_interval("max_duration", max_duration, 0.1, 3600.0);
  // the plant of the plant table (the 1-D plant's robot, contact and tool) and the sensor, at rest at the start
  const double ts = scenario.sample_time;
  const std::unique_ptr<sim::Plant> plant = sim::plant_traits(scenario.plant.model).make(scenario);
  sim::ForceSensor sensor;
  sensor.configure(scenario.sensor, ts);
  const double x_start = scenario.x_start();
  sim::PlantReading reading;
  plant->reset(reading);
  sensor.reset(scenario.seed, 0.0);
  IdentificationExperiment experiment = identification_experiment(params, ts, x_start);
  // the loop in sim::Simulation's order, recording each sample
  IdentificationData data;
  data.sample_time = ts;
  data.phases_labelled = true;
  data.source = scenario.name + " (simulated)";
  const auto n = static_cast<std::size_t>(std::llround(max_duration / ts));
  sim::PlantCommand command;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * ts;
    const double f_measured = sensor.measure(reading.f_sensed);
    const ExperimentCommand c = experiment.step(f_measured);
    data.t.push_back(t);
    data.x_command.push_back(c.x_command);
    data.x_measured.push_back(reading.x_measured);
    data.f_measured.push_back(f_measured);
    data.phase.push_back(c.phase);
    if (c.done) break;
    command.x_command = c.x_command;
    plant->step(command, reading);
  }
  if (outcome != nullptr) *outcome = experiment.outcome();
  return data;
}

}  // namespace grindforce::identify
