// the Panda arm behind the sim-server, and the scenario's path as poses for `robot.command: pose`
#include <stdexcept>
#include <string>

#include "grindforce/runtime/loop.hpp"
#include "grindforce/runtime/sim_server.hpp"

namespace grindforce::runtime {

std::unique_ptr<SimPlant> make_panda_sim_plant(const sim::Scenario& scenario, const std::string& calibration_out);

#ifdef GRINDFORCE_WITH_MUJOCO_PLANT
#else
std::unique_ptr<SimPlant> make_panda_sim_plant(const sim::Scenario& scenario, const std::string&) {
  throw std::invalid_argument(scenario.name + ": the arm is not available to the sim-server in this build");
}

std::unique_ptr<PoseReference> make_pose_reference(const sim::Scenario& scenario) {
  throw std::invalid_argument(scenario.name + ": robot.command: pose needs an arm scenario (plant.model: panda)");
}
#endif

}  // namespace grindforce::runtime
