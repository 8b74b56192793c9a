#include "grindforce/process/process_result.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grindforce/io/json.hpp"

namespace grindforce::process {

ProcessResult evaluate_process(const ProcessParams& params, const sim::Scenario& scenario, const sim::Trace& trace) {
  // what the evaluation will hold and cost, refused before anything is allocated
  const double feed = scenario.plant.environment.surface.feed_speed;
  const ProcessPlan plan = process_plan(params, feed, scenario.sample_time, trace.f_contact.size(),
                                        scenario.metrics.steady_after);
  require_process_fits(params, plan);

  // the removal of the run's true contact force along the stroke
  RemovalModel model(params, feed, scenario.sample_time);
  model.set_force(trace.f_contact);
  ProcessResult r;
  r.relative_speed = model.relative_speed();
  r.map = model.map();

  // the centre line, sampled at profile_step over the stroke and the footprint beyond its ends
  const double a = params.contact_radius();
  const double length = model.stroke_length();
  const double step = params.profile_step;
  const auto n = static_cast<std::size_t>(plan.profile_points);
  r.profile_x.resize(n);
  r.profile.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.profile_x[i] = -a + static_cast<double>(i) * step;
    r.profile[i] = model.depth(r.profile_x[i], 0.0);
  }

  // the evaluated part: after the steady window's start, where the whole footprint has passed
  const double steady = std::isfinite(scenario.metrics.steady_after) ? scenario.metrics.steady_after : 0.0;
  r.eval_begin = std::max(0.0, scenario.plant.environment.surface.feed_speed * steady) + a;
  r.eval_end = length - a;
  std::vector<double> part;
  part.reserve(plan.evaluated);
  for (std::size_t i = 0; i < n; ++i)
    if (r.profile_x[i] >= r.eval_begin && r.profile_x[i] <= r.eval_end) part.push_back(r.profile[i]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.mean = r.peak_to_valley = r.cross_pv_pct = nan;
  if (!part.empty()) {
    double sum = 0.0;
    for (double v : part) sum += v;
    r.mean = sum / static_cast<double>(part.size());
    const auto [lo, hi] = std::minmax_element(part.begin(), part.end());
    r.peak_to_valley = *hi - *lo;
  }
  // the waviness of that part, placed back on the whole profile
  const Waviness w = waviness(part, step, params.cutoff, params.form_cutoff);
  r.waviness = w;
  r.waviness.w.assign(n, nan);
  const auto offset = static_cast<std::size_t>(
      std::find_if(r.profile_x.begin(), r.profile_x.end(), [&](double x) { return x >= r.eval_begin; }) -
      r.profile_x.begin());
  for (std::size_t i = 0; i < w.w.size(); ++i) r.waviness.w[offset + i] = w.w[i];
  r.waviness.first = offset + w.first;
  if (w.count == 0) r.waviness.wa = r.waviness.wq = r.waviness.wt = nan;

  // across the raster at mid-stroke, between the outermost strokes' centre lines (one stroke: none)
  const double band = 0.5 * (params.passes - 1) * params.step_over;
  const double x_mid = 0.5 * length;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  double sum = 0.0;
  std::size_t count = 0;
  for (int i = 0; i <= 200 && params.passes > 1; ++i) {
    const double h = model.depth(x_mid, -band + band * i / 100.0);
    lo = std::min(lo, h), hi = std::max(hi, h), sum += h, ++count;
  }
  if (sum > 0.0) r.cross_pv_pct = 100.0 * (hi - lo) / (sum / static_cast<double>(count));
  return r;
}

std::string removal_csv(const RemovalMap& map) {
  std::string out = "x_m,y_m,depth_m\n";
  out.reserve(map.depth.size() * 32);
  for (std::size_t iy = 0; iy < map.ny; ++iy) {
    const double y = map.y0 + static_cast<double>(iy) * map.dx;
    for (std::size_t ix = 0; ix < map.nx; ++ix)
      fmt::format_to(std::back_inserter(out), "{:.6g},{:.6g},{:.6g}\n", map.x0 + static_cast<double>(ix) * map.dx, y,
                     map.at(ix, iy));
  }
  return out;
}

std::string profile_csv(const ProcessResult& result) {
  std::string out = "x_m,depth_m,waviness_m\n";
  for (std::size_t i = 0; i < result.profile.size(); ++i) {
    const double w = result.waviness.w[i];
    fmt::format_to(std::back_inserter(out), "{:.7g},{:.8g},{}\n", result.profile_x[i], result.profile[i],
                   std::isfinite(w) ? fmt::format("{:.6g}", w) : std::string());
  }
  return out;
}

std::vector<std::pair<std::string, double>> process_metrics(const ProcessResult& r) {
  // micrometres, and per cent of the mean (independent of K_p)
  const double um = 1e6;
  const double rel = 100.0 / r.mean;
  return {{"removal_mean_um", r.mean * um},       {"removal_pv_um", r.peak_to_valley * um},
          {"wa_um", r.waviness.wa * um},          {"wq_um", r.waviness.wq * um},
          {"wt_um", r.waviness.wt * um},          {"wa_rel_pct", r.waviness.wa * rel},
          {"wq_rel_pct", r.waviness.wq * rel},    {"wt_rel_pct", r.waviness.wt * rel},
          {"pv_rel_pct", r.peak_to_valley * rel}, {"cross_pv_pct", r.cross_pv_pct}};
}

std::string process_json(const ProcessParams& params, const ProcessResult& r) {
  std::string out = "\"process\": {\n";
  out += fmt::format(
      "    \"preston_coefficient_per_Pa\": {},\n    \"contact_diameter_m\": {},\n    \"relative_speed_m_s\": {},\n"
      "    \"passes\": {},\n    \"step_over_m\": {},\n    \"cutoff_m\": {},\n    \"form_cutoff_m\": {},\n"
      "    \"evaluated_from_m\": {},\n    \"evaluated_to_m\": {},\n",
      io::json_number(params.preston_coefficient), io::json_number(params.contact_diameter),
      io::json_number(r.relative_speed), params.passes, io::json_number(params.step_over), io::json_number(params.cutoff),
      io::json_number(params.form_cutoff), io::json_number(r.eval_begin), io::json_number(r.eval_end));
  const auto metrics = process_metrics(r);
  for (std::size_t i = 0; i < metrics.size(); ++i)
    out += fmt::format("    \"{}\": {}{}\n", metrics[i].first, io::json_number(metrics[i].second),
                       i + 1 < metrics.size() ? "," : "");
  out += "  }";
  return out;
}

}  // namespace grindforce::process
