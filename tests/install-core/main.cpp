// Links the installed core alone: a DPAVIC loop on a spring and its stability verdict; exits 0 when sane.
#include <cmath>
#include <cstdio>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/stability.hpp"

int main() {
  using namespace grindforce;
  const ImpedanceParams p{.law = ImpedanceLaw::dpavic,
                          .m = 1.0,
                          .b = 5.0,
                          .sigma = 0.003,
                          .kp = 0.4,
                          .kd = 0.1,
                          .ki = 0.001,
                          .r = 100.0,
                          .h = 0.01};
  ImpedanceController controller;
  controller.configure(p);
  // an ideal robot on a 300 N/m spring, 5 s
  double x = 0.0;
  for (int k = 0; k < 5000; ++k) {
    if (controller.step(5.0, 300.0 * x) != Status::ok) return 1;
    x = controller.command_offset();
  }
  LoopPlant loop;
  loop.stiffness = 300.0;
  const StabilityVerdict v = analyze_stability(p, loop);
  std::printf("core consumer: force %.3f N, spectral radius %.5f\n", 300.0 * x, v.spectral_radius);
  return std::abs(300.0 * x - 5.0) < 0.05 && v.stable ? 0 : 1;
}
