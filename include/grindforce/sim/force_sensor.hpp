#pragma once
//! \file force_sensor.hpp
//! \brief The simulated force sensor along the pressing axis: ideal, or a realistic chain.
//!
//! The realistic chain, in the order a strain-gauge sensor read through an analog module sees it:
//! contact force + bias + Gaussian noise -> first-order low-pass (the analog filter) -> 16-bit
//! quantisation over +-range, saturating at the range (the ADC) -> delay of N samples (transport).

#include <array>
#include <cstdint>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/core/random.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce::sim {

//! Which sensor model measures the contact force.
enum class SensorModelKind : std::uint8_t {
  ideal,      //!< f_m = f_e
  realistic,  //!< bias, noise, low-pass, quantisation, delay
};

//! Parameters of the simulated sensor (`sensor.*`).
struct SensorParams {
  SensorModelKind model{SensorModelKind::ideal};  //!< ideal or realistic
  double noise_std{0.0};                          //!< standard deviation of the Gaussian noise [N]; 0..range
  double bias{0.0};                               //!< constant offset (zero drift) [N]; -range..range
  int bits{16};                                   //!< ADC resolution [bits]; 0 disables quantisation, else 4..24
  double range{200.0};                            //!< measuring range +-range [N]; 1e-3..1e5
  double cutoff_hz{0.0};                          //!< low-pass cutoff [Hz]; 0 disables the filter, else 0.1..1e4
  int delay_samples{0};                           //!< transport delay [samples]; 0..kMaxDelay
  SensorGravityParams gravity{};  //!< the tool's weight and drift as it tilts (`sensor.gravity.*`); off by default

  static constexpr int kMaxDelay = 64;  //!< largest supported delay [samples]

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "sensor") const;
};

//! The schema of `sensor.*`'s numbers: what validate() checks and docs/parameters.md lists. The
//! range comes first: the noise and the bias are bounded by it.
inline constexpr std::array<ranges::Field<SensorParams>, 6> kSensorParameters{{
    {{"range", "N", ranges::within(ranges::kSensorRange), "measuring range +-range"}, &SensorParams::range},
    {{"noise_std", "N", {.lo = 0.0, .hi_ref = "range"}, "standard deviation of the Gaussian noise", "realistic"},
     &SensorParams::noise_std},
    {{"bias", "N", {.lo_ref = "-range", .hi_ref = "range"}, "constant offset (zero drift)", "realistic"},
     &SensorParams::bias},
    {{"bits", "bit", {.lo = 4.0, .hi = 24.0, .zero_off = true}, "ADC resolution (0: no quantisation)", "realistic"},
     nullptr,
     &SensorParams::bits},
    {{"cutoff_hz",
      "Hz",
      {.lo = ranges::kFrequency.lo, .hi = ranges::kFrequency.hi, .zero_off = true},
      "low-pass cutoff (0: no filter), below the Nyquist frequency 0.5 / sample_time",
      "realistic"},
     &SensorParams::cutoff_hz},
    {{"delay_samples", "samples", ranges::closed(0.0, SensorParams::kMaxDelay), "transport delay", "realistic"},
     nullptr,
     &SensorParams::delay_samples},
}};

//! The rule of kSensorParameters' `cutoff_hz` that needs the sample time ts [s]: a realistic sensor's
//! filter, when on, lies below the Nyquist frequency 0.5 / ts [Hz]; throws std::invalid_argument
//! naming `prefix.cutoff_hz`, the value, the range and the unit.
void require_cutoff_below_nyquist(const SensorParams& params, double ts, std::string_view prefix = "sensor");

//! The sensor; measure() is real-time safe and deterministic for a given seed.
class ForceSensor {
 public:
  //! Validates and stores the parameters and precomputes the filter; throws on bad params.
  void configure(const SensorParams& params, double ts);
  //! Restarts the noise sequence from `seed` and fills filter and delay line with `f0` [N].
  void reset(std::uint64_t seed, double f0 = 0.0) noexcept;
  //! The measurement f_m(k) [N] of the contact force f_e(k) [N].
  double measure(double f_contact) noexcept;

 private:
  double quantize(double f) const noexcept;

  SensorParams params_{};
  double alpha_{1.0};    // low-pass gain per sample, 1 = no filter
  double quantum_{0.0};  // ADC step [N], 0 = no quantisation
  double filtered_{0.0};
  std::array<double, SensorParams::kMaxDelay + 1> delay_line_{};
  int head_{0};
  RandomEngine rng_{};
  NormalDistribution noise_{};
};

}  // namespace grindforce::sim
