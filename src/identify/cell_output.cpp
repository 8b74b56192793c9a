#include "grindforce/identify/cell_output.hpp"

#include <fmt/format.h>

#include <cmath>

#include "grindforce/identify/cell_plant.hpp"
#include "grindforce/io/json.hpp"

namespace grindforce::identify {
namespace {

// one estimate as a JSON object with its unit
std::string json_estimate(const Estimate& e, std::string_view unit) {
  return fmt::format(R"({{"value": {}, "lo": {}, "hi": {}, "unit": {}}})", io::json_number(e.value),
                     io::json_number(e.lo), io::json_number(e.hi), io::json_string(unit));
}

// one delay as a JSON object
std::string json_delay(const DelayEstimate& d) {
  return fmt::format(R"({{"value": {}, "lo": {}, "hi": {}, "unit": "samples"}})", d.value, d.lo, d.hi);
}

// one row of the Markdown table
std::string md_row(std::string_view name, const Estimate& e, double scale, std::string_view unit) {
  return fmt::format("| {} | {:.5g} | {:.5g} .. {:.5g} | {} |\n", name, e.value * scale, e.lo * scale, e.hi * scale,
                     unit);
}

// the scenario's name as a YAML double-quoted string
std::string yaml_quoted(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

}  // namespace

std::string cell_yaml(const IdentifiedCell& cell, const std::string& name) {
  const CellPlant p = cell_plant(cell);
  std::string clamped;
  for (const auto& c : p.clamped) clamped += fmt::format("# clamped into the scenario's range: {}\n", c);
  const double k = p.environment.stiffness;
  // the robust range tune takes by default: the interval, never beyond the scenario's own k_e
  const double k_lo = std::min(std::max(cell.contact_stiffness.lo, 1e-3 * k), k);
  const double k_hi = std::max(cell.contact_stiffness.hi, k);
  return fmt::format(
      "# The cell identified by `grindforce identify` from {source} ({samples} samples at {ts} s): the simulator's\n"
      "# 1-D plant with each value its least-squares estimate; identify.json has every 95 % interval. The\n"
      "# controller is the paper's DPAVIC set of Section 6.1, for `tune` to start from.\n"
      "{clamped}"
      "name: {name}\n"
      "description: >-\n"
      "  Identified cell: position loop {fn:.4g} Hz, zeta {zeta:.3g}, velocity feed-forward {beta:.3g},\n"
      "  {dc} samples of command delay; contact\n"
      "  {ke:.4g} N/m and {ce:.3g} N*s/m, {gap_mm:.4g} mm from the start; tool mass beyond the sensor\n"
      "  {mt:.3g} kg; sensor {fs:.4g} Hz, {ds} samples, noise {sigma:.3g} N.\n"
      "duration: 10.0\n"
      "sample_time: {ts}\n"
      "seed: 1\n"
      "force:\n"
      "  desired: 5.0\n"
      "plant:\n"
      "  gap: {gap:.10g}\n"
      "  tool_mass: {mt:.10g}\n"
      "  robot:\n"
      "    model: second_order\n"
      "    natural_frequency_hz: {fn:.10g}\n"
      "    damping_ratio: {zeta:.10g}\n"
      "    velocity_feedforward: {beta:.10g}\n"
      "    delay_samples: {dc}\n"
      "  environment:\n"
      "    stiffness: {ke:.10g}\n"
      "    damping: {ce:.10g}\n"
      "    surface:\n"
      "      profile: flat\n"
      "      feed_speed: 0.03\n"
      "sensor:\n"
      "  model: realistic\n"
      "  noise_std: {sigma:.10g}\n"
      "  bias: {bias:.10g}\n"
      "  bits: 16\n"
      "  range: 200.0\n"
      "  cutoff_hz: {fs:.10g}\n"
      "  delay_samples: {ds}\n"
      "metrics:\n"
      "  band: 0.2\n"
      "  steady_after: 3.0\n"
      "identified:                  # what tune takes its default robust ranges from\n"
      "  source: {quoted_source}\n"
      "  stiffness: [{k_lo:.10g}, {k_hi:.10g}]   # the contact stiffness's 95 % interval [N/m]\n"
      "  delay_samples: [{d_lo}, {d_hi}]          # the command delays the data cannot reject [samples]\n"
      "controllers:\n"
      "  dpavic:\n"
      "    m: 1.0\n"
      "    b: 5.0\n"
      "    k: 0.0\n"
      "    sigma: 0.003\n"
      "    kp: 0.4\n"
      "    kd: 0.1\n"
      "    ki: 0.001\n"
      "    r: 100.0\n"
      "    h: 0.01\n"
      "    adapt_from_contact: true\n"
      "    contact_threshold: 0.1\n",
      fmt::arg("source", cell.source), fmt::arg("samples", cell.samples), fmt::arg("ts", cell.sample_time),
      fmt::arg("clamped", clamped), fmt::arg("name", yaml_quoted(name)), fmt::arg("fn", p.robot.natural_frequency_hz),
      fmt::arg("zeta", p.robot.damping_ratio), fmt::arg("beta", p.robot.velocity_feedforward),
      fmt::arg("dc", p.robot.delay_samples), fmt::arg("ke", k), fmt::arg("ce", p.environment.damping),
      fmt::arg("gap", p.gap), fmt::arg("gap_mm", p.gap * 1e3), fmt::arg("mt", p.tool_mass),
      fmt::arg("fs", p.sensor.cutoff_hz), fmt::arg("ds", p.sensor.delay_samples), fmt::arg("sigma", p.sensor.noise_std),
      fmt::arg("bias", p.sensor.bias), fmt::arg("quoted_source", yaml_quoted(cell.source)), fmt::arg("k_lo", k_lo),
      fmt::arg("k_hi", k_hi), fmt::arg("d_lo", cell.command_delay.lo), fmt::arg("d_hi", cell.command_delay.hi));
}

sim::Scenario cell_scenario(const IdentifiedCell& cell, const std::string& name) {
  return sim::parse_scenario(cell_yaml(cell, name), name + " (identified)");
}

std::string identify_json(const IdentifiedCell& cell) {
  const CellPlant p = cell_plant(cell);
  std::string clamped;
  for (const auto& c : p.clamped) clamped += (clamped.empty() ? "" : ", ") + io::json_string(c);
  return fmt::format(
      "{{\n"
      "  \"source\": {},\n"
      "  \"samples\": {},\n"
      "  \"sample_time\": {},\n"
      "  \"interval\": \"95 %: +-1.96 standard errors from the Jacobian and the residual variance (delta method); a "
      "delay's interval holds the delays not rejected at 95 % (likelihood ratio)\",\n"
      "  \"natural_frequency_hz\": {},\n"
      "  \"damping_ratio\": {},\n"
      "  \"velocity_feedforward\": {},\n"
      "  \"command_delay_samples\": {},\n"
      "  \"contact_stiffness\": {},\n"
      "  \"contact_damping\": {},\n"
      "  \"surface_position\": {},\n"
      "  \"gap\": {},\n"
      "  \"sensor_cutoff_hz\": {},\n"
      "  \"sensor_delay_samples\": {},\n"
      "  \"noise_std\": {},\n"
      "  \"bias\": {},\n"
      "  \"tool_mass\": {},\n"
      "  \"position_residual_rms\": {},\n"
      "  \"force_residual_rms\": {},\n"
      "  \"free_samples\": {},\n"
      "  \"contact_samples\": {},\n"
      "  \"fit_seconds\": {},\n"
      "  \"clamped\": [{}]\n"
      "}}\n",
      io::json_string(cell.source), cell.samples, io::json_number(cell.sample_time),
      json_estimate(cell.natural_frequency_hz, "Hz"), json_estimate(cell.damping_ratio, "-"),
      json_estimate(cell.velocity_feedforward, "-"), json_delay(cell.command_delay),
      json_estimate(cell.contact_stiffness, "N/m"), json_estimate(cell.contact_damping, "N*s/m"),
      json_estimate(cell.surface_position, "m"), json_estimate(cell.gap, "m"), json_estimate(cell.sensor_cutoff_hz, "Hz"),
      json_delay(cell.sensor_delay), json_estimate(cell.noise_std, "N"), json_estimate(cell.bias, "N"),
      json_estimate(cell.tool_mass, "kg"), io::json_number(cell.position_rms), io::json_number(cell.force_rms),
      cell.free_samples, cell.contact_samples, io::json_number(cell.seconds), clamped);
}

std::string identify_md(const IdentifiedCell& cell) {
  std::string out = fmt::format(
      "# Identified cell\n\nFrom {} ({} samples at {} s; {} in free space, {} in contact), fitted in {:.2f} s.\n"
      "Intervals: 95 %, +-1.96 standard errors from the Jacobian and the residual variance; a delay's interval\n"
      "holds the delays the data cannot reject at 95 %.\n\n"
      "| value | estimate | 95 % interval | unit |\n|---|---|---|---|\n",
      cell.source, cell.samples, cell.sample_time, cell.free_samples, cell.contact_samples, cell.seconds);
  out += md_row("position loop natural frequency", cell.natural_frequency_hz, 1.0, "Hz");
  out += md_row("position loop damping ratio", cell.damping_ratio, 1.0, "-");
  out += md_row("position loop velocity feed-forward", cell.velocity_feedforward, 1.0, "-");
  out += fmt::format("| command delay | {} | {} .. {} | samples |\n", cell.command_delay.value, cell.command_delay.lo,
                     cell.command_delay.hi);
  out += md_row("contact stiffness", cell.contact_stiffness, 1.0, "N/m");
  out += md_row("contact damping", cell.contact_damping, 1.0, "N*s/m");
  out += md_row("gap (surface from the start)", cell.gap, 1e3, "mm");
  out += md_row("surface position", cell.surface_position, 1e3, "mm");
  out += md_row("sensor cutoff", cell.sensor_cutoff_hz, 1.0, "Hz");
  out += fmt::format("| sensor delay | {} | {} .. {} | samples |\n", cell.sensor_delay.value, cell.sensor_delay.lo,
                     cell.sensor_delay.hi);
  out += md_row("sensor noise sigma", cell.noise_std, 1.0, "N");
  out += md_row("sensor bias", cell.bias, 1.0, "N");
  out += md_row("tool mass beyond the sensor", cell.tool_mass, 1.0, "kg");
  out += fmt::format("\nOne-step residual RMS: position {:.3g} m, force {:.3g} N.\n", cell.position_rms, cell.force_rms);
  for (const auto& c : cell_plant(cell).clamped) out += fmt::format("\ncell.yaml clamps {}.\n", c);
  return out;
}

std::string model_csv(const IdentificationData& data, const ModelResponse& model) {
  std::string out = "t,phase,x_command,x_measured,x_model,f_measured,f_model\n";
  out.reserve(out.size() + data.size() * 120);
  for (std::size_t k = 0; k < data.size(); ++k)
    out += fmt::format("{:.6f},{},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g}\n", data.t[k], static_cast<int>(data.phase[k]),
                       data.x_command[k], data.x_measured[k], model.x_model[k], data.f_measured[k], model.f_model[k]);
  return out;
}

}  // namespace grindforce::identify
