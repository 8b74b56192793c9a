// Example 4: a scenario of your own in YAML, simulated and measured.
//
// The file (04_custom_scenario.yaml) is read as strictly as the built-in ones: an unknown key, a
// value out of range or a missing parameter is refused with the file, the line and the key. Every
// controller is checked for stability before it runs, then simulated, then measured on the true
// contact force.
#include <cstdio>
#include <exception>
#include <string>

#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/stability_report.hpp"

int main(int argc, char** argv) {
  using namespace grindforce;
  const std::string path = argc > 1 ? argv[1] : "04_custom_scenario.yaml";
  try {
    // load, refusing any controller the exact verdict calls unstable
    const sim::Scenario scenario = sim::load_scenario(path);
    for (const auto& c : scenario.controllers)
      if (const auto refusal = sim::stability_refusal(scenario, c)) {
        std::printf("%s\n", refusal->c_str());
        return 1;
      }
    // every controller, one row each: what `grindforce compare` prints
    const std::vector<sim::ComparisonRow> rows = sim::compare_scenario(scenario);
    std::printf("%s", sim::comparison_markdown(rows).c_str());
    bool all_settled = true;
    for (const auto& r : rows) all_settled = all_settled && r.metrics.settled;
    return all_settled ? 0 : 1;
  } catch (const std::exception& e) {
    std::printf("%s\n", e.what());
    return 1;
  }
}
