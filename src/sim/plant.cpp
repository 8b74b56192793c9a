#include "grindforce/sim/plant.hpp"

#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"

namespace grindforce::sim {

bool Plant::command_pose(double, double, Eigen::Vector3d&, Eigen::Quaterniond&) const noexcept { return false; }

void Plant::begin_trace(Trace& trace, std::size_t) const { trace.arm.clear(); }

void Plant::record(Trace&, std::size_t) const noexcept {}

void Plant::end_trace(Trace& trace) const noexcept { trace.saturations = 0; }

std::unique_ptr<Plant> make_plant(const Scenario& scenario) {
  // the row's maker
  return plant_traits(scenario.plant.model).make(scenario);
}

}  // namespace grindforce::sim
