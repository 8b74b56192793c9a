// built without MuJoCo: the arm is not available, and the plant says so before it is built
#include <stdexcept>

#include "grindforce/sim/panda_plant.hpp"
#include "grindforce/sim/panda_run.hpp"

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

PandaRun::PandaRun(const Scenario& scenario, const ImpedanceParams& params) : scenario_(scenario), params_(params) {
  throw std::invalid_argument("plant.model: panda needs grindforce built with MuJoCo (GRINDFORCE_WITH_MUJOCO)");
}
PandaRun::~PandaRun() = default;
const Workpiece& PandaRun::workpiece() const noexcept {
  static const Workpiece none{};
  return none;
}
void PandaRun::run(Trace&) {}

}  // namespace grindforce::sim
