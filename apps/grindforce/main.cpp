// grindforce: constant-force control for grinding robots, from the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <exception>
#include <string_view>
#include <utility>
#include <vector>

#include "commands.hpp"

namespace {

// every subcommand by its name, in the order the help lists them, with the function that adds it
struct Subcommand {
  std::string_view name;
  grindforce::cli::Command (*add)(CLI::App&);
};
constexpr std::array<Subcommand, 12> kSubcommands{{{"simulate", &grindforce::cli::add_simulate},
                                                   {"compare", &grindforce::cli::add_compare},
                                                   {"stability", &grindforce::cli::add_stability},
                                                   {"plot", &grindforce::cli::add_plot},
                                                   {"calibrate", &grindforce::cli::add_calibrate},
                                                   {"tune", &grindforce::cli::add_tune},
                                                   {"identify", &grindforce::cli::add_identify},
                                                   {"run", &grindforce::cli::add_run},
                                                   {"sim-server", &grindforce::cli::add_sim_server},
                                                   {"fault-proxy", &grindforce::cli::add_fault_proxy},
                                                   {"study", &grindforce::cli::add_study},
                                                   {"params", &grindforce::cli::add_params}}};

// the subcommand the arguments name: the first that is not an option, when it is one of ours
const Subcommand* named(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    if (arg.starts_with('-')) continue;
    for (const Subcommand& s : kSubcommands)
      if (s.name == arg) return &s;
    return nullptr;
  }
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grindforce: constant-force control (CIC, AVIC, DPAVIC) for grinding robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grindforce 0.1.0");

  // the subcommand named registers itself alone (its options, its help and its errors are the same
  // as among all of them, and the others' set-up is skipped); without one, or with a name that is
  // none of them, all register, for the help's list and the error's
  std::vector<std::pair<std::string_view, grindforce::cli::Command>> bodies;
  if (const Subcommand* s = named(argc, argv)) {
    bodies.emplace_back(s->name, s->add(app));
  } else {
    for (const Subcommand& each : kSubcommands) bodies.emplace_back(each.name, each.add(app));
  }

  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& [name, body] : bodies)
      if (app.got_subcommand(std::string(name))) return body();
  } catch (const std::exception& e) {
    fmt::print(stderr, "grindforce: error: {}\n", e.what());
    return 1;
  }
  return 1;
}
