#include "grindforce/sim/position_loop.hpp"

#include <string>

#include "grindforce/core/validation.hpp"

namespace grindforce::sim {

void PositionLoopParams::validate(std::string_view prefix) const {
  validation::require_fields(prefix, *this, kPositionLoopParameters);
}

void PositionLoop::configure(const PositionLoopParams& params, double ts) {
  params.validate();
  validation::require_greater("sample_time", ts, 0.0);
  params_ = params;
  if (params.model == PositionLoopKind::second_order) {
    lag_ = discretize_second_order_lag(params.natural_frequency_hz, params.damping_ratio, ts);
    kick_ = second_order_lag_kick(params.natural_frequency_hz, params.damping_ratio, params.velocity_feedforward);
  }
  reset(0.0);
}

void PositionLoop::reset(double x0) noexcept {
  delay_line_.fill(x0);
  head_ = 0;
  x_ = x0;
  v_ = 0.0;
  u_prev_ = x0;
}

double PositionLoop::step(double x_command) noexcept {
  // the delay line: write the new command, read the one N samples old
  const int n = params_.delay_samples;
  constexpr int size = PositionLoopParams::kMaxDelay + 1;
  delay_line_[static_cast<std::size_t>(head_)] = x_command;
  const int read = (head_ - n + size) % size;
  const double u = delay_line_[static_cast<std::size_t>(read)];
  head_ = (head_ + 1) % size;
  // the position loop
  if (params_.model == PositionLoopKind::ideal) {
    v_ = 0.0;
    x_ = u;
  } else {
    // the command's step kicks the velocity (velocity feed-forward), then the held command's exact step
    if (kick_ != 0.0) v_ += kick_ * (u - u_prev_);
    u_prev_ = u;
    const double x = lag_.phi[0][0] * x_ + lag_.phi[0][1] * v_ + lag_.gamma[0] * u;
    const double v = lag_.phi[1][0] * x_ + lag_.phi[1][1] * v_ + lag_.gamma[1] * u;
    x_ = x;
    v_ = v;
  }
  return x_;
}

}  // namespace grindforce::sim
