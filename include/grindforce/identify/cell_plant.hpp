#pragma once
//! \file cell_plant.hpp
//! \brief The identified cell as the simulator's 1-D plant parameters, each value within the
//! scenario's ranges.

#include <string>
#include <vector>

#include "grindforce/identify/fit.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/position_loop.hpp"

namespace grindforce::identify {

//! The simulator's parameters of an identified cell.
struct CellPlant {
  sim::PositionLoopParams robot{};       //!< second-order position loop with the command delay
  sim::EnvironmentParams environment{};  //!< the contact on a flat surface at 0
  sim::SensorParams sensor{};            //!< realistic sensor: 16 bits over +-200 N, cutoff, delay, noise, bias
  double gap{0.0};                       //!< the surface's distance from the start [m]; >= 0
  double tool_mass{0.0};                 //!< the tool's mass beyond the sensor m_t [kg]; >= 0
  std::vector<std::string> clamped;      //!< each value moved into its range, said as "key: from -> to"
};

//! The cell's plant: a negative damping or gap becomes 0, a cutoff at or above Nyquist (0.5 / ts)
//! no filter, a damping ratio or natural frequency out of the position loop's range its nearest
//! end; each such change is listed in `clamped`. A tool mass or a velocity feed-forward whose 95 %
//! interval holds 0 is 0 (the data cannot tell it from none, and the twin keeps no term it cannot
//! support), not listed.
CellPlant cell_plant(const IdentifiedCell& cell);

}  // namespace grindforce::identify
