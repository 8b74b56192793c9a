#pragma once
//! \file pose_reference.hpp
//! \brief The TCP pose a command along the force axis means (CommandMode::pose).
//!
//! The runtime does not know the path: whoever starts it supplies one (the simulator's arm scenario
//! does, through simserver/scenario_runtime.hpp; a cell supplies its own).

#include <Eigen/Geometry>

namespace grindforce::runtime {

//! The TCP pose that a command along the force axis means at time t (CommandMode::pose).
class PoseReference {
 public:
  //! Releases the reference.
  virtual ~PoseReference() = default;
  //! The pose for `x_command` [m] at `t` [s]; real-time safe.
  virtual void pose(double t, double x_command, Eigen::Vector3d& position,
                    Eigen::Quaterniond& orientation) const noexcept = 0;
};

}  // namespace grindforce::runtime
