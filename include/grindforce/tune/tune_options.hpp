#pragma once
//! \file tune_options.hpp
//! \brief What `grindforce tune` searches for: the cost's weights, the robustness ranges, the budget.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace grindforce::tune {

//! Weights of the terms of a candidate's cost on one plant. The cost of a candidate is the worst
//! (largest) over the robustness plants of
//! `overshoot * overshoot_pct + band * (max_error / band_N)^2 + settling * t_settle
//!  + rms * rms_error / band_N + ise * ISE`,
//! all taken on the true contact force f_e of the scenario's first desired-force step (the
//! scenario's metrics: its band and its steady window). A run that never settles counts the whole
//! window as its settling time, plus one second.
struct CostWeights {
  double overshoot{1.0};  //!< per percent of overshoot [1/%]; >= 0
  double band{2.0};       //!< per (steady max |f_e - f_d| / band)^2 [-]; >= 0; 2: at the band's edge = 2 % overshoot
  double settling{1.0};   //!< per second of settling time into the band [1/s]; >= 0
  double rms{1.0};        //!< per band of steady RMS error [-]; >= 0
  double ise{0.0};        //!< per N^2*s of integral squared error from the step to the end [1/(N^2*s)]; >= 0

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range; also when
  //! every weight is 0.
  void validate(std::string_view prefix = "weights") const;
};

//! Options of one tuning run.
struct TuneOptions {
  std::string controller;  //!< the scenario's controller to tune (its law and its start values)
  //! the parameters searched, by their scenario keys (m, b, sigma, kp, kd, ki, r, h,
  //! feedforward_compliance, contact_threshold), each at most once; empty: every one the law reads
  std::vector<std::string> parameters;
  double stiffness_lo_factor{1.0 / 3.0};  //!< the robust range's low end, times the scenario's k_e [-]; 0 < lo <= 1
  double stiffness_hi_factor{3.0};        //!< the robust range's high end, times the scenario's k_e [-]; >= 1
  int delay_lo{-1};  //!< the robust range's smallest command delay [samples]; -1: the scenario's minus one (>= 0)
  int delay_hi{-1};  //!< the robust range's largest command delay [samples]; -1: the scenario's plus one
  //! required margin: spectral radius <= 1 - margin at every plant of the ranges [-]; 0..0.5. The
  //! default 1e-5 at a 1 kHz sample: every mode of the loop decays with a time constant under 100 s.
  //! The adaptation's integral is a slow mode by design (the paper's 6.1 DPAVIC set: 400 s), so a
  //! margin of 1e-3 would demand a 1 s one and reject every adaptive set of the paper
  double stability_margin{1e-5};
  int stiffness_points{7};  //!< stiffnesses checked by the verdict, log-spaced over the range; 2..101
  CostWeights weights{};    //!< the cost's weights
  //! reject a candidate that settles later than the scenario's own parameters on the nominal plant
  //! (when those settle at all): the tuned set is never slower than the one it replaces
  bool no_slower_than_start{true};
  //! reject a candidate whose compensation displacement |dx| exceeds this on any robust plant [m],
  //! as the runtime's supervisor would fault it (give the cell's `safety.displacement_limit`); 0: none
  double displacement_limit{0.0};
  //! likewise for |d dx/dt| [m/s] (the cell's `safety.displacement_rate_limit`: a set that
  //! approaches the surface faster than the runtime allows is no set to run); 0: none
  double displacement_rate_limit{0.0};
  //! candidates evaluated at most (deterministic for a seed); 0: 1500 on the 1-D plant, 200 on the arm;
  //! else 10..10^7
  int evaluations{0};
  double budget_s{0.0};   //!< wall-clock budget [s]; 0: none. Stopping on it keeps the best so far
  int jobs{0};            //!< worker threads; 0: every core. The result does not depend on it
  std::uint64_t seed{1};  //!< seed of the initial sample and the starts of the local searches

  //! Throws std::invalid_argument naming the field, the value and the allowed range (and a
  //! parameter named twice).
  void validate() const;
};

}  // namespace grindforce::tune
