#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <string>

#include "grindforce/study/study.hpp"

namespace grindforce::study {
namespace {

// a CSV field, quoted when it holds a comma, a quote or a line break
std::string field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// a number for the CSV: exact, empty when NaN
std::string exact(double v) { return std::isnan(v) ? std::string() : fmt::format("{:.17g}", v); }

// overrides as "KEY=VALUE KEY=VALUE"
std::string joined(const std::vector<sim::Override>& set, const std::string& separator = " ") {
  std::string out;
  for (const auto& o : set) out += (out.empty() ? "" : separator) + o.key + "=" + o.value;
  return out;
}

// a metric's value for the tables: "never" for +inf
std::string shown(double v, const std::string& metric) {
  if (std::isinf(v)) return "never";
  if (metric == "overshoot_pct") return fmt::format("{:.2f} %", v);
  if (metric == "settling_time_s") return fmt::format("{:.3f} s", v);
  return fmt::format("{:.3f} N", v);
}

// the metric's name in prose
std::string title(const std::string& metric) {
  if (metric == "overshoot_pct") return "overshoot";
  if (metric == "settling_time_s") return "settling time";
  return "steady max |error|";
}

// text for HTML: &, <, > and " escaped, `code` as <code>
std::string escaped(const std::string& text) {
  std::string out;
  bool code = false;
  for (const char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else if (c == '`')
      out += (code = !code) ? "<code>" : "</code>";
    else
      out += c;
  }
  return out;
}

// a Markdown table row's cells ("| a | b |"), split on " | " so a cell may hold "|error|"
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> out;
  const std::string inner = line.substr(2, line.size() >= 4 ? line.size() - 4 : 0);
  for (std::size_t start = 0;;) {
    const auto bar = inner.find(" | ", start);
    out.push_back(inner.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
    if (bar == std::string::npos) return out;
    start = bar + 3;
  }
}

}  // namespace

std::string study_csv(const StudyResult& r) {
  // the header: the cell's parameters by their scenario keys
  std::string csv = "protocol,cell,law,controller";
  for (const auto& p : r.family.parameters) csv += "," + p.key;
  csv +=
      ",stable_with_margin,stable,spectral_radius,overshoot_pct,settling_time_s,max_abs_error_N,rms_error_N,evaluations,"
      "set,reason\n";
  // one row per outcome
  for (const auto& o : r.outcomes) {
    csv += fmt::format("{},{},{},{}", protocol_letter(o.protocol), o.cell, o.law, o.controller);
    for (const auto& ov : r.cells[o.cell].overrides) csv += "," + ov.value;
    const StepMetrics& m = o.metrics;
    csv += fmt::format(",{},{},{}", o.with_margin ? "true" : "false", o.stable ? "true" : "false",
                       exact(o.spectral_radius));
    if (o.stable)
      csv += fmt::format(",{},{},{},{}", exact(m.overshoot_pct), exact(m.settling_time), exact(m.max_abs_error),
                         exact(m.rms_error));
    else
      csv += ",,,,";
    csv += fmt::format(",{},{},{}\n", o.evaluations, field(joined(o.set)), field(o.reason));
  }
  return csv;
}

std::string study_markdown(const StudyResult& r) {
  const StudyOptions& opt = r.options;
  std::string md = fmt::format("# Study: {} ({} cells)\n\n{}\n\n", r.family.name, opt.cells, r.family.description);
  // the family and the run
  md += fmt::format("Base scenario: `{}`. Drawn per cell (seed {}):\n\n| key | distribution | range |\n|---|---|---|\n",
                    r.family.base, opt.seed);
  for (const auto& p : r.family.parameters) {
    md += fmt::format("| `{}` | {} | {} |\n", p.key, io::name_of(kDistributionNames, p.distribution),
                      p.distribution == Distribution::fixed ? fmt::format("{:g}", p.lo)
                                                            : fmt::format("{:g} .. {:g}", p.lo, p.hi));
  }
  md += fmt::format(
      "\nLaws: {}. Tunings: {} candidates each (tune's engine, its cost, its ranges k_e/3..3 k_e and delay +-1 for "
      "(b), the margin {:g}); (c) trains on {} cells of a separate sample and is evaluated on the study's cells. "
      "{:.1f} s on {} thread(s).\n\n",
      fmt::join(opt.laws, ", "), opt.evaluations, opt.margin, opt.training, r.elapsed_s, r.jobs);
  // per protocol: the fraction stable, the spreads
  for (const Protocol protocol : opt.protocols) {
    md += fmt::format("## Protocol {}\n\n", protocol_label(protocol));
    if (protocol == Protocol::family)
      for (const auto& s : r.family_sets)
        md += fmt::format("- {} family-wide set: {} ({}; worst training cost {:.4g})\n", s.law, joined(s.set, ", "),
                          s.feasible ? "feasible on every training cell" : "NOT feasible: " + s.rejection, s.cost);
    if (protocol == Protocol::family) md += "\n";
    md += "| law | stable with margin | stable (measured) |";
    for (const auto& m : study_metrics()) md += fmt::format(" {} median / p90 / worst |", title(m));
    md += "\n|---|---|---|";
    for (std::size_t i = 0; i < study_metrics().size(); ++i) md += "---|";
    md += "\n";
    for (const auto& law : opt.laws) {
      std::size_t stable = 0, margin = 0;
      for (std::size_t c = 0; c < opt.cells; ++c) {
        const Outcome* o = r.find(protocol, c, law);
        if (o != nullptr && o->stable) ++stable;
        if (o != nullptr && o->with_margin) ++margin;
      }
      const double cells = static_cast<double>(opt.cells);
      md += fmt::format("| {} | {}/{} ({:.0f} %){} | {}/{} ({:.0f} %){} |", law, margin, opt.cells,
                        100.0 * static_cast<double>(margin) / cells, margin == 0 ? " **on no cell**" : "", stable,
                        opt.cells, 100.0 * static_cast<double>(stable) / cells,
                        stable == 0 ? " **unstable on every cell**" : "");
      for (const auto& m : study_metrics()) {
        std::vector<double> values;
        for (std::size_t c = 0; c < opt.cells; ++c)
          if (const Outcome* o = r.find(protocol, c, law))
            if (const auto v = metric_of(*o, m)) values.push_back(*v);
        const Spread s = spread(values);
        md += s.n == 0 ? std::string(" - |")
                       : fmt::format(" {} / {} / {} |", shown(s.median, m), shown(s.p90, m), shown(s.worst, m));
      }
      md += "\n";
    }
    // the paired comparisons
    md +=
        "\nPaired, A against B on the same cells (win rate: A stable where B is not, or lower; ties count half; "
        "difference A - B: mean over the cells where both are stable and settle, bootstrap 95 % interval):\n\n"
        "| A | B | metric | win rate | mean A - B [95 % CI] | n | A is |\n|---|---|---|---|---|---|---|\n";
    for (std::size_t a = 0; a < opt.laws.size(); ++a) {
      for (std::size_t b = a + 1; b < opt.laws.size(); ++b) {
        const std::vector<std::string> metrics = study_metrics();
        for (std::size_t k = 0; k < metrics.size(); ++k) {
          const std::string& m = metrics[k];
          std::vector<std::optional<double>> va, vb;
          for (std::size_t c = 0; c < opt.cells; ++c) {
            va.push_back(metric_of(*r.find(protocol, c, opt.laws[a]), m));
            vb.push_back(metric_of(*r.find(protocol, c, opt.laws[b]), m));
          }
          const Paired p = paired(va, vb, opt.resamples, opt.seed + 1000003 * (a * 64 + b * 4 + k + 1));
          md += fmt::format("| {} | {} | {} | {:.0f} % | {} | {} | {} |\n", opt.laws[a], opt.laws[b], title(m),
                            100.0 * p.win_rate,
                            p.both == 0 ? std::string("-")
                                        : fmt::format("{:.4g} [{:.4g}, {:.4g}]", p.mean_diff, p.lo, p.hi),
                            p.both, p.verdict());
        }
      }
    }
    md += "\n";
  }
  md +=
      "Every row of study.csv reproduces with `grindforce simulate DIR/base.yaml --set KEY=VALUE ...`: the cell's "
      "parameters (its columns, by their scenario keys) and, for (b) and (c), the row's `set`.\n";
  return md;
}

std::string study_html(const StudyResult& result, bool figures) {
  std::string html = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Study: " + escaped(result.family.name) +
                     "</title><style>body{font-family:sans-serif;max-width:1400px;margin:auto}table{border-collapse:"
                     "collapse}td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>\n";
  // study.md, line by line: headings, list items, tables, paragraphs
  std::istringstream md(study_markdown(result));
  std::string line;
  bool table = false, header = false, list = false;
  while (std::getline(md, line)) {
    const bool row = line.rfind("|", 0) == 0;
    if (table && !row) html += "</table>\n", table = false;
    if (list && line.rfind("- ", 0) != 0) html += "</ul>\n", list = false;
    if (row) {
      if (line.rfind("|---", 0) == 0) continue;
      if (!table) html += "<table>\n", table = true, header = true;
      html += "<tr>";
      for (const auto& cell : cells_of(line))
        html += (header ? "<th>" : "<td>") + escaped(cell) + (header ? "</th>" : "</td>");
      html += "</tr>\n";
      header = false;
    } else if (line.rfind("## ", 0) == 0) {
      html += "<h2>" + escaped(line.substr(3)) + "</h2>\n";
    } else if (line.rfind("# ", 0) == 0) {
      html += "<h1>" + escaped(line.substr(2)) + "</h1>\n";
    } else if (line.rfind("- ", 0) == 0) {
      if (!list) html += "<ul>\n", list = true;
      html += "<li>" + escaped(line.substr(2)) + "</li>\n";
    } else if (!line.empty()) {
      html += "<p>" + escaped(line) + "</p>\n";
    }
  }
  if (table) html += "</table>\n";
  if (list) html += "</ul>\n";
  // the figures, inline
  if (figures) {
    html += "<h2>Figures</h2>\n";
    for (const auto& metric : study_metrics()) html += "<p><img src=\"study-" + metric + ".svg\"></p>\n";
    for (const Protocol protocol : result.options.protocols)
      html += "<p><img src=\"study-failures-" + protocol_letter(protocol) + ".svg\"></p>\n";
  }
  return html + "</body></html>\n";
}

}  // namespace grindforce::study
