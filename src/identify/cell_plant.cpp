#include "grindforce/identify/cell_plant.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grindforce/core/validation.hpp"

namespace grindforce::identify {
namespace {

// `value` within [lo, hi], the change recorded under `key`
double clamp_into(double value, double lo, double hi, const std::string& key, std::vector<std::string>& clamped) {
  const double out = std::clamp(value, lo, hi);
  if (out != value) clamped.push_back(fmt::format("{}: {:.6g} -> {:.6g}", key, value, out));
  return out;
}

}  // namespace

CellPlant cell_plant(const IdentifiedCell& cell) {
  CellPlant p;
  // the position loop
  p.robot.model = sim::PositionLoopKind::second_order;
  p.robot.natural_frequency_hz = clamp_into(cell.natural_frequency_hz.value, ranges::kFrequency.lo, ranges::kFrequency.hi,
                                            "plant.robot.natural_frequency_hz", p.clamped);
  p.robot.damping_ratio = clamp_into(cell.damping_ratio.value, ranges::kDampingRatio.lo, ranges::kDampingRatio.hi,
                                     "plant.robot.damping_ratio", p.clamped);
  p.robot.delay_samples = cell.command_delay.value;
  // the velocity feed-forward: none when the data cannot tell it from none
  if (!cell.velocity_feedforward.covers(0.0))
    p.robot.velocity_feedforward = clamp_into(cell.velocity_feedforward.value, 0.0, 10.0,
                                              "plant.robot.velocity_feedforward", p.clamped);
  // the contact on a flat, still surface
  p.environment.stiffness = clamp_into(cell.contact_stiffness.value, ranges::kStiffness.lo, ranges::kStiffness.hi,
                                       "plant.environment.stiffness", p.clamped);
  p.environment.damping = clamp_into(cell.contact_damping.value, ranges::kContactDamping.lo, ranges::kContactDamping.hi,
                                     "plant.environment.damping", p.clamped);
  p.gap = clamp_into(cell.gap.value, 0.0, ranges::kLength.hi, "plant.gap", p.clamped);
  // the tool's mass beyond the sensor: none when the data cannot tell it from none
  if (!cell.tool_mass.covers(0.0))
    p.tool_mass = clamp_into(cell.tool_mass.value, 0.0, 100.0, "plant.tool_mass", p.clamped);
  // the sensor: realistic, 16 bits over +-200 N
  p.sensor.model = sim::SensorModelKind::realistic;
  p.sensor.bits = 16;
  p.sensor.range = 200.0;
  p.sensor.noise_std = clamp_into(cell.noise_std.value, 0.0, p.sensor.range, "sensor.noise_std", p.clamped);
  p.sensor.bias = clamp_into(cell.bias.value, -p.sensor.range, p.sensor.range, "sensor.bias", p.clamped);
  p.sensor.delay_samples = cell.sensor_delay.value;
  const double nyquist = 0.5 / cell.sample_time;
  const double fc = cell.sensor_cutoff_hz.value;
  if (std::isfinite(fc) && fc < 0.999 * nyquist) {
    p.sensor.cutoff_hz = clamp_into(fc, ranges::kFrequency.lo, ranges::kFrequency.hi, "sensor.cutoff_hz", p.clamped);
  } else {
    p.sensor.cutoff_hz = 0.0;
    p.clamped.push_back(
        fmt::format("sensor.cutoff_hz: {:.6g} -> 0 (at or above Nyquist {:.6g} Hz: no filter)", fc, nyquist));
  }
  return p;
}

}  // namespace grindforce::identify
