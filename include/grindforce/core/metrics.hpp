#pragma once
//! \file metrics.hpp
//! \brief Step-response metrics as the spec defines them (docs/control-law.md, "Metrics").

#include <cmath>
#include <limits>
#include <span>

namespace grindforce {

//! How a step response is measured.
struct MetricsOptions {
  double band{0.2};  //!< settling band around the desired force, +-band [N]; > 0
  //! Start of the steady window, in seconds after the step. NaN (the default) means "from the
  //! settling time"; if the response never settles, the whole step window is used.
  double steady_after{std::numeric_limits<double>::quiet_NaN()};

  //! Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

//! Metrics of one step of the desired force, from f_initial to f_desired.
struct StepMetrics {
  double step_time{0.0};   //!< time of the step [s]
  double window_end{0.0};  //!< end of the step's window (next step or end of run) [s]
  double f_initial{0.0};   //!< desired force before the step [N]
  double f_desired{0.0};   //!< desired force after the step [N]
  //! time a disturbance of the plant begins inside the window [s]; NaN if none does. The step's
  //! response (peak, overshoot) is taken before it, the disturbance's peak after it.
  double disturbance_start{std::numeric_limits<double>::quiet_NaN()};
  double peak{0.0};           //!< extreme force in the step's direction before a disturbance starts [N]
  double overshoot_pct{0.0};  //!< max(0, (peak - f_d)/(f_d - f_0)) * 100 [%]
  //! the same figure over [disturbance_start, window_end): how far the disturbance drove the force
  //! past f_d in the step's direction [%]; NaN without a disturbance in the window
  double disturbance_peak_pct{std::numeric_limits<double>::quiet_NaN()};
  bool settled{false};  //!< the force ends the window inside the band
  //! time from the step after which |f - f_d| stays within the band [s]; NaN if never
  double settling_time{std::numeric_limits<double>::quiet_NaN()};
  double steady_start{0.0};       //!< start of the window the errors below are taken over [s]
  double max_abs_error{0.0};      //!< max |f - f_d| over the steady window [N]
  double rms_error{0.0};          //!< RMS of f - f_d over the steady window [N]
  double mean_error{0.0};         //!< mean of f - f_d over the steady window [N]
  std::size_t steady_samples{0};  //!< number of samples in the steady window

  //! A disturbance began inside the step's window (disturbance_start is set).
  bool disturbed() const noexcept { return !std::isnan(disturbance_start); }
};

//! Measures one step. `t` and `f` are equally long sample series (time [s], force [N]); the step's
//! window is the samples with step_time <= t < window_end. Returns zeros for an empty window.
//!
//! `disturbance_start` [s] is when a disturbance of the plant (a stiffness change over time or at a
//! place) begins. Inside the window (step_time < disturbance_start < window_end) it ends the part the
//! overshoot is taken over: the overshoot is the step's response, the paper's "force overshoot
//! [that] occurs when the robot end effector touches the workpiece", and what the disturbance does
//! afterwards is reported apart (disturbance_peak_pct) and bounded by the band over the steady window,
//! which still runs to window_end. Outside the window (the default, +infinity) it changes nothing.
StepMetrics measure_step(std::span<const double> t, std::span<const double> f, double step_time, double window_end,
                         double f_initial, double f_desired, const MetricsOptions& options = {},
                         double disturbance_start = std::numeric_limits<double>::infinity()) noexcept;

}  // namespace grindforce
