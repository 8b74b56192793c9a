#include "grindforce/core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "grindforce/core/validation.hpp"

namespace grindforce {

void MetricsOptions::validate() const {
  validation::require_greater("metrics.band", band, 0.0);
  if (!std::isnan(steady_after)) validation::require_at_least("metrics.steady_after", steady_after, 0.0);
}

StepMetrics measure_step(std::span<const double> t, std::span<const double> f, double step_time, double window_end,
                         double f_initial, double f_desired, const MetricsOptions& options,
                         double disturbance_start) noexcept {
  StepMetrics m;
  m.step_time = step_time;
  m.window_end = window_end;
  m.f_initial = f_initial;
  m.f_desired = f_desired;
  const std::size_t n = std::min(t.size(), f.size());

  // the step's window [first, last)
  std::size_t first = 0;
  while (first < n && t[first] < step_time) ++first;
  std::size_t last = first;
  while (last < n && t[last] < window_end) ++last;
  if (first == last) return m;

  // the step's response ends where a disturbance inside the window begins
  const bool disturbed = disturbance_start > step_time && disturbance_start < window_end;
  std::size_t onset = last;
  if (disturbed) {
    m.disturbance_start = disturbance_start;
    onset = first;
    while (onset < last && t[onset] < disturbance_start) ++onset;
  }

  // peak in the step's direction, and the overshoot relative to the desired force, before and after
  const double dir = f_desired >= f_initial ? 1.0 : -1.0;
  const double span = f_desired - f_initial;
  const auto peak_over = [&](std::size_t from, std::size_t to) {
    double peak = f[from];
    for (std::size_t i = from; i < to; ++i) peak = dir > 0 ? std::max(peak, f[i]) : std::min(peak, f[i]);
    return peak;
  };
  const auto overshoot_of = [&](double peak) {
    return span != 0.0 ? std::max(0.0, (peak - f_desired) / span) * 100.0 : 0.0;
  };
  m.peak = peak_over(first, std::max(onset, first + 1));
  m.overshoot_pct = overshoot_of(m.peak);
  if (disturbed && onset < last) m.disturbance_peak_pct = overshoot_of(peak_over(onset, last));

  // settling: the sample after the last one outside the band (a non-finite sample is outside)
  std::size_t settle = first;
  for (std::size_t i = last; i-- > first;) {
    if (!(std::abs(f[i] - f_desired) <= options.band)) {
      settle = i + 1;
      break;
    }
  }
  m.settled = settle < last;
  if (m.settled) m.settling_time = t[settle] - step_time;

  // the steady window: stated, or from settling, or (never settled) the whole window
  std::size_t steady = first;
  if (!std::isnan(options.steady_after)) {
    while (steady < last && t[steady] < step_time + options.steady_after) ++steady;
  } else if (m.settled) {
    steady = settle;
  }
  // a stated window that starts after the step's window has no samples: no error figures
  if (steady == last) {
    m.steady_start = step_time + options.steady_after;
    m.max_abs_error = m.rms_error = m.mean_error = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  m.steady_start = t[steady];

  // error statistics over the steady window
  // (a non-finite sample makes every figure NaN rather than vanish from the maximum)
  double max_abs = 0.0, sum = 0.0, sum_sq = 0.0;
  for (std::size_t i = steady; i < last; ++i) {
    const double e = f[i] - f_desired;
    max_abs = std::isfinite(e) ? std::max(max_abs, std::abs(e)) : std::numeric_limits<double>::quiet_NaN();
    sum += e;
    sum_sq += e * e;
  }
  const double count = static_cast<double>(last - steady);
  m.steady_samples = last - steady;
  m.max_abs_error = max_abs;
  m.mean_error = sum / count;
  m.rms_error = std::sqrt(sum_sq / count);
  return m;
}

}  // namespace grindforce
