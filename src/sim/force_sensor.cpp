#include "grindforce/sim/force_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::sim {

namespace v = grindforce::validation;

void SensorParams::validate(std::string_view prefix) const { v::require_fields(prefix, *this, kSensorParameters); }

void require_cutoff_below_nyquist(const SensorParams& params, double ts, std::string_view prefix) {
  // only a realistic sensor's filter, when it is on
  if (params.model != SensorModelKind::realistic || params.cutoff_hz == 0.0) return;
  v::require_allowed(std::string(prefix) + ".cutoff_hz", params.cutoff_hz, ranges::open(0.0, 0.5 / ts), 0.0, 0.5 / ts,
                     "Hz");
}

void ForceSensor::configure(const SensorParams& params, double ts) {
  params.validate();
  v::require_greater("sample_time", ts, 0.0);
  require_cutoff_below_nyquist(params, ts);
  params_ = params;
  // exact first-order low-pass step, and the ADC's quantum over the full range 2*range
  alpha_ = params.cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * params.cutoff_hz * ts) : 1.0;
  quantum_ = params.bits > 0 ? 2.0 * params.range / std::ldexp(1.0, params.bits) : 0.0;
  noise_ = NormalDistribution(0.0, params.noise_std);
  reset(0);
}

void ForceSensor::reset(std::uint64_t seed, double f0) noexcept {
  rng_.seed(seed);
  noise_.reset();
  filtered_ = f0 + (params_.model == SensorModelKind::realistic ? params_.bias : 0.0);
  delay_line_.fill(quantize(filtered_));
  head_ = 0;
}

double ForceSensor::quantize(double f) const noexcept {
  // saturate at the range, then round to the nearest ADC step
  const double clipped = std::clamp(f, -params_.range, params_.range);
  return quantum_ > 0.0 ? std::round(clipped / quantum_) * quantum_ : clipped;
}

double ForceSensor::measure(double f_contact) noexcept {
  if (params_.model == SensorModelKind::ideal) return f_contact;
  // the transducer: force, bias and noise
  const double raw = f_contact + params_.bias + (params_.noise_std > 0.0 ? noise_(rng_) : 0.0);
  // the analog low-pass filter
  filtered_ += alpha_ * (raw - filtered_);
  // the ADC, then the transport delay
  const int n = params_.delay_samples;
  constexpr int size = SensorParams::kMaxDelay + 1;
  delay_line_[static_cast<std::size_t>(head_)] = quantize(filtered_);
  const double out = delay_line_[static_cast<std::size_t>((head_ - n + size) % size)];
  head_ = (head_ + 1) % size;
  return out;
}

}  // namespace grindforce::sim
