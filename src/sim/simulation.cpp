#include "grindforce/sim/simulation.hpp"

#include <span>
#include <string>

namespace grindforce::sim {
namespace {

// the hook of the calling thread's innermost CancelScope
thread_local CancelHook current_hook{};

// the trace sized for a run of the scenario: its columns and the plant's own (nothing allocated
// when it already has the run's length)
void size_for_run(const Scenario& s, SensedPlant& hardware, Trace& trace) {
  const std::size_t n = s.samples();
  if (trace.size() != n) trace.resize(n);
  hardware.plant().begin_trace(trace, n);
}

}  // namespace

CancelScope::CancelScope(CancelHook hook) noexcept : previous_(current_hook) { current_hook = hook; }

CancelScope::~CancelScope() { current_hook = previous_; }

bool cancel_requested() {
  const CancelHook& hook = current_hook;
  return hook.poll != nullptr && hook.poll(hook.context);
}

void size_trace(const Scenario& scenario, Trace& trace) {
  const std::size_t n = scenario.samples();
  trace.resize(n);
  if (plant_traits(scenario.plant.model).arm) {
    trace.arm.resize(n);
  } else {
    trace.arm.clear();
  }
}

void Trace::resize(std::size_t n) {
  for (auto* column :
       {&t, &f_desired, &f_reference, &f_measured, &f_contact, &x_reference, &x_command, &dx, &gamma, &delta_b})
    column->resize(n);
}

Simulation::Simulation(const Scenario& scenario, const ControllerSpec& controller) : scenario_(scenario) {
  set_controller(controller);
  // the plant by its row, and the sensor chain with its correction (calibrated on the plant)
  hardware_ = std::make_unique<SensedPlant>(scenario_, true);
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;

void Simulation::set_controller(const ControllerSpec& controller) {
  // configured aside, so that a refused set leaves the one in use
  ImpedanceParams params = controller.params;
  params.ts = scenario_.sample_time;
  ImpedanceController configured;
  configured.configure(params);
  controller_ = configured;
}

void Simulation::run(Trace& trace) { run_samples(scenario_, controller_, *hardware_, trace); }

void Simulation::run(Trace& trace, std::atomic<std::size_t>& progress) {
  run_samples(scenario_, controller_, *hardware_, trace, &progress);
}

void Simulation::prepare(Trace& trace) { size_for_run(scenario_, *hardware_, trace); }

void run_samples(const Scenario& s, ImpedanceController& controller, SensedPlant& hardware, Trace& trace,
                 std::atomic<std::size_t>* progress) {
  const std::size_t n = s.samples();
  size_for_run(s, hardware, trace);
  Plant& plant = hardware.plant();
  const bool records = plant.records();
  trace.faults = 0;
  trace.saturations = 0;

  // start at rest, the path at the tool, the surface `gap` beyond it
  const double x_reference = s.x_start();
  hardware.reset();
  controller.reset(0.0);
  double f_read = hardware.f_read();
  PlantCommand command;

  for (std::size_t k = 0; k < n; ++k) {
    // 0. a caller that asked to stop ends the run here
    if (k % kCancelPollSamples == 0 && cancel_requested())
      throw Cancelled(s.name + ": run cancelled at sample " + std::to_string(k) + " of " + std::to_string(n));
    const double t = static_cast<double>(k) * s.sample_time;
    // 1. the plant's reading through the sensor chain, the weight and drift corrected when simulated
    const PlantReading& reading = hardware.reading();
    const double f_contact = reading.f_contact;
    double f_measured = 0.0;
    const Status corrected = hardware.corrected(f_read, f_measured);
    // 2. the control step (a fault holds the last command)
    const double f_desired = s.force.at(t);
    if ((controller.step(f_desired, f_measured) != Status::ok) | (corrected != Status::ok)) ++trace.faults;
    const ImpedanceState& c = controller.state();
    command.x_command = x_reference + c.dx;
    // record the sample
    trace.t[k] = t;
    trace.f_desired[k] = f_desired;
    trace.f_reference[k] = c.f_reference;
    trace.f_measured[k] = f_measured;
    trace.f_contact[k] = f_contact;
    trace.x_reference[k] = x_reference;
    trace.x_command[k] = command.x_command;
    trace.dx[k] = c.dx;
    trace.gamma[k] = c.gamma;
    trace.delta_b[k] = c.delta_b;
    // 3. the plant moves to the next sample, and records its own columns
    f_read = hardware.step(command);
    if (records) plant.record(trace, k);
    if (progress != nullptr) progress->store(k + 1, std::memory_order_release);
  }
  plant.end_trace(trace);
}

std::vector<StepMetrics> evaluate(const Scenario& scenario, const Trace& trace) {
  std::vector<StepMetrics> steps;
  const std::span<const double> t(trace.t), f(trace.f_contact);
  const double end = scenario.duration;
  const ForceProfile& force = scenario.force;
  const bool two_steps = force.step_time < end;
  // a disturbance of the contact ends the step response it falls in (metrics.hpp)
  const double onset = scenario.plant.environment.disturbance_onset();
  steps.push_back(
      measure_step(t, f, 0.0, two_steps ? force.step_time : end, 0.0, force.desired, scenario.metrics, onset));
  if (two_steps)
    steps.push_back(measure_step(t, f, force.step_time, end, force.desired, force.step_value, scenario.metrics, onset));
  return steps;
}

}  // namespace grindforce::sim
