#include "grindforce/sim/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <stdexcept>
#include <system_error>

namespace grindforce::sim {
std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      out += fmt::format("\\u{:04x}", c);
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

namespace {

std::string step_json(const StepMetrics& m, std::string_view indent) {
  return fmt::format(
      "{0}\"step_time_s\": {1},\n{0}\"f_initial_N\": {2},\n{0}\"f_desired_N\": {3},\n"
      "{0}\"peak_N\": {4},\n{0}\"overshoot_pct\": {5},\n{0}\"settled\": {6},\n"
      "{0}\"settling_time_s\": {7},\n{0}\"steady_window_start_s\": {8},\n"
      "{0}\"max_abs_error_N\": {9},\n{0}\"rms_error_N\": {10},\n{0}\"mean_error_N\": {11}",
      indent, json_number(m.step_time), json_number(m.f_initial), json_number(m.f_desired),
      json_number(m.peak), json_number(m.overshoot_pct), m.settled ? "true" : "false",
      json_number(m.settling_time), json_number(m.steady_start), json_number(m.max_abs_error),
      json_number(m.rms_error), json_number(m.mean_error));
}

// a table cell: fixed decimals, or "-" for nothing
std::string cell(double v, int decimals) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-";
}
std::string cell(const std::optional<double>& v, int decimals) { return v ? cell(*v, decimals) : ""; }

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }
std::string csv_number(const std::optional<double>& v) { return v ? csv_number(*v) : ""; }

}  // namespace

void append_trace_csv(const Trace& tr, std::string& out) {
  // std::to_chars gives the shortest round-trip decimal of each double, without locale or format
  // parsing; a row of nine values fits in 9 * 25 characters
  constexpr std::size_t kMaxRow = 9 * 25;
  const std::size_t start = out.size();
  out.resize(start + kTraceCsvHeader.size() + 1 + tr.size() * kMaxRow);
  char* p = out.data() + start;
  p = std::copy(kTraceCsvHeader.begin(), kTraceCsvHeader.end(), p);
  *p++ = '\n';
  char* const end = out.data() + out.size();
  const std::vector<double>* columns[] = {&tr.t,           &tr.f_desired,   &tr.f_reference,
                                          &tr.f_measured,  &tr.f_contact,   &tr.x_reference,
                                          &tr.x_command,   &tr.dx,          &tr.gamma};
  for (std::size_t k = 0; k < tr.size(); ++k) {
    for (const auto* column : columns) {
      p = std::to_chars(p, end, (*column)[k]).ptr;
      *p++ = ',';
    }
    p[-1] = '\n';
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
}

void append_joints_csv(const Trace& tr, std::string& out) {
  // the header: time, joints, velocities, torques, then the tool's pose
  std::string header = "t";
  for (const char* name : {"q", "qd", "tau"})
    for (int j = 1; j <= kPandaJoints; ++j) header.append(",").append(name).append(std::to_string(j));
  header += ",tool_x,tool_y,tool_z,tool_qw,tool_qx,tool_qy,tool_qz\n";
  constexpr std::size_t kMaxRow = (1 + 3 * kPandaJoints + 7) * 25;
  const std::size_t start = out.size();
  out.resize(start + header.size() + tr.arm.size() * kMaxRow);
  char* p = std::copy(header.begin(), header.end(), out.data() + start);
  char* const end = out.data() + out.size();
  // one row per sample, shortest round-trip decimals
  for (std::size_t k = 0; k < tr.arm.size(); ++k) {
    const ArmSample& a = tr.arm[k];
    p = std::to_chars(p, end, tr.t[k]).ptr;
    for (const auto* v : {&a.q, &a.qd, &a.tau})
      for (double x : *v) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    for (double x : a.tool) *p++ = ',', p = std::to_chars(p, end, x).ptr;
    *p++ = '\n';
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
}

Trace read_trace_csv(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(path.string() + ": cannot read");
  std::string text;
  char chunk[1 << 16];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, f)) > 0;) text.append(chunk, n);
  std::fclose(f);
  // the header, exactly
  const auto eol = text.find('\n');
  if (text.compare(0, eol, kTraceCsvHeader) != 0)
    throw std::runtime_error(path.string() + ": row 1: the header is not " + std::string(kTraceCsvHeader));
  Trace tr;
  std::vector<double>* columns[] = {&tr.t,          &tr.f_desired,   &tr.f_reference, &tr.f_measured, &tr.f_contact,
                                    &tr.x_reference, &tr.x_command, &tr.dx,          &tr.gamma};
  // nine numbers per row
  const char* p = text.data() + eol + 1;
  const char* const end = text.data() + text.size();
  for (std::size_t row = 2; p < end; ++row) {
    for (std::size_t c = 0; c < 9; ++c) {
      double v = 0.0;
      const auto [next, ec] = std::from_chars(p, end, v);
      const char want = c < 8 ? ',' : '\n';
      if (ec != std::errc() || next == end || *next != want)
        throw std::runtime_error(fmt::format("{}: row {}, column {}: expected a number followed by '{}'", path.string(),
                                             row, c + 1, c < 8 ? "," : "end of line"));
      columns[c]->push_back(v);
      p = next + 1;
    }
  }
  tr.delta_b.assign(tr.t.size(), 0.0);
  return tr;
}

std::string metrics_json(const Scenario& scenario, const ControllerSpec& controller,
                         const std::vector<StepMetrics>& steps, std::size_t faults) {
  std::string out = "{\n";
  out += fmt::format("  \"scenario\": {},\n  \"controller\": {},\n  \"law\": {},\n",
                     json_string(scenario.name), json_string(controller.name),
                     json_string(to_string(controller.params.law)));
  const StepMetrics first = steps.empty() ? StepMetrics{} : steps.front();
  out += fmt::format(
      "  \"overshoot_pct\": {},\n  \"settling_time_s\": {},\n  \"max_abs_error_N\": {},\n"
      "  \"rms_error_N\": {},\n  \"mean_error_N\": {},\n  \"band_N\": {},\n  \"faults\": {},\n",
      json_number(first.overshoot_pct), json_number(first.settling_time), json_number(first.max_abs_error),
      json_number(first.rms_error), json_number(first.mean_error), json_number(scenario.metrics.band), faults);
  out += "  \"steps\": [";
  for (std::size_t i = 0; i < steps.size(); ++i)
    out += fmt::format("{}\n    {{\n{}\n    }}", i == 0 ? "" : ",", step_json(steps[i], "      "));
  out += "\n  ]\n}\n";
  return out;
}

std::vector<ComparisonRow> compare_scenario(const Scenario& scenario, const RunObserver& on_run) {
  std::vector<ComparisonRow> rows;
  Trace trace;
  for (const auto& c : scenario.controllers) {
    Simulation sim(scenario, c);
    sim.run(trace);
    const auto steps = evaluate(scenario, trace);
    if (on_run) on_run(c, trace, steps);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      ComparisonRow row;
      row.scenario = scenario.name;
      row.controller = i == 0 ? c.name : fmt::format("{}@{}s", c.name, steps[i].step_time);
      row.metrics = steps[i];
      row.faults = trace.faults;
      if (i < c.paper.overshoot_pct.size()) row.paper_overshoot_pct = c.paper.overshoot_pct[i];
      if (i < c.paper.error_N.size()) row.paper_error_N = c.paper.error_N[i];
      rows.push_back(row);
    }
  }
  return rows;
}

std::string comparison_csv(const std::vector<ComparisonRow>& rows) {
  std::string out =
      "scenario,controller,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,"
      "paper_overshoot_pct,paper_error_N\n";
  for (const auto& r : rows)
    out += fmt::format("{},{},{},{},{},{},{},{}\n", r.scenario, r.controller,
                       csv_number(r.metrics.overshoot_pct), csv_number(r.metrics.settling_time),
                       csv_number(r.metrics.max_abs_error), csv_number(r.metrics.rms_error),
                       csv_number(r.paper_overshoot_pct), csv_number(r.paper_error_N));
  return out;
}

std::string comparison_markdown(const std::vector<ComparisonRow>& rows) {
  std::string out;
  std::string current;
  for (const auto& r : rows) {
    // a heading and a table header at each new scenario
    if (r.scenario != current) {
      current = r.scenario;
      out += fmt::format("{}## {}\n\n", out.empty() ? "" : "\n", r.scenario);
      out += "| controller | overshoot % | settling time s | max abs error N | RMS error N | paper overshoot % | paper error N |\n";
      out += "|---|---:|---:|---:|---:|---:|---:|\n";
    }
    const std::string settling = r.metrics.settled ? cell(r.metrics.settling_time, 3) : "never";
    out += fmt::format("| {}{} | {} | {} | {} | {} | {} | {} |\n", r.controller,
                       r.faults > 0 ? fmt::format(" ({} faults)", r.faults) : "",
                       cell(r.metrics.overshoot_pct, 2), settling, cell(r.metrics.max_abs_error, 3),
                       cell(r.metrics.rms_error, 3), cell(r.paper_overshoot_pct, 2), cell(r.paper_error_N, 3));
  }
  return out;
}

OutputBatch::~OutputBatch() {
  std::error_code ec;
  for (const auto& [temp, target] : staged_) std::filesystem::remove(temp, ec);
}

void OutputBatch::add(const std::filesystem::path& path, std::string_view content) {
  // one target, one content
  for (const auto& [temp, target] : staged_)
    if (target == path) throw std::runtime_error(path.string() + ": staged twice in one batch");
  // stage beside the target, so the final rename stays on one file system
  const std::filesystem::path temp = path.string() + fmt::format(".tmp-{}", static_cast<long>(::getpid()));
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(path.string() + ": cannot create the file");
  staged_.emplace_back(temp, path);
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) throw std::runtime_error(path.string() + ": write failed");
}

void OutputBatch::commit() {
  // refuse before the first rename what would make a later one fail
  for (const auto& [temp, target] : staged_)
    if (std::filesystem::is_directory(target))
      throw std::runtime_error(target.string() + ": is a directory; nothing was written");
  for (const auto& [temp, target] : staged_) {
    std::error_code ec;
    std::filesystem::rename(temp, target, ec);
    if (ec) throw std::runtime_error(target.string() + ": cannot move into place: " + ec.message());
  }
  staged_.clear();
}

}  // namespace grindforce::sim
