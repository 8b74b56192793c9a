// grindforce: constant-force control for grinding robots, from the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"grindforce: constant-force control (CIC, AVIC, DPAVIC) for grinding robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grindforce 0.1.0");

  // every subcommand registers itself and hands back its body
  const auto simulate = grindforce::cli::add_simulate(app);
  const auto compare = grindforce::cli::add_compare(app);
  const auto stability = grindforce::cli::add_stability(app);
  const auto plot = grindforce::cli::add_plot(app);
  const auto calibrate = grindforce::cli::add_calibrate(app);
  const auto tune = grindforce::cli::add_tune(app);
  const auto identify = grindforce::cli::add_identify(app);
  const auto run = grindforce::cli::add_run(app);
  const auto sim_server = grindforce::cli::add_sim_server(app);
  const auto fault_proxy = grindforce::cli::add_fault_proxy(app);
  const auto study = grindforce::cli::add_study(app);
  const auto params = grindforce::cli::add_params(app);

  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand("simulate")) return simulate();
    if (app.got_subcommand("compare")) return compare();
    if (app.got_subcommand("stability")) return stability();
    if (app.got_subcommand("plot")) return plot();
    if (app.got_subcommand("calibrate")) return calibrate();
    if (app.got_subcommand("tune")) return tune();
    if (app.got_subcommand("identify")) return identify();
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("sim-server")) return sim_server();
    if (app.got_subcommand("fault-proxy")) return fault_proxy();
    if (app.got_subcommand("study")) return study();
    if (app.got_subcommand("params")) return params();
  } catch (const std::exception& e) {
    fmt::print(stderr, "grindforce: error: {}\n", e.what());
    return 1;
  }
  return 1;
}
