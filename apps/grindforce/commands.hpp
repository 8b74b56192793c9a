#pragma once
//! \file commands.hpp
//! \brief The grindforce subcommands: each registers its options and runs; no algorithm lives here.

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "grindforce/sim/scenario.hpp"

namespace grindforce::cli {

//! A subcommand's body; returns the process exit code.
using Command = std::function<int()>;

//! Adds `simulate` to the app and returns its body.
Command add_simulate(CLI::App& app);
//! Adds `compare` to the app and returns its body.
Command add_compare(CLI::App& app);
//! Adds `stability` to the app and returns its body.
Command add_stability(CLI::App& app);
//! Adds `plot` to the app and returns its body.
Command add_plot(CLI::App& app);
//! Adds `calibrate` (gravity and zero-drift identification, synthetic poses, pose suggestions) and returns its body.
Command add_calibrate(CLI::App& app);

//! Adds `tune` (a controller's parameters for the scenario's cell, robust over stiffness and delay) and
//! returns its body.
Command add_tune(CLI::App& app);

//! Adds `identify` (the cell's position loop, contact and sensor fitted to a trace) and returns its body.
Command add_identify(CLI::App& app);

//! Adds `study` (the laws compared over a family of cells, each tuned) and returns its body.
Command add_study(CLI::App& app);

//! Adds `params` (every parameter's unit, range, default and description, from the schema) and returns its body.
Command add_params(CLI::App& app);

//! Adds `run` (the 1 kHz loop over UDP) and returns its body.
Command add_run(CLI::App& app);
//! Adds `sim-server` (the simulated sensor and robot over UDP) and returns its body.
Command add_sim_server(CLI::App& app);
//! Adds `fault-proxy` (seeded UDP faults between `run` and the hardware) and returns its body.
Command add_fault_proxy(CLI::App& app);

//! The controller named `name` of the scenario; throws std::invalid_argument listing the ones it has.
const sim::ControllerSpec& require_controller(const sim::Scenario& scenario, const std::string& name);

//! Throws std::invalid_argument with the refusal when a controller's nominal loop is unstable.
void refuse_unstable(const sim::Scenario& scenario, const sim::ControllerSpec& controller);

//! The overrides of each `--set-file FILE`, then each `--set KEY=VALUE` (so a --set wins); throws
//! std::invalid_argument on a malformed one or an unreadable file.
std::vector<sim::Override> parse_overrides(const std::vector<std::string>& sets,
                                           const std::vector<std::string>& set_files = {});

//! Adds `--set KEY=VALUE` (described by `set_help`) and `--set-file FILE`, both repeatable, to a
//! command that reads a scenario.
void add_override_options(CLI::App* cmd, std::vector<std::string>& sets, std::vector<std::string>& set_files,
                          const std::string& set_help);

//! "A:B" as two finite numbers, or std::nullopt when it is not of that form.
std::optional<std::pair<double, double>> parse_number_pair(const std::string& text);

//! Creates `dir` (and parents) if needed; throws std::runtime_error naming it on failure.
void ensure_directory(const std::string& dir);

}  // namespace grindforce::cli
