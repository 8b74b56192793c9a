// Links the installed library: one DPAVIC step and one built-in scenario run; exits 0 when sane.
#include <cmath>
#include <cstdio>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/sim/scenario.hpp"
#include "grindforce/sim/simulation.hpp"

int main() {
  grindforce::ImpedanceController controller;
  controller.configure(grindforce::ImpedanceParams::dpavic(1, 5, 0, 0.003, 0.4, 0.1, 0.001, 100, 0.01));
  if (controller.step(5.0, 0.0) != grindforce::Status::ok) return 1;
  const auto scenario = grindforce::sim::load_scenario("paper-6.1-flat");
  grindforce::sim::Simulation simulation(scenario, scenario.controllers.back());
  grindforce::sim::Trace trace;
  simulation.run(trace);
  const double f_end = trace.f_contact.back();
  std::printf("consumer: %zu samples, final force %.3f N\n", trace.size(), f_end);
  return std::abs(f_end - 5.0) < 0.2 ? 0 : 1;
}
