#include "grindforce/report/run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "gnuplot.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/report/report.hpp"

namespace grindforce::report {
namespace fs = std::filesystem;
namespace {

using detail::gp_quote;
using detail::gp_string;
using detail::GpFigure;

// a file's text through the bounded reader, its refusals as runtime errors
std::string read_file(const fs::path& path, std::size_t limit, const char* what) {
  try {
    return io::read_text_file(path, limit, what);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

// the first line of a file (at most 4 KiB)
std::string first_line(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return "";
  std::string line(4096, '\0');
  const std::size_t n = std::fread(line.data(), 1, line.size(), f);
  std::fclose(f);
  line.resize(n);
  return line.substr(0, line.find('\n'));
}

// the comma-separated fields of one line
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// the 1-based column of `name` in a header, 0 when absent
std::size_t column_of(const std::vector<std::string_view>& header, std::string_view name) {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? 0 : static_cast<std::size_t>(it - header.begin()) + 1;
}

// a number field; false when it is not one
bool number(std::string_view text, double& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

// the value after `"key": ` in a JSON text, as written (an object, a number, a string, null)
std::string json_value(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return "";
  std::size_t start = at + key.size() + 4, end = start;
  if (json[start] == '{') {
    // to the brace that closes this one
    for (int depth = 0; end < json.size(); ++end) {
      depth += json[end] == '{' ? 1 : json[end] == '}' ? -1 : 0;
      if (depth == 0) break;
    }
    ++end;
  } else if (json[start] == '"') {
    end = json.find('"', start + 1) + 1;
  } else {
    end = json.find_first_of(",\n}", start);
  }
  return json.substr(start, end - start);
}

// an HTML-safe copy of the text
std::string escaped(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

bool is_run_directory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "stats.json", ec) || !fs::is_regular_file(dir / "trace.csv", ec)) return false;
  return first_line(dir / "trace.csv").rfind("cycle,", 0) == 0;
}

RunTraceSummary summarize_run_trace(const fs::path& trace_csv, double band) {
  const std::string text = read_file(trace_csv, io::kMaxTraceBytes, "run trace");
  RunTraceSummary s;
  s.band = band;
  // the header, read by name
  const auto eol = text.find('\n');
  const auto header = fields_of(std::string_view(text).substr(0, eol));
  const std::size_t c_cycle = column_of(header, "cycle"), c_t = column_of(header, "t"),
                    c_fd = column_of(header, "f_desired"), c_fm = column_of(header, "f_measured"),
                    c_fc = column_of(header, "f_contact"), c_state = column_of(header, "state"),
                    c_fault = column_of(header, "fault");
  if (eol == std::string::npos || c_cycle != 1 || c_t == 0 || c_fd == 0 || c_fm == 0 || c_state == 0 || c_fault == 0)
    throw std::runtime_error(trace_csv.string() +
                             ": row 1: not a run's trace (its header needs cycle, t, f_desired, f_measured, state, "
                             "fault)");
  s.has_measured_position = column_of(header, "x_measured") != 0;
  // every row: the band's entry, the errors after it, the state's changes
  double sum_sq = 0.0;
  std::uint64_t counted = 0, within = 0;
  std::string_view state = "active";
  std::size_t row = 1;
  for (std::size_t at = eol + 1; at < text.size(); ++row) {
    const auto next = text.find('\n', at);
    const auto line = std::string_view(text).substr(at, next == std::string::npos ? std::string::npos : next - at);
    at = next == std::string::npos ? text.size() : next + 1;
    if (line.empty()) continue;
    const auto f = fields_of(line);
    double cycle = 0.0, t = 0.0, fd = 0.0, fm = 0.0;
    if (f.size() != header.size() || !number(f[c_cycle - 1], cycle) || !number(f[c_t - 1], t) || !number(f[c_fd - 1], fd))
      throw std::runtime_error(
          fmt::format("{}: row {}: not {} fields of a run's trace", trace_csv.string(), row + 1, header.size()));
    ++s.cycles;
    s.duration = t;
    if (c_fc != 0 && !f[c_fc - 1].empty()) s.has_contact_force = true;
    const bool active = f[c_state - 1] == "active";
    if (f[c_state - 1] != state) {
      s.state_changes.push_back(
          {static_cast<std::uint64_t>(cycle), t, std::string(f[c_state - 1]), std::string(f[c_fault - 1])});
      state = f[c_state - 1];
    }
    // a cycle without a valid sample (an empty or non-finite force) has no error to count
    if (!number(f[c_fm - 1], fm) || !std::isfinite(fm)) continue;
    const double e = std::abs(fm - fd);
    if (s.first_in_band < 0.0 && e <= band) s.first_in_band = t;
    if (s.first_in_band < 0.0 || !active) continue;
    ++counted;
    within += e <= band ? 1 : 0;
    s.max_error_after_band = std::max(s.max_error_after_band, e);
    sum_sq += e * e;
  }
  if (counted > 0) {
    s.in_band_fraction = static_cast<double>(within) / static_cast<double>(counted);
    s.rms_error_after_band = std::sqrt(sum_sq / static_cast<double>(counted));
  }
  return s;
}

std::vector<fs::path> plot_run(const fs::path& dir, double band) {
  detail::require_gnuplot();
  const fs::path trace = dir / "trace.csv";
  const RunTraceSummary s = summarize_run_trace(trace, band);
  const std::string stats = read_file(dir / "stats.json", io::kMaxSmallOutputBytes, "run statistics");
  // the trace's columns by name, for gnuplot's `using`
  const std::string head = first_line(trace);
  const auto header = fields_of(head);
  const auto col = [&](const char* name) { return column_of(header, name); };
  const std::string data = gp_quote(trace);
  const std::string title = dir.filename().string() + " (grindforce run)";
  // the force against f_d and its band, the true contact force when the hardware reported it
  std::string force = fmt::format(
      "set title {0} noenhanced\nset xlabel 'time t [s]'\nset ylabel 'force [N]'\n"
      "plot {1} skip 1 using {2}:(${3}-{4}):(${3}+{4}) with filledcurves fc rgb '#bfe3bf' fs solid 0.5 noborder "
      "title '±{4} N band', \\\n  {1} skip 1 using {2}:{3} with lines dt 2 lw 2 lc rgb 'black' title 'f_d (desired)', "
      "\\\n  {1} skip 1 using {2}:{5} with lines lw 1.5 lc rgb '#2ca02c' title 'f_m (measured)'",
      gp_string(title + ": force"), data, col("t"), col("f_desired"), band, col("f_measured"));
  if (s.has_contact_force)
    force += fmt::format(", \\\n  {} skip 1 using {}:{} with lines lw 1 lc rgb '#d62728' title 'f_e (true contact)'",
                         data, col("t"), col("f_contact"));
  // the commanded, reference and measured positions
  std::string position = fmt::format(
      "set title {0} noenhanced\nset xlabel 'time t [s]'\nset ylabel 'position along the force axis [mm]'\n"
      "plot {1} skip 1 using {2}:(${3}*1000) with lines lw 2 lc rgb '#1f77b4' title 'x_c (commanded)', \\\n"
      "  {1} skip 1 using {2}:(${4}*1000) with lines dt 2 lw 1.5 lc rgb 'black' title 'x_r (reference)'",
      gp_string(title + ": position"), data, col("t"), col("x_command"), col("x_reference"));
  if (s.has_measured_position)
    position += fmt::format(
        ", \\\n  {} skip 1 using {}:(${}*1000) with lines lw 1.5 lc rgb '#ff7f0e' title 'x_m "
        "(measured)'",
        data, col("t"), col("x_measured"));
  // the supervisor's state as a level, every change marked with its cause
  std::string labels;
  for (const StateChange& c : s.state_changes)
    labels += fmt::format("set label {} at {},{} offset 0.5,0.6 noenhanced\n",
                          gp_string(c.state + (c.fault == "none" ? "" : " (" + c.fault + ")")), c.t,
                          c.state == "active" ? 0
                          : c.state == "hold" ? 1
                                              : 2);
  const std::string state = fmt::format(
      "set title {0} noenhanced\nset xlabel 'time t [s]'\nset ylabel 'supervisor'\nset yrange [-0.5:2.8]\n"
      "set ytics ('active' 0, 'hold' 1, 'retract' 2)\n{1}"
      "plot {2} skip 1 using {3}:(strcol({4}) eq 'active' ? 0 : strcol({4}) eq 'hold' ? 1 : 2) with steps lw 2 "
      "lc rgb '#9467bd' title 'state'",
      gp_string(title + ": safety supervisor"), labels, data, col("t"), col("state"));
  // the period's and the latency's histograms, 10 us bins
  const std::string timing = fmt::format(
      "set multiplot layout 1,2 title {0} noenhanced\nset style fill solid 0.6\nset boxwidth 10\nunset key\n"
      "set logscale y\n"
      "bin(x) = 10 * floor(x / 10)\nset xlabel 'period [us]'\nset ylabel 'cycles'\nset title 'period'\n"
      "plot {1} every ::2 using (bin(${2}/1000.0)):(1.0) smooth frequency with boxes lc rgb '#1f77b4' notitle\n"
      "set xlabel 'robot link latency [us]'\nset title 'latency'\n"
      "plot {1} every ::1 using (${3} < 0 ? 1/0 : bin(${3}/1000.0)):(1.0) smooth frequency with boxes "
      "lc rgb '#ff7f0e' notitle",
      gp_string(title + ": timing"), data, col("period_ns"), col("latency_ns"));
  std::vector<fs::path> files =
      detail::render(dir, {GpFigure{"run-force", 1400, 800, force}, GpFigure{"run-position", 1400, 800, position},
                           GpFigure{"run-state", 1400, 600, state}, GpFigure{"run-timing", 1400, 600, timing}});
  // the report: the summary, the faults, the statistics, the figures inline
  std::string html = fmt::format(
      "<!DOCTYPE html>\n<html>\n<head><meta charset=\"utf-8\"><title>{0}</title>\n<style>body{{font-family:sans-serif;"
      "max-width:1100px;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:3px 8px;"
      "text-align:left}}img{{max-width:100%}}</style></head>\n<body>\n<h1>{0}</h1>\n<h2>Force</h2>\n<table>\n",
      escaped(title));
  const auto row = [&](const std::string& name, const std::string& value) {
    html += "<tr><th>" + escaped(name) + "</th><td>" + escaped(value) + "</td></tr>\n";
  };
  row("cycles", fmt::format("{} ({:.3f} s)", s.cycles, s.duration));
  row("first within the band", s.first_in_band < 0.0 ? std::string("never") : fmt::format("{:.3f} s", s.first_in_band));
  row(fmt::format("active cycles within ±{} N after it", band), fmt::format("{:.2f} %", 100.0 * s.in_band_fraction));
  row("max / RMS |f_m - f_d| after it",
      fmt::format("{:.3f} N / {:.3f} N", s.max_error_after_band, s.rms_error_after_band));
  row("mean force over the last 0.5 s", json_value(stats, "f_measured_final_mean_N") + " N");
  html += "</table>\n<h2>Supervisor</h2>\n<table>\n";
  row("final state", json_value(stats, "final_state"));
  row("fault", json_value(stats, "fault") + " at cycle " + json_value(stats, "fault_cycle"));
  row("interrupted", json_value(stats, "interrupted"));
  row("contact losses", json_value(stats, "contact_losses"));
  for (const StateChange& c : s.state_changes)
    row(fmt::format("cycle {} (t = {:.3f} s)", c.cycle, c.t), c.state + (c.fault == "none" ? "" : ": " + c.fault));
  html += "</table>\n<h2>Packets and timing</h2>\n<table>\n";
  for (const char* key : {"packets", "period", "latency", "wakeup", "deadline_misses", "stale_cycles", "log_overflows",
                          "robot_late_answers", "realtime_scheduling", "memory_locked"})
    row(key, json_value(stats, key));
  html += "</table>\n";
  for (const auto& f : files)
    if (f.extension() == ".png")
      html += "<figure><img alt=\"" + escaped(f.stem().string()) + "\" src=\"data:image/png;base64," +
              base64(read_file(f, io::kMaxFigureBytes, "figure")) + "\"><figcaption>" + escaped(f.stem().string()) +
              "</figcaption></figure>\n";
  html += "</body>\n</html>\n";
  io::OutputBatch batch;
  batch.add(dir / "report.html", html);
  batch.commit();
  files.push_back(dir / "report.html");
  return files;
}

}  // namespace grindforce::report
