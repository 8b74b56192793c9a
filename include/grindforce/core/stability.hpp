#pragma once
//! \file stability.hpp
//! \brief Exact stability of the discrete force-control loop, the paper's Routh approximation, and
//! the stiffness margin.
//!
//! The loop: the impedance law as it runs (impedance_controller.hpp), a spring-damper contact
//! f_e = k_e x + c_e (x(k) - x(k-1))/ts held in contact, the robot's position loop (ideal, or a
//! second-order lag, after N samples of command delay) and the sensor's first-order low-pass and
//! delay, all sampled in the simulator's order. Around any equilibrium this is a linear
//! time-invariant discrete system s(k+1) = A s(k); it is stable exactly when every eigenvalue of A
//! lies inside the unit circle. The NTD is a prefilter outside the loop and does not enter A.
//! Only the states a law uses are built (CIC has no Gamma, AVIC no integral); of those, a state that
//! feeds nothing but itself (an integral with ki = 0, a derivative memory with kd = 0) is not part
//! of the loop and is removed before the eigenvalues are taken.
//! Accuracy: the matrix is balanced (a diagonal similarity of powers of two, which leaves the
//! eigenvalues exactly as they are) before its eigenvalues are taken, so that entries spanning many
//! decades (k_e up to 1e9 N/m against a target mass of 1e-3 kg) do not cost accuracy; the verdict
//! is checked against simulation at the ends of every physical range (physical_ranges.hpp). A
//! radius within 1e-3 of 1 is still a marginal verdict.
//! The law analysed is the law in contact: after the contact transition's gate has opened and a
//! guarded approach has handed over (impedance_controller.hpp), which is when the loop is closed
//! through the contact at all; free space is open loop.
//! The literal-lambda option is analysed as its linearisation at rest (dx' = 0, Gamma = 0), where
//! the adaptation has no first-order effect.

#include <array>
#include <complex>
#include <optional>

#include "grindforce/core/impedance_params.hpp"

namespace grindforce {

//! The loop around the controller, as the stability analysis sees it (`plant.*`, `sensor.*`).
//! It has no sample time of its own: the loop runs at the law's, ImpedanceParams::ts.
struct LoopPlant {
  double stiffness{2000.0};                 //!< contact stiffness k_e [N/m]; 1..1e9
  double damping{0.0};                      //!< contact damping c_e [N*s/m]; 0..1e5
  bool robot_second_order{false};           //!< robot: ideal (false) or second-order lag (true)
  double robot_natural_frequency_hz{30.0};  //!< lag natural frequency [Hz]; 0.1..1e4 (second order)
  double robot_damping_ratio{0.8};          //!< lag damping ratio [-]; 0.01..10 (second order)
  //! the lag's velocity feed-forward beta [-]; 0..10 (second order): x'' = wn^2 (u - x) + 2 zeta wn
  //! (beta u' - x'), one more state when > 0
  double robot_velocity_feedforward{0.0};
  int robot_delay_samples{0};    //!< command delay [samples]; >= 0
  double sensor_cutoff_hz{0.0};  //!< sensor low-pass cutoff [Hz]; 0 = none
  int sensor_delay_samples{0};   //!< sensor delay [samples]; >= 0
  //! the tool's mass beyond the sensor m_t [kg]; 0..100: the sensor reads f_c + m_t (x(k) - 2 x(k-1)
  //! + x(k-2)) / ts^2 (two more states when > 0)
  double tool_mass{0.0};

  //! Largest loop the analysis handles [states]: 10 for the law and the plant, plus one per sample
  //! of robot and sensor delay (so at most 30 delay samples in all), plus one for a tool mass and
  //! one for the velocity feed-forward.
  static constexpr int kMaxStates = 42;

  //! Throws std::invalid_argument naming the field (by its scenario key), the value, the allowed range
  //! and the unit (kLoopPlantParameters), or the two delays' sum beyond kMaxStates - 12.
  void validate() const;
};

//! The schema of LoopPlant, each field under the scenario key it comes from; the ranges are the
//! plant's and the sensor's (physical_ranges.hpp), the delays bounded by the analysis's size.
inline constexpr std::array<ranges::Field<LoopPlant>, 9> kLoopPlantParameters{{
    {{"plant.environment.stiffness", "N/m", ranges::within(ranges::kStiffness), "contact stiffness k_e"},
     &LoopPlant::stiffness},
    {{"plant.environment.damping", "N*s/m", ranges::within(ranges::kContactDamping), "contact damping c_e"},
     &LoopPlant::damping},
    {{"plant.robot.natural_frequency_hz", "Hz", ranges::within(ranges::kFrequency), "lag natural frequency",
      "second_order"},
     &LoopPlant::robot_natural_frequency_hz,
     nullptr,
     [](const LoopPlant& p) noexcept { return p.robot_second_order; }},
    {{"plant.robot.damping_ratio", "", ranges::within(ranges::kDampingRatio), "lag damping ratio", "second_order"},
     &LoopPlant::robot_damping_ratio,
     nullptr,
     [](const LoopPlant& p) noexcept { return p.robot_second_order; }},
    {{"plant.robot.velocity_feedforward", "", ranges::closed(0.0, 10.0), "lag's velocity feed-forward", "second_order"},
     &LoopPlant::robot_velocity_feedforward,
     nullptr,
     [](const LoopPlant& p) noexcept { return p.robot_second_order; }},
    {{"plant.robot.delay_samples", "samples", ranges::closed(0.0, LoopPlant::kMaxStates - 12.0), "command delay"},
     nullptr,
     &LoopPlant::robot_delay_samples},
    {{"sensor.cutoff_hz",
      "Hz",
      {.lo = ranges::kFrequency.lo, .hi = ranges::kFrequency.hi, .zero_off = true},
      "sensor low-pass cutoff (0: none)"},
     &LoopPlant::sensor_cutoff_hz},
    {{"sensor.delay_samples", "samples", ranges::closed(0.0, LoopPlant::kMaxStates - 12.0), "sensor delay"},
     nullptr,
     &LoopPlant::sensor_delay_samples},
    {{"plant.tool_mass", "kg", ranges::closed(0.0, 100.0), "the tool's mass beyond the sensor m_t"},
     &LoopPlant::tool_mass},
}};

//! The exact discrete verdict on one configuration.
struct StabilityVerdict {
  bool stable{false};                    //!< spectral radius < 1
  double spectral_radius{0.0};           //!< largest |eigenvalue| of the loop [-]
  int states{0};                         //!< size of the loop's state after removing non-feeding states
  std::complex<double> dominant_pole{};  //!< the eigenvalue of largest magnitude (Im >= 0)
  //! equivalent continuous damping ratio -Re(s)/|s| of the dominant pole, s = ln(z)/ts [-]
  //! (1 for a real positive pole)
  double dominant_damping_ratio{0.0};
  //! equivalent continuous natural frequency |s|/(2 pi) of the dominant pole [Hz]
  double dominant_frequency_hz{0.0};
  //! the smallest equivalent damping ratio among the oscillatory poles (complex pairs and negative
  //! real poles, which ring at half the sample rate) [-]; NaN when there are none
  double least_damping_ratio{0.0};
  //! the natural frequency of that least-damped pole [Hz]; NaN when all are real
  double least_damped_frequency_hz{0.0};
  //! time constant -ts/ln|z| of the slowest mode [s]; infinite on or outside the unit circle
  double slowest_time_constant_s{0.0};
  //! every eigenvalue of the loop, the first `states` entries valid
  std::array<std::complex<double>, LoopPlant::kMaxStates> poles{};
};

//! The exact verdict, at the law's sample time `params.ts` (the one sample time). Real-time safe
//! (fixed-size storage, no allocation, no exceptions), but it needs about 100 KB of stack for its
//! fixed-size eigen-solver: give a real-time thread that runs it at least 256 KB. The inputs must
//! have been validated. A loop larger than kMaxStates gives spectral_radius = NaN.
StabilityVerdict analyze_stability(const ImpedanceParams& params, const LoopPlant& loop) noexcept;

//! The paper's approximation (Eq. 27-31), re-derived for the law as it runs: the adaptation's sum of
//! delayed errors replaced by 1/(ts s), giving, with an ideal position loop and no contact damping,
//! `ts m s^4 + ts (b + kd k_e) s^3 + (ts kp k_e + sigma kd k_e + ts k) s^2 + (sigma kp k_e) s +
//! sigma ki k_e` (CIC: `m s^2 + b s + k + k_e`; AVIC: the cubic with kp = 1, kd = ki = 0), judged by
//! Routh's criterion. It ignores the robot's lag, every delay and the sensor.
struct RouthVerdict {
  bool stable{false};        //!< all coefficients and the first Routh column positive
  int degree{0};             //!< degree of the characteristic polynomial
  double coefficients[5]{};  //!< a_n ... a_0, highest power first
  double first_column[5]{};  //!< the Routh array's first column
};

//! The paper's Routh verdict for the parameters on contact stiffness k_e [N/m].
RouthVerdict paper_routh_verdict(const ImpedanceParams& params, double stiffness) noexcept;

//! A closed interval of contact stiffness [N/m].
struct StiffnessInterval {
  double lo{0.0};  //!< lower end [N/m]
  double hi{0.0};  //!< upper end [N/m]
};

//! The interval of k_e within [lo, hi] over which the loop is stable: the one containing the model's
//! own stiffness when that is stable, else the widest found; std::nullopt when none is. Searched on
//! a logarithmic grid of `grid` points, its ends refined by bisection to 1e-6 relative.
std::optional<StiffnessInterval> stiffness_margin(const ImpedanceParams& params, const LoopPlant& loop, double lo,
                                                  double hi, int grid = 200);

//! The largest update rate sigma in (0, params.sigma] for which the loop is stable (AVIC, DPAVIC),
//! found by bisection to 1e-6 relative; std::nullopt when even the smallest tried is unstable.
std::optional<double> largest_stable_sigma(const ImpedanceParams& params, const LoopPlant& loop);

//! The smallest damping b >= params.b for which the loop is stable, searched by doubling then
//! bisection up to min(1000 b, 2 m/ts) (beyond 2 m/ts the explicit integration itself diverges);
//! std::nullopt when none is. Assumes stability is monotone in b over that range.
std::optional<double> smallest_stable_damping(const ImpedanceParams& params, const LoopPlant& loop);

}  // namespace grindforce
