// Example 1: the force law inside a 1 kHz loop you own.
//
// Your loop reads the force sensor, steps the controller and sends the command to the robot's
// position interface. Here the "robot" is a stand-in written in ten lines (a position loop that
// follows the command with one sample of delay, pressing a 300 N/m pad 2 mm away); replace
// `read_force()` and `send_position()` with your hardware's calls.
#include <cmath>
#include <cstdio>

#include "grindforce/core/impedance_controller.hpp"
#include "grindforce/core/safety_supervisor.hpp"

namespace {

// a stand-in cell: a tool 2 mm from a 300 N/m pad, a position loop one sample behind the command
struct StandInCell {
  double x{-0.002};  // tool position along the force axis, 0 on the pad [m]
  double x_commanded{-0.002};
  double read_force() const { return x > 0.0 ? 300.0 * x : 0.0; }  // [N]
  void send_position(double x_c) {
    x = x_commanded;  // the robot reaches last cycle's command
    x_commanded = x_c;
  }
};

}  // namespace

int main() {
  using namespace grindforce;
  // configure once, outside the loop: validate() throws here, never in the loop
  const ImpedanceParams params{.law = ImpedanceLaw::dpavic,
                               .m = 1.0,        // target mass [kg]
                               .b = 5.0,        // target damping [N*s/m]
                               .sigma = 0.003,  // damping update rate [-]
                               .kp = 0.4,
                               .kd = 0.1,
                               .ki = 0.001,
                               .use_ntd = true,
                               .r = 100.0,            // NTD acceleration bound [N/s^2]
                               .h = 0.01,             // NTD filter factor [s]
                               .ts = 0.001,           // your loop's period [s]
                               .force_limit = 50.0};  // the sensor's range [N]
  ImpedanceController controller;
  controller.configure(params);
  SafetyParams safety;
  safety.ts = params.ts;
  safety.force_limit = 20.0;
  SafetySupervisor supervisor;
  supervisor.configure(safety);
  StandInCell cell;
  const double x_reference = cell.x;  // where the path holds the tool [m]
  supervisor.reset(x_reference);

  // the loop: read, step, supervise, send; nothing here allocates, locks or throws
  const double f_desired = 5.0;  // [N]
  double f = 0.0;
  for (int k = 0; k < 5000; ++k) {
    f = cell.read_force();
    const Status status = controller.step(f_desired, f);
    SafetyInput in;
    in.f_measured = f;
    in.f_desired = f_desired;
    in.dx = controller.command_offset();
    in.x_reference = x_reference;
    in.controller_status = status;
    cell.send_position(supervisor.step(in));
    // a fault is a status, not an exception: the supervisor holds, then retracts
    if (supervisor.state() != SafetyState::active) {
      std::printf("supervisor left active at cycle %d: %.*s\n", k, static_cast<int>(to_string(supervisor.cause()).size()),
                  to_string(supervisor.cause()).data());
      return 1;
    }
  }
  std::printf("after 5 s: force %.4f N (desired %.1f N), Gamma %.3g m/s\n", f, f_desired, controller.state().gamma);
  return std::abs(f - f_desired) < 0.2 ? 0 : 1;
}
