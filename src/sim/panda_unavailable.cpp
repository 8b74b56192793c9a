// built without MuJoCo: the arm is not available, and the plant says so before it is built
#include <stdexcept>

#include "grindforce/sim/panda_arm.hpp"

namespace grindforce::sim {

bool panda_available() noexcept { return false; }

// the arm is never built, but its owner's destructor names it
struct PandaArm::Impl {};
PandaArm::~PandaArm() = default;

PandaRun::PandaRun(const Scenario& scenario, const ImpedanceParams& params) : scenario_(scenario), params_(params) {
  throw std::invalid_argument("plant.model: panda needs grindforce built with MuJoCo (GRINDFORCE_WITH_MUJOCO)");
}

PandaRun::~PandaRun() = default;

void PandaRun::run(Trace&) {}

}  // namespace grindforce::sim
