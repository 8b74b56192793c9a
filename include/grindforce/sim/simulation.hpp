#pragma once
//! \file simulation.hpp
//! \brief One controller of a scenario on its plant (any row of the plant table, plant.hpp), run
//! sample by sample into a trace by the one sample loop (docs/control-law.md, "One simulation sample").
//! The same scenario and seed give bit-identical traces; a caller may stop a long run from outside
//! (Ctrl-C in the Python module) with a CancelScope.

#include <atomic>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <vector>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/metrics.hpp"
#include "grindforce/sim/huge_pages.hpp"
#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/sensor_chain.hpp"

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
  //! the arm's joints and tool pose per sample (an arm plant only, else empty), in huge pages
  std::vector<ArmSample, HugePageAllocator<ArmSample>> arm;
  std::size_t saturations{0};  //!< physics steps whose joint torque saturated (an arm plant only, else 0)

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
  //! Copies the scenario and configures plant (by its row of the plant table), sensor chain and
  //! controller; throws std::invalid_argument on bad parameters (an arm plant in a build without
  //! MuJoCo too) or std::runtime_error (MuJoCo).
  Simulation(const Scenario& scenario, const ControllerSpec& controller);
  ~Simulation();
  //! Moves the simulation.
  Simulation(Simulation&&) noexcept;
  //! Runs the whole scenario from rest into `trace` (resized to the run's length). Deterministic;
  //! allocates nothing when `trace` already has the run's length. Throws Cancelled when the
  //! thread's CancelHook asks to stop.
  void run(Trace& trace);
  //! run(trace), publishing after each sample how many are finished (release order) to
  //! `progress`, for a reader of the trace on another thread (TraceCsvStream).
  void run(Trace& trace, std::atomic<std::size_t>& progress);
  //! Configures another controller for the next runs, keeping the plant, its calibration and the
  //! sensor chain: a run then gives the trace a new Simulation with `controller` gives, bit for
  //! bit. Throws std::invalid_argument on bad parameters (the simulation unchanged).
  void set_controller(const ControllerSpec& controller);
  //! Sizes `trace` for the run (its columns and the plant's own), so that run() resizes nothing.
  void prepare(Trace& trace);
  //! The sensor's calibration on the plant (`sensor.gravity.compensation: identified`), else empty.
  const std::optional<GravityIdentification>& calibration() const noexcept { return hardware_->chain().calibration(); }

 private:
  Scenario scenario_;  // a copy, so a Simulation never outlives what it runs
  ImpedanceController controller_{};
  std::unique_ptr<SensedPlant> hardware_;  // the plant and its sensor chain
};

//! The one sample loop: runs `controller` on `hardware` for the scenario's samples into `trace`.
//! Sample k at t = k*ts: (1) the plant's reading of x(k) through the sensor chain, corrected;
//! (2) the control step on f_d(k) and that force gives dx(k), x_c(k) = x_r + dx(k); (3) the plant
//! steps to sample k+1 driven by x_c(k). x_r is the scenario's start (`plant.gap` short of the
//! surface). Real-time safe once `trace` has the run's length; throws Cancelled when asked to stop.
//! With `progress`, the number of finished samples is stored there (release order) after each.
void run_samples(const Scenario& scenario, ImpedanceController& controller, SensedPlant& hardware, Trace& trace,
                 std::atomic<std::size_t>* progress = nullptr);

//! Sizes `trace` for a run of `scenario` as Simulation::prepare does (every column, and the arm's
//! samples on a plant that records them), without the plant: a caller may do it on another thread
//! while the plant is built (a few MB of first writes to new pages, 2 ms for a 10 s arm run).
void size_trace(const Scenario& scenario, Trace& trace);

//! Metrics of each desired-force step of a run (one step, or two with `force.step_time`), on the
//! true contact force f_e. A disturbance of the contact (EnvironmentParams::disturbance_onset) ends
//! the response of the step it falls in; its own peak is the step's disturbance_peak_pct.
std::vector<StepMetrics> evaluate(const Scenario& scenario, const Trace& trace);

}  // namespace grindforce::sim
