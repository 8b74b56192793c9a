#pragma once
//! \file position_loop.hpp
//! \brief The 1-D robot position loop: ideal, or a second-order lag (with an optional velocity
//! feed-forward of the command), plus a transport delay.

#include <array>
#include <cstdint>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/core/second_order_lag.hpp"

namespace grindforce::sim {

//! Which position-loop model the robot follows.
enum class PositionLoopKind : std::uint8_t {
  ideal,  //!< x(k+1) = x_c(k - N)
  //! x'' = wn^2 (u - x) + 2 zeta wn (beta u' - x'), u = x_c(k - N) held over each sample, exact step;
  //! the held command's rate is an impulse at each sample, so beta kicks the velocity by 2 zeta wn
  //! beta (u(k) - u(k-1)) there
  second_order,
};

//! Parameters of the robot's position loop along the pressing axis.
struct PositionLoopParams {
  PositionLoopKind model{PositionLoopKind::ideal};  //!< ideal or second_order
  double natural_frequency_hz{30.0};                //!< position-loop natural frequency [Hz]; 0.1..1e4 (second_order)
  double damping_ratio{0.8};                        //!< position-loop damping ratio [-]; 0.01..10 (second_order)
  int delay_samples{0};                             //!< transport delay of the command [samples]; 0..kMaxDelay
  //! the share beta of the loop's damping that acts on the command's rate [-]; 0..10 (second_order):
  //! 0 damps the measured velocity alone, 1 the error's (a PD on the error, as an arm's joint
  //! controller with velocity feed-forward)
  double velocity_feedforward{0.0};

  static constexpr int kMaxDelay = 64;  //!< largest supported delay [samples]

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "plant.robot") const;
};

//! The schema of `plant.robot.*`'s numbers: what validate() checks and docs/parameters.md lists.
inline constexpr std::array<ranges::Field<PositionLoopParams>, 4> kPositionLoopParameters{{
    {{"natural_frequency_hz", "Hz", ranges::within(ranges::kFrequency), "position-loop natural frequency",
      "second_order"},
     &PositionLoopParams::natural_frequency_hz,
     nullptr,
     [](const PositionLoopParams& p) noexcept { return p.model == PositionLoopKind::second_order; }},
    {{"damping_ratio", "", ranges::within(ranges::kDampingRatio), "position-loop damping ratio", "second_order"},
     &PositionLoopParams::damping_ratio,
     nullptr,
     [](const PositionLoopParams& p) noexcept { return p.model == PositionLoopKind::second_order; }},
    {{"velocity_feedforward", "", ranges::closed(0.0, 10.0),
      "share of the loop's damping on the command's rate: x'' = wn^2 (u - x) + 2 zeta wn (beta u' - x')", "second_order"},
     &PositionLoopParams::velocity_feedforward,
     nullptr,
     [](const PositionLoopParams& p) noexcept { return p.model == PositionLoopKind::second_order; }},
    {{"delay_samples", "samples", ranges::closed(0.0, PositionLoopParams::kMaxDelay), "transport delay of the command"},
     nullptr,
     &PositionLoopParams::delay_samples},
}};

//! The robot's position loop driven by commanded positions; real-time safe after configure().
class PositionLoop {
 public:
  //! Validates and stores the parameters and precomputes the discrete step; throws on bad params.
  void configure(const PositionLoopParams& params, double ts);
  //! Puts the robot at rest at `x0` [m], with the delay line full of `x0`.
  void reset(double x0) noexcept;
  //! Applies command x_c(k) [m] and returns the position x(k+1) [m].
  double step(double x_command) noexcept;
  //! Current position [m].
  double position() const noexcept { return x_; }

 private:
  PositionLoopParams params_{};
  SecondOrderLagStep lag_{};  // zero-order-hold step of (x, v)
  double kick_{0.0};          // the velocity's jump per metre of command step, 2 zeta wn beta [1/s]
  double u_prev_{0.0};        // the command the loop applied the sample before [m]
  std::array<double, PositionLoopParams::kMaxDelay + 1> delay_line_{};
  int head_{0};
  double x_{0.0};
  double v_{0.0};
};

}  // namespace grindforce::sim
