#include "grindforce/identify/identification_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace grindforce::identify {
namespace {

constexpr std::array<std::string_view, 5> kPhaseNames{"rest", "free", "approach", "contact", "retract"};

// the fields of one CSV line (no quoting: the trace has none)
std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

// a finite number, or throws naming the line and the column
double number(std::string_view text, const std::string& source, std::size_t line, std::string_view column) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
    throw std::invalid_argument(
        fmt::format("{}:{}: column '{}': '{}' is not a finite number", source, line, column, text));
  return value;
}

}  // namespace

std::string_view phase_name(Phase phase) noexcept { return kPhaseNames[static_cast<std::size_t>(phase)]; }

std::optional<Phase> phase_from_name(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kPhaseNames.size(); ++i)
    if (kPhaseNames[i] == name) return static_cast<Phase>(i);
  return std::nullopt;
}

IdentificationData parse_identification_trace(std::string_view csv, const std::string& source) {
  IdentificationData data;
  data.source = source;
  // the header: the columns by name
  const auto first_end = csv.find('\n');
  std::string_view header = csv.substr(0, first_end);
  if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
  const auto names = split(header);
  const auto column = [&](std::string_view name, bool required) -> std::optional<std::size_t> {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
    if (required)
      throw std::invalid_argument(fmt::format(
          "{}:1: no column '{}' (a trace needs t, x_command, x_measured and f_measured; a run's trace.csv has them)",
          source, name));
    return std::nullopt;
  };
  const std::size_t ct = *column("t", true), cc = *column("x_command", true), cm = *column("x_measured", true),
                    cf = *column("f_measured", true);
  const std::optional<std::size_t> cp = column("phase", false);
  const std::optional<std::size_t> cl = column("latency_ns", false);
  const std::optional<std::size_t> cd = column("period_ns", false);
  data.phases_labelled = cp.has_value();
  // the rows, each with every column
  std::vector<double> periods, latencies;
  std::size_t line_no = 1;
  for (std::size_t at = first_end == std::string_view::npos ? csv.size() : first_end + 1; at < csv.size();) {
    const auto end = csv.find('\n', at);
    std::string_view line = csv.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
    at = end == std::string_view::npos ? csv.size() : end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    const auto fields = split(line);
    if (fields.size() != names.size())
      throw std::invalid_argument(
          fmt::format("{}:{}: {} fields, the header has {}", source, line_no, fields.size(), names.size()));
    data.t.push_back(number(fields[ct], source, line_no, "t"));
    data.x_command.push_back(number(fields[cc], source, line_no, "x_command"));
    data.x_measured.push_back(number(fields[cm], source, line_no, "x_measured"));
    data.f_measured.push_back(number(fields[cf], source, line_no, "f_measured"));
    // a cycle without a fresh robot report (latency -1) repeats the last position
    if (cl) data.x_fresh.push_back(data.t.size() == 1 || number(fields[*cl], source, line_no, "latency_ns") >= 0.0);
    // and a cycle without a new sensor record holds the last reading: the trace does not say which
    // repeats are held, but the hardware's sensor record and robot report come in one of its steps,
    // so a held reading is a repeat in a cycle without a robot report; a repeat in a cycle with one
    // is the quantised reading's chance repeat, kept (leaving those out, which happen where the
    // force changes little, would bias the sensor's cutoff up)
    if (cl) {
      const std::size_t k = data.f_measured.size() - 1;
      data.f_fresh.push_back(k == 0 || data.x_fresh[k] != 0 || data.f_measured[k] != data.f_measured[k - 1]);
    }
    // each cycle's period and the robot link's latency [ns]: one more than 10 % off is judged below
    if (cd) periods.push_back(number(fields[*cd], source, line_no, "period_ns"));
    if (cl) latencies.push_back(number(fields[*cl], source, line_no, "latency_ns"));
    if (cp) {
      const auto phase = phase_from_name(fields[*cp]);
      if (!phase)
        throw std::invalid_argument(
            fmt::format("{}:{}: column 'phase': '{}' is not one of rest, free, approach, contact, retract", source,
                        line_no, fields[*cp]));
      data.phase.push_back(*phase);
    }
  }
  if (data.t.size() < 2)
    throw std::invalid_argument(
        fmt::format("{}: {} samples: too few to identify anything (a trace of the "
                    "identification experiment has thousands)",
                    source, data.t.size()));
  // a uniform time axis: the fit's model steps sample by sample
  data.sample_time = (data.t.back() - data.t.front()) / static_cast<double>(data.t.size() - 1);
  // the robot link's latency: a report that took a whole number of periods longer than the usual
  // (the 10th percentile: the clocks' phase put the usual echo one cycle after the command) is the
  // hardware's position of that many cycles before; it is moved there when that sample has no
  // report of its own, and left out otherwise. The forces of both cycles are left out: the
  // hardware sends its sensor record, then its report, in one step, and whether the record came in
  // time or late with the report the trace does not say. A report more than 10 % of the period off
  // a whole number of periods, or quicker than the usual, is left out with its cycle's force
  if (!latencies.empty()) {
    std::vector<double> reported;
    for (const double l : latencies)
      if (l >= 0.0) reported.push_back(l);
    if (!reported.empty()) {
      const auto at = reported.begin() + static_cast<std::ptrdiff_t>(reported.size() / 10);
      std::nth_element(reported.begin(), at, reported.end());
      const double usual = *at, period_ns = data.sample_time * 1e9;
      for (std::size_t k = 1; k < latencies.size(); ++k) {
        if (latencies[k] < 0.0) continue;
        const double extra = std::round((latencies[k] - usual) / period_ns);
        const bool whole = std::abs(latencies[k] - usual - extra * period_ns) <= 0.1 * period_ns;
        const auto back = static_cast<std::size_t>(std::max(0.0, extra));
        if (whole && extra >= 1.0 && back <= k && data.x_fresh[k - back] == 0) {
          data.x_measured[k - back] = data.x_measured[k];
          data.x_fresh[k - back] = 1;
          data.f_fresh[k - back] = 0;
        }
        if (!whole || extra != 0.0) data.x_fresh[k] = data.f_fresh[k] = 0;
      }
    }
  }
  // a cycle more than 10 % late or early: the hardware, on its own clock, may have taken two of the
  // commands in one of its steps or one in two, and the readings around it are not the model's;
  // that sample and the next are left out of the fit like stale ones
  if (!periods.empty() && !data.x_fresh.empty()) {
    const double period_ns = data.sample_time * 1e9;
    for (std::size_t k = 1; k < periods.size(); ++k)
      if (std::abs(periods[k] - period_ns) > 0.1 * period_ns) {
        for (std::size_t j = k; j < std::min(k + 2, periods.size()); ++j) data.x_fresh[j] = data.f_fresh[j] = 0;
      }
  }
  if (!(data.sample_time > 0.0)) throw std::invalid_argument(fmt::format("{}: column 't' does not increase", source));
  for (std::size_t k = 1; k < data.t.size(); ++k) {
    const double dt = data.t[k] - data.t[k - 1];
    if (std::abs(dt - data.sample_time) > 0.01 * data.sample_time)
      throw std::invalid_argument(fmt::format(
          "{}:{}: column 't' steps by {} s from {} s, not by the period {} s: the trace misses samples or is not "
          "uniformly sampled (the fit needs every sample)",
          source, k + 2, dt, data.t[k - 1], data.sample_time));
  }
  if (!cp) label_phases(data);
  return data;
}

void label_phases(IdentificationData& data, double threshold) {
  const std::size_t n = data.size();
  data.phase.assign(n, Phase::free);
  data.phases_labelled = false;
  if (n == 0) return;
  // rest: until the command first moves
  std::size_t rest_end = 0;
  while (rest_end < n && std::abs(data.x_command[rest_end] - data.x_command[0]) <= 1e-9) ++rest_end;
  const std::size_t rest_n = std::max<std::size_t>(1, std::min(rest_end, n));
  double mean = 0.0, m2 = 0.0;
  for (std::size_t k = 0; k < rest_n; ++k) mean += data.f_measured[k];
  mean /= static_cast<double>(rest_n);
  for (std::size_t k = 0; k < rest_n; ++k) m2 += (data.f_measured[k] - mean) * (data.f_measured[k] - mean);
  const double sigma = std::sqrt(m2 / static_cast<double>(rest_n));
  const double thr = threshold > 0.0 ? threshold : std::max(8.0 * sigma, 0.05);
  // contact: the first to the last sample above the threshold
  std::size_t first = n, last = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (data.f_measured[k] - mean > thr) {
      first = std::min(first, k);
      last = k;
    }
  for (std::size_t k = 0; k < n; ++k) {
    if (k < rest_end) data.phase[k] = Phase::rest;
    if (first < n && k >= first && k <= last) data.phase[k] = Phase::contact;
    if (first < n && k > last) data.phase[k] = Phase::retract;
  }
}

std::string identification_csv(const IdentificationData& data) {
  std::string out = "t,x_command,x_measured,f_measured,phase\n";
  out.reserve(out.size() + data.size() * 96);
  for (std::size_t k = 0; k < data.size(); ++k)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{}\n", data.t[k], data.x_command[k], data.x_measured[k],
                       data.f_measured[k], k < data.phase.size() ? phase_name(data.phase[k]) : "free");
  return out;
}

}  // namespace grindforce::identify
