// Example 3: will this law be stable on my cell, and over which contact stiffness?
//
// Describe the loop around the controller (contact, the robot's position loop and its delay, the
// sensor's filter and delay) and ask for the exact discrete verdict: the spectral radius of the
// closed loop's transition matrix, at the law's own sample time. Then the stiffness margin, and
// the largest adaptation rate that stays stable.
#include <cstdio>

#include "grindforce/core/stability.hpp"

int main() {
  using namespace grindforce;
  // the law you intend to run (the paper's Section 6 DPAVIC), at your loop's 1 kHz
  const ImpedanceParams law{.law = ImpedanceLaw::dpavic,
                            .m = 1.0,
                            .b = 5.0,
                            .sigma = 0.003,
                            .kp = 0.4,
                            .kd = 0.1,
                            .ki = 0.001,
                            .r = 100.0,
                            .h = 0.01,
                            .ts = 0.001};
  // your cell: a 2000 N/m pad, a 40 Hz position loop two samples behind, a 200 Hz sensor filter
  LoopPlant cell;
  cell.stiffness = 2000.0;  // [N/m]
  cell.damping = 5.0;       // [N*s/m]
  cell.robot_second_order = true;
  cell.robot_natural_frequency_hz = 40.0;
  cell.robot_damping_ratio = 0.9;
  cell.robot_delay_samples = 2;
  cell.sensor_cutoff_hz = 200.0;
  cell.sensor_delay_samples = 1;
  cell.validate();

  // the exact verdict, the dominant pole, the slowest mode
  const StabilityVerdict v = analyze_stability(law, cell);
  std::printf("%s: spectral radius %.7f, %d states, dominant pole %.1f Hz at zeta %.3f, slowest mode %.3f s\n",
              v.stable ? "stable" : "UNSTABLE", v.spectral_radius, v.states, v.dominant_frequency_hz,
              v.dominant_damping_ratio, v.slowest_time_constant_s);
  // the contact stiffness over which it stays stable, and the paper's Routh approximation beside it
  const auto margin = stiffness_margin(law, cell, 10.0, 1e6);
  if (margin) std::printf("stable for k_e in [%.0f, %.0f] N/m\n", margin->lo, margin->hi);
  std::printf("Routh (paper, ideal robot, no delay): %s\n",
              paper_routh_verdict(law, cell.stiffness).stable ? "stable" : "unstable");
  const auto sigma = largest_stable_sigma(law, cell);
  if (sigma) std::printf("largest stable sigma: %.4g\n", *sigma);
  return v.stable && margin && margin->lo <= cell.stiffness && cell.stiffness <= margin->hi ? 0 : 1;
}
