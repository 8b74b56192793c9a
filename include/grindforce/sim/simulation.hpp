#pragma once
//! \file simulation.hpp
//! \brief Runs one controller of a scenario on the 1-D plant, sample by sample, into a trace.
//!
//! One sample k at t = k*ts, in the spec's order: (1) the plant gives f_e(k) from x(k) and the
//! surface; (2) the sensor turns it into f_m(k); (3) the controller takes f_d(k), f_m(k) and gives
//! dx(k), x_c(k) = x_r + dx(k); (4) the robot moves to x(k+1) driven by x_c(k).
//! The reference path x_r is constant along the pressing axis at the tool's start, `plant.gap`
//! short of the surface (on the surface when there is no gap). The same scenario and seed give
//! bit-identical traces. With `sensor.gravity.enabled` the sensor also sees the tool's weight and
//! drift as the pressing axis tilts, and the controller runs on the corrected reading (see
//! sensor_gravity.hpp); the trace's f_measured is then that corrected force.
//! A caller may stop a long run from outside (Ctrl-C in the Python module) with a CancelScope.

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/metrics.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/panda_run.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::sim {

//! The samples of one run, one vector per column of trace.csv (SI units).
struct Trace {
  std::vector<double> t;            //!< time [s]
  std::vector<double> f_desired;    //!< desired force f_d [N]
  std::vector<double> f_reference;  //!< reference force f_r (NTD output) [N]
  std::vector<double> f_measured;   //!< measured force f_m [N]
  std::vector<double> f_contact;    //!< true contact force f_e [N]
  std::vector<double> x_reference;  //!< reference position x_r [m]
  std::vector<double> x_command;    //!< commanded position x_c [m]
  std::vector<double> dx;           //!< compensation displacement delta x [m]
  std::vector<double> gamma;        //!< adaptation state Gamma [m/s]
  std::vector<double> delta_b;      //!< logged damping change Delta b [N*s/m] (not in trace.csv)
  std::size_t faults{0};            //!< samples whose control step reported a fault
  std::vector<ArmSample> arm;       //!< the arm's joints and tool pose per sample (`plant.model: panda` only)
  std::size_t saturations{0};       //!< physics steps whose joint torque saturated (`plant.model: panda` only)

  //! Sizes every column to n samples (allocates only when growing).
  void resize(std::size_t n);
  //! Number of samples.
  std::size_t size() const noexcept { return t.size(); }
};

//! Samples between two asks of the calling thread's CancelHook in a run (about 12 ms of the arm,
//! under 1 ms of the 1-D plant).
inline constexpr std::size_t kCancelPollSamples = 1024;

//! Asked every kCancelPollSamples samples of a run whether to stop: `poll(context)` returning true
//! stops the run with Cancelled. The loop's arithmetic is untouched, so a run that is not stopped
//! gives the same trace, bit for bit.
struct CancelHook {
  bool (*poll)(void* context){nullptr};  //!< true: stop the run now; nullptr: never asked
  void* context{nullptr};                //!< passed to poll
};

//! Installs `hook` for every run on the calling thread while the scope lives (the runs inside
//! compare_scenario() too), and restores the previous one after. Without a scope a run pays one
//! thread-local load per kCancelPollSamples samples.
class CancelScope {
 public:
  //! Installs `hook` for this thread.
  explicit CancelScope(CancelHook hook) noexcept;
  //! Restores the hook installed before.
  ~CancelScope();
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;

 private:
  CancelHook previous_;
};

//! True when the calling thread's CancelHook asks to stop (false without one).
bool cancel_requested();

//! Thrown by Simulation::run when the calling thread's CancelHook asked to stop; the trace then
//! holds the new run only up to the sample named in what().
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! One controller of a scenario on the plant: configured once, then run any number of times.
class Simulation {
 public:
  //! Copies the scenario and configures plant, sensor and controller; throws std::invalid_argument
  //! on bad parameters.
  //! With `plant.model: panda` it runs the arm in MuJoCo (panda_arm.hpp); without MuJoCo in the
  //! build that throws std::invalid_argument.
  Simulation(const Scenario& scenario, const ControllerSpec& controller);
  ~Simulation();
  //! Moves the simulation.
  Simulation(Simulation&&) noexcept;
  //! Runs the whole scenario from rest into `trace` (resized to the run's length). Deterministic;
  //! allocates nothing when `trace` already has the run's length. Throws Cancelled when the
  //! thread's CancelHook asks to stop.
  void run(Trace& trace);
  //! The tool's weight and drift in the sensor, and its calibration (`sensor.gravity`).
  const SensorGravity& gravity() const noexcept { return gravity_; }

 private:
  Scenario scenario_;  // a copy, so a Simulation never outlives what it runs
  ImpedanceController controller_{};
  PositionLoop robot_{};
  Environment environment_{};
  ForceSensor sensor_{};
  SensorGravity gravity_{};
  std::unique_ptr<PandaRun> panda_;  // the arm, for plant.model: panda
};

//! Metrics of each desired-force step of a run (one step, or two with `force.step_time`), on the
//! true contact force f_e. A disturbance of the contact (EnvironmentParams::disturbance_onset) ends
//! the response of the step it falls in; its own peak is the step's disturbance_peak_pct.
std::vector<StepMetrics> evaluate(const Scenario& scenario, const Trace& trace);

}  // namespace grindforce::sim
