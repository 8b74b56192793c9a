#pragma once
//! \file fit.hpp
//! \brief Least squares of the 1-D plant's own discrete model on recorded data: the position loop,
//! the Kelvin-Voigt contact and the first-order sensor, each integer delay searched over 0..max.
//!
//! The model (the simulator's, sample by sample; docs/identify.md):
//! - position loop: x(k+1) = a1 x(k) + a2 x(k-1) + b1 u(k) + (1 - a1 - a2 - b1) u(k-1), u(k) =
//!   x_c(k - N_c): the exact zero-order-hold step of x'' = wn^2 (u - x) + 2 zeta wn (beta u' - x')
//!   in ARX form, fitted by linear least squares (Eigen) for each N_c; wn and zeta from the poles of
//!   z^2 - a1 z - a2 (z = exp(s ts)), the velocity feed-forward beta from b1 (the step response's
//!   first sample);
//! - contact: p = x - x_s, f_c = max(0, k_e p + c_e (p+(k) - p+(k-1)) / ts) while p > 0, else 0;
//! - the tool beyond the sensor: its mass m_t accelerated adds m_t x''(k) to what the sensor feels,
//!   x'' = (x(k) - 2 x(k-1) + x(k-2)) / ts^2 (an arm's tool; 0 on a bare 1-D cell);
//! - sensor: y(k) = (1 - alpha) y(k-1) + alpha (f_c(k - N_s) + m_t x''(k - N_s) + bias) + alpha n(k - N_s),
//!   alpha = 1 - exp(-2 pi f_s ts): fitted in its one-step prediction error (white: alpha n) by Eigen's
//!   Levenberg-Marquardt over (alpha, k_e, c_e, x_s, bias, m_t) for each N_s, started from linear
//!   least squares on a grid of x_s.
//! Each value's 95 % interval is +-1.96 standard errors from the Jacobian and the residual variance
//! (the delta method through the maps to wn, zeta and f_s); a delay's interval holds every delay
//! whose fit the data cannot reject at 95 % (likelihood ratio, chi^2_1 = 3.84).

#include <string>
#include <vector>

#include "grindforce/identify/identification_data.hpp"

namespace grindforce::identify {

//! How the fit runs.
struct FitOptions {
  int max_delay{8};               //!< largest command and sensor delay searched [samples]; 0..64
  double contact_threshold{0.0};  //!< force over the rest level that is contact [N]; 0: 8 sigma, >= 0.05 N
  std::size_t min_samples{200};   //!< fewest samples in all; >= 10
  std::size_t min_free{100};      //!< fewest free-space samples for the position loop; >= 10
  std::size_t min_contact{100};   //!< fewest samples in contact; >= 10
  double min_excitation{1e-5};    //!< least span of x_command in free space [m]; > 0

  //! Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

//! One identified value and its 95 % interval.
struct Estimate {
  double value{0.0};  //!< the least-squares estimate
  double lo{0.0};     //!< the interval's low end
  double hi{0.0};     //!< the interval's high end

  //! True when `truth` lies in [lo, hi].
  bool covers(double truth) const noexcept { return truth >= lo && truth <= hi; }
};

//! An identified integer delay and the delays the data cannot tell from it.
struct DelayEstimate {
  int value{0};  //!< the delay of the least residual [samples]
  int lo{0};     //!< the smallest delay not rejected at 95 % [samples]
  int hi{0};     //!< the largest [samples]
};

//! The identified cell.
struct IdentifiedCell {
  double sample_time{0.001};       //!< the data's period ts [s]
  double x_start{0.0};             //!< the position at the first sample [m]
  Estimate natural_frequency_hz;   //!< position-loop natural frequency [Hz]
  Estimate damping_ratio;          //!< position-loop damping ratio [-]
  Estimate velocity_feedforward;   //!< position-loop velocity feed-forward beta [-]
  DelayEstimate command_delay;     //!< command delay of the position loop [samples]
  Estimate contact_stiffness;      //!< contact stiffness k_e [N/m]
  Estimate contact_damping;        //!< contact damping c_e [N*s/m]
  Estimate surface_position;       //!< the surface x_s in the data's frame [m]
  Estimate gap;                    //!< x_s - x_start: the free distance from the start [m]
  Estimate sensor_cutoff_hz;       //!< sensor low-pass cutoff [Hz]
  DelayEstimate sensor_delay;      //!< sensor transport delay [samples]
  Estimate noise_std;              //!< sensor noise before the filter, sensor.noise_std's [N]
  Estimate bias;                   //!< sensor bias [N]
  Estimate tool_mass;              //!< the tool's mass beyond the sensor m_t [kg]
  double position_rms{0.0};        //!< the position loop's one-step residual RMS [m]
  double force_rms{0.0};           //!< the sensor's one-step residual RMS [N]
  std::size_t samples{0};          //!< samples in the data
  std::size_t free_samples{0};     //!< samples the position loop was fitted on
  std::size_t contact_samples{0};  //!< samples in contact
  std::string source;              //!< the data's source
  double seconds{0.0};             //!< the fit's wall-clock time [s]
};

//! Fits the model to `data`. Throws std::invalid_argument, saying what is missing and what would
//! identify it, when the data cannot identify the cell: too few samples, no excitation in free
//! space, never in contact, a fit the data leaves singular or a position loop whose poles are not
//! those of a stable second-order lag.
IdentifiedCell fit_cell(const IdentificationData& data, const FitOptions& options = {});

//! The model's response to the data's commands, noiseless, for the plots: the position loop driven
//! by x_command, the contact and the sensor by the measured position.
struct ModelResponse {
  std::vector<double> x_model;  //!< the identified position loop's position [m]
  std::vector<double> f_model;  //!< the identified contact and sensor's reading [N]
};

//! Runs the identified cell (through the simulator's own classes) on the data's commands.
ModelResponse model_response(const IdentifiedCell& cell, const IdentificationData& data);

}  // namespace grindforce::identify
