#pragma once
//! \file cell_output.hpp
//! \brief What `grindforce identify` writes: the identified cell as a scenario (cell.yaml), every
//! value with its 95 % interval (identify.json, identify.md), and the measured-against-model data.

#include <string>

#include "grindforce/identify/fit.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::identify {

//! The identified cell as a scenario that sim::load_scenario reads: the 1-D plant (second-order
//! position loop, flat surface at the gap, realistic 16-bit sensor of +-200 N), 5 N for 10 s, the
//! paper's DPAVIC set of Section 6.1 as the controller tune starts from, and an `identified:`
//! section with the contact stiffness's 95 % interval and the command delays the data cannot
//! reject (tune's default ranges). Values out of the scenario's ranges are clamped into them
//! (a negative damping estimate to 0, a cutoff at or above Nyquist to no filter) and said so in a
//! comment. `name` is the scenario's name.
std::string cell_yaml(const IdentifiedCell& cell, const std::string& name);

//! The scenario cell_yaml() writes, parsed (sim::parse_scenario).
sim::Scenario cell_scenario(const IdentifiedCell& cell, const std::string& name);

//! Every value with its interval, the residuals and the counts as JSON.
std::string identify_json(const IdentifiedCell& cell);

//! A readable Markdown table of the same.
std::string identify_md(const IdentifiedCell& cell);

//! The data and the model side by side, for the figures: `t,phase,x_command,x_measured,x_model,
//! f_measured,f_model` (phase as its index 0..4, rest..retract).
std::string model_csv(const IdentificationData& data, const ModelResponse& model);

}  // namespace grindforce::identify
