#pragma once
//! \file scenario_runtime.hpp
//! \brief A scenario as the runtime's input: its controller as RuntimeParams, its path as poses.
//!
//! The bridge between the simulator's scenarios and the runtime, which knows neither: `grindforce
//! run` uses it when the config names a scenario rather than a `control:` section.

#include <memory>
#include <string_view>

#include "grindforce/runtime/pose_reference.hpp"
#include "grindforce/runtime/runtime_params.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::simserver {

//! The scenario's controller `controller` (its law at the scenario's sample time), force profile
//! and start position (-gap); throws std::invalid_argument when the scenario has no such controller.
runtime::RuntimeParams runtime_params(const sim::Scenario& scenario, std::string_view controller);

//! The scenario's path as TCP poses (the arm's workpiece, the tool axis along the surface normal);
//! throws std::invalid_argument for a 1-D scenario, which has no pose, or a build without MuJoCo.
std::unique_ptr<runtime::PoseReference> make_pose_reference(const sim::Scenario& scenario);

}  // namespace grindforce::simserver
