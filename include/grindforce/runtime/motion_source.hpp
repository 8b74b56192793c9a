#pragma once
//! \file motion_source.hpp
//! \brief A cycle's command from something other than the force law: an identification experiment,
//! a scripted motion. The supervisor checks and shapes it as it does the law's.

#include <cstdint>

namespace grindforce::runtime {

//! One cycle's command from a MotionSource.
struct MotionCommand {
  double x_command{0.0};  //!< the position to command along the force axis, pressing-positive [m]
  std::uint8_t phase{0};  //!< the source's phase, logged in the trace's `phase` column (TraceWriter's names)
  bool done{false};       //!< the source has finished: the loop ends after this cycle
};

//! A source of commands that replaces the force law in RuntimeLoop::cycle(); step() is called
//! once per cycle and must be real-time safe (no allocation, no lock, no I/O, no exception).
class MotionSource {
 public:
  //! Releases the source.
  virtual ~MotionSource() = default;
  //! The command of the cycle at time `t` [s] from the pressing force measured in it [N] (NaN when
  //! none could be had) and the robot's last reported position [m].
  virtual MotionCommand step(double t, double f_measured, double x_measured) noexcept = 0;
};

}  // namespace grindforce::runtime
