#pragma once
//! \file runtime_params.hpp
//! \brief What the runtime controls with: the law, the desired force and where the tool starts.
//!
//! The runtime's own parameters, independent of the simulator: a real cell writes them in the
//! runtime config's `control:` section; `grindforce run` builds them from a scenario's controller
//! when the config names a scenario instead (simserver/scenario_runtime.hpp).

#include <string>
#include <string_view>

#include "grindforce/core/force_profile.hpp"
#include "grindforce/core/impedance_params.hpp"

namespace grindforce::runtime {

//! The law, the force profile and the start position of a run.
struct RuntimeParams {
  std::string name{"config"};        //!< what runs, in messages: the scenario's name, or "config"
  std::string controller{"dpavic"};  //!< the controller's name, in messages
  ImpedanceParams law{};             //!< the law; law.ts is the loop's period [s]
  ForceProfile force{};              //!< the desired force over time [N]
  double x_start{0.0};               //!< start position along the force axis, pressing-positive, 0 on the surface [m]

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "control") const;
};

}  // namespace grindforce::runtime
