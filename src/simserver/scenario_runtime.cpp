#include "grindforce/simserver/scenario_runtime.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

#include "grindforce/sim/panda_arm.hpp"
#include "grindforce/sim/plant.hpp"

namespace grindforce::simserver {
namespace {

// the arm's path: its plant's command_pose, on a plant built for it alone
class PlantPathReference final : public runtime::PoseReference {
 public:
  // builds the plant (for the arm, MuJoCo) only to know the path and the start orientation
  explicit PlantPathReference(const sim::Scenario& scenario) : plant_(sim::make_plant(scenario)) {}
  void pose(double t, double x_command, Eigen::Vector3d& p, Eigen::Quaterniond& q) const noexcept override {
    plant_->command_pose(t, x_command, p, q);
  }

 private:
  std::unique_ptr<sim::Plant> plant_;
};

}  // namespace

runtime::RuntimeParams runtime_params(const sim::Scenario& scenario, std::string_view controller) {
  // the controller by name, at the scenario's one sample time
  const sim::ControllerSpec* spec = scenario.find_controller(controller);
  if (spec == nullptr)
    throw std::invalid_argument(fmt::format("scenario {} has no controller '{}'", scenario.name, controller));
  runtime::RuntimeParams r;
  r.name = scenario.name;
  r.controller = spec->name;
  r.law = spec->params;
  r.law.ts = scenario.sample_time;
  r.force = scenario.force;
  r.x_start = scenario.x_start();
  return r;
}

std::unique_ptr<runtime::PoseReference> make_pose_reference(const sim::Scenario& scenario) {
  const sim::PlantTraits& traits = sim::plant_traits(scenario.plant.model);
  if (!traits.arm)
    throw std::invalid_argument(
        fmt::format("{}: robot.command: pose needs an arm scenario (plant.model: panda); the {} has no pose",
                    scenario.name, traits.title));
  if (!sim::panda_available())
    throw std::invalid_argument(scenario.name + ": robot.command: pose needs grindforce built with MuJoCo");
  return std::make_unique<PlantPathReference>(scenario);
}

}  // namespace grindforce::simserver
