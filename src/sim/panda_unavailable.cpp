// built without MuJoCo: the arm is not available, and the plant says so before it is built
#include <stdexcept>

#include "grindforce/sim/panda_plant.hpp"

namespace grindforce::sim {

bool panda_available() noexcept { return false; }

// the arm is never built, but its owners' destructors name it
struct PandaArm::Impl {};
PandaArm::~PandaArm() = default;

PandaPlant::PandaPlant(const Scenario&) {
  throw std::invalid_argument("plant.model: panda needs grindforce built with MuJoCo (GRINDFORCE_WITH_MUJOCO)");
}
PandaPlant::~PandaPlant() = default;
void PandaPlant::reset() noexcept {}
void PandaPlant::step_axis(double, PandaPlantSample&) noexcept {}
void PandaPlant::step_pose(const Eigen::Vector3d&, const Eigen::Quaterniond&, PandaPlantSample&) noexcept {}
void PandaPlant::command_pose(double, double, Eigen::Vector3d&, Eigen::Quaterniond&) const noexcept {}
GravityIdentification PandaPlant::calibrate(std::uint64_t) { return {}; }

std::unique_ptr<Plant> make_panda_plant(const Scenario& scenario) {
  throw std::invalid_argument(scenario.name +
                              ": plant.model: panda needs grindforce built with MuJoCo (GRINDFORCE_WITH_MUJOCO)");
}

}  // namespace grindforce::sim
