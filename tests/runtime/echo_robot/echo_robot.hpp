#pragma once
// a test-only robot protocol, added through this folder and one registered row: the controller sends
// (uint64 sequence, float64 x_command [m]), the robot reports (uint64 sequence, float64 x_measured [m])
// every `sim_server.echo_period` samples; 16 bytes each, host byte order
#include <cstdint>

#include "grindforce/runtime/protocol_settings.hpp"
#include "grindforce/runtime/protocols.hpp"

namespace grindforce::test {

// the simulated robot's block: `sim_server.echo_period`, samples between its reports, 1..100
struct EchoSimSettings final : runtime::SettingsBlock<EchoSimSettings> {
  int period{1};
};

// registers the row once (every later call returns the same enumerator)
runtime::RobotProtocol register_echo_robot();

}  // namespace grindforce::test
