#include "grindforce/report/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>

#include "grindforce/io/text_file.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/sim/scenario_names.hpp"

namespace grindforce::report {
namespace fs = std::filesystem;
namespace {

// a document as blocks, rendered both to Markdown and to HTML
struct Block {
  enum class Kind { heading, paragraph, bullets, table, image } kind;
  int level{2};
  std::string text;                            // heading, paragraph, image caption
  std::vector<std::string> items;              // bullets, table header
  std::vector<std::vector<std::string>> rows;  // table rows
  fs::path image;                              // relative to the report's directory
};

Block heading(int level, std::string text) { return {Block::Kind::heading, level, std::move(text), {}, {}, {}}; }
Block paragraph(std::string text) { return {Block::Kind::paragraph, 0, std::move(text), {}, {}, {}}; }
Block bullets(std::vector<std::string> items) { return {Block::Kind::bullets, 0, {}, std::move(items), {}, {}}; }
Block table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows) {
  return {Block::Kind::table, 0, {}, std::move(header), std::move(rows), {}};
}
Block image(fs::path path, std::string caption) {
  return {Block::Kind::image, 0, std::move(caption), {}, {}, std::move(path)};
}

std::string num(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; }
std::string num(const std::optional<double>& v, int decimals) { return v ? num(*v, decimals) : ""; }
std::string g(double v) { return fmt::format("{:g}", v); }

// the rows of one scenario, by controller label
std::map<std::string, const sim::ComparisonRow*> rows_of(const ReportInput& in, const std::string& scenario) {
  std::map<std::string, const sim::ComparisonRow*> out;
  for (const auto& r : in.rows)
    if (r.scenario == scenario) out[r.controller] = &r;
  return out;
}

// the plant, sensor and timing of a scenario as label/value rows
std::vector<std::vector<std::string>> plant_rows(const sim::Scenario& s) {
  const auto& robot = s.plant.robot;
  const auto& env = s.plant.environment;
  const auto& surf = env.surface;
  const auto& sensor = s.sensor;
  std::string surface(io::name_of(sim::kSurfaceProfileNames, surf.profile));
  if (surf.profile == sim::SurfaceProfile::slope) surface += fmt::format(", {:g} deg", surf.angle_deg);
  if (surf.profile == sim::SurfaceProfile::arc)
    surface += fmt::format(", R = {:g} m, apex at {:g} m, {}", surf.radius, surf.center,
                           surf.convex ? "convex" : "concave");
  if (surf.profile == sim::SurfaceProfile::sinusoid)
    surface += fmt::format(", amplitude {:g} m, wavelength {:g} m", surf.amplitude, surf.wavelength);
  surface += fmt::format("; feed {:g} m/s", surf.feed_speed);
  std::string disturbance(io::name_of(sim::kDisturbanceNames, env.disturbance.kind));
  if (env.disturbance.kind == sim::DisturbanceKind::step)
    disturbance += fmt::format(", {:+g} N/m from {:g} s", env.disturbance.delta, env.disturbance.start);
  if (env.disturbance.kind == sim::DisturbanceKind::sinusoid)
    disturbance += fmt::format(", ±{:g} N/m at {:g} Hz from {:g} s", env.disturbance.amplitude,
                               env.disturbance.frequency_hz, env.disturbance.start);
  const std::string desired = std::isinf(s.force.step_time)
                                  ? fmt::format("{:g} N", s.force.desired)
                                  : fmt::format("{:g} N, then {:g} N from {:g} s", s.force.desired, s.force.step_value,
                                                s.force.step_time);
  // the plant's row of the plant table, with the tool pad's own numbers
  std::string model = "1-D: the robot's position loop pressing the workpiece's spring contact";
  if (s.plant.model == sim::PlantKind::panda) model = "the Panda arm in MuJoCo, the contact in its tool frame";
  if (s.plant.model == sim::PlantKind::pad)
    model = fmt::format(
        "tool pad (k_pad = {:g} N/m, c_pad = {:g} N s/m, face mass {:g} kg) in series with the "
        "workpiece, the sensor reading the force in the pad",
        s.plant.pad.stiffness, s.plant.pad.damping, s.plant.pad.mass);
  return {
      {"plant", model},
      {"duration, sample time", fmt::format("{:g} s, {:g} s", s.duration, s.sample_time)},
      {"desired force", desired},
      {"robot position loop", robot.model == sim::PositionLoopKind::ideal
                                  ? fmt::format("ideal, {} samples of delay", robot.delay_samples)
                                  : fmt::format("second order, {:g} Hz, damping ratio {:g}, {} samples of delay",
                                                robot.natural_frequency_hz, robot.damping_ratio, robot.delay_samples)},
      {"contact", fmt::format("k_e = {:g} N/m, c_e = {:g} N s/m, initial gap {:g} mm", env.stiffness, env.damping,
                              1000.0 * s.plant.gap)},
      {"surface", surface},
      {"stiffness disturbance", disturbance},
      {"sensor", sensor.model == sim::SensorModelKind::ideal
                     ? std::string("ideal")
                     : fmt::format("noise {:g} N, bias {:g} N, {}, low-pass {}, {} samples of delay, seed {}",
                                   sensor.noise_std, sensor.bias,
                                   sensor.bits > 0 ? fmt::format("{} bits over ±{:g} N", sensor.bits, sensor.range)
                                                   : std::string("no quantisation"),
                                   sensor.cutoff_hz > 0.0 ? fmt::format("{:g} Hz", sensor.cutoff_hz) : std::string("off"),
                                   sensor.delay_samples, s.seed)},
  };
}

// the contact transition's reading a controller runs
std::string reading(const ImpedanceParams& p) {
  if (!law_traits(p.law).adaptive) return "—";
  std::string r = p.adapt_from_contact ? fmt::format("adapts from contact ({:g} N)", p.contact_threshold)
                                       : std::string("adapts from t = 0");
  return r + (p.use_ntd ? ", on f_r" : ", on f_d");
}

// the plant a scenario runs on, in a few words
std::string plant_summary(const sim::Scenario& s) {
  const auto& e = s.plant.environment;
  if (s.plant.model == sim::PlantKind::panda)
    return fmt::format("Panda arm, {:g} N/m, {:g} N·s/m", e.stiffness, e.damping);
  const auto& r = s.plant.robot;
  const std::string robot = r.model == sim::PositionLoopKind::ideal
                                ? std::string("ideal robot")
                                : fmt::format("{:g} Hz ζ {:g} robot", r.natural_frequency_hz, r.damping_ratio);
  const std::string pad = s.plant.model == sim::PlantKind::pad
                              ? fmt::format("tool pad {:g} N/m in series with ", s.plant.pad.stiffness)
                              : std::string();
  return fmt::format("{}{:g} N/m, {:g} N·s/m, {:g} mm gap, {}, {} + {} samples of delay", pad, e.stiffness, e.damping,
                     1e3 * s.plant.gap, robot, r.delay_samples, s.sensor.delay_samples);
}

// (ours - paper) / paper as a signed percentage, or empty
std::string relative(double ours, const std::optional<double>& paper) {
  if (!paper || *paper == 0.0) return "";
  return fmt::format("{:+.1f} %", 100.0 * (ours - *paper) / *paper);
}

// one row per reported overshoot: ours, the paper's, the reading and plant, the default reading's
std::vector<std::vector<std::string>> figure_rows(const ReportInput& in) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : in.rows) {
    if (!r.paper_overshoot_pct) continue;
    const sim::Scenario* s = nullptr;
    for (const auto& sc : in.scenarios)
      if (sc.name == r.scenario) s = &sc;
    if (s == nullptr) continue;
    const std::string base = r.controller.substr(0, r.controller.find('@'));
    const sim::ControllerSpec* c = s->find_controller(base);
    std::string other, other_diff;
    for (const auto& d : in.default_rows)
      if (d.scenario == r.scenario && d.controller == r.controller && c != nullptr && law_traits(c->params.law).adaptive)
        other = num(d.metrics.overshoot_pct, 2), other_diff = relative(d.metrics.overshoot_pct, r.paper_overshoot_pct);
    rows.push_back({r.scenario, r.controller, num(r.paper_overshoot_pct, 2), num(r.metrics.overshoot_pct, 2),
                    relative(r.metrics.overshoot_pct, r.paper_overshoot_pct), c ? reading(c->params) : "",
                    plant_summary(*s), other, other_diff});
  }
  return rows;
}

// the controllers' parameters, one row each
std::vector<std::vector<std::string>> controller_rows(const sim::Scenario& s) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : s.controllers) {
    const ImpedanceParams& p = c.params;
    const auto reads = [&](LawParameterGroup group) { return law_reads(p.law, group, p.use_ntd); };
    const bool adaptive = reads(LawParameterGroup::adaptation), pid = reads(LawParameterGroup::pid);
    rows.push_back({c.name, std::string(to_string(p.law)), g(p.m), g(p.b), g(p.k), adaptive ? g(p.sigma) : "",
                    pid ? g(p.kp) : "", pid ? g(p.kd) : "", pid ? g(p.ki) : "",
                    reads(LawParameterGroup::feedforward) ? g(p.feedforward_compliance) : "",
                    p.use_ntd ? fmt::format("r = {:g}, h = {:g}", p.r, p.h) : "off",
                    adaptive ? std::string(p.adaptation == DampingAdaptation::product ? "product" : "literal λ") +
                                   (p.adapt_from_contact ? ", from contact" : ", from t = 0")
                             : "",
                    p.approach_speed > 0.0 ? fmt::format("{:g} mm/s", 1e3 * p.approach_speed) : "off"});
  }
  return rows;
}

// the whole document
std::vector<Block> document(const ReportInput& in) {
  std::vector<Block> doc;
  doc.push_back(heading(1, "grindforce comparison report"));
  doc.push_back(paragraph(
      "The laws of the law table (CIC, AVIC and DPAVIC of Wu, Guo & Sun, Applied Sciences 2023, and the admittance "
      "law) on each scenario's plant (the 1-D contact simulator, a tool pad in series with the workpiece, or the "
      "Panda arm in MuJoCo), each scenario with the paper's parameter sets. Metrics on the true contact force: "
      "overshoot relative to the desired force, settling time into the band, max and RMS error over the steady "
      "window. The paper's experimental plant is not published; each scenario states the plant it assumes "
      "(below, and in its YAML file)."));
  // the summary: the paper's claims against our figures
  doc.push_back(heading(2, "Summary: where we match the paper"));
  std::vector<std::string> matched, missed;
  for (const auto& f : summarize(in))
    (f.holds ? matched : missed).push_back(fmt::format("{}: {} — {}", f.scenario, f.claim, f.detail));
  doc.push_back(paragraph(fmt::format("{} of the paper's claims hold here, {} do not.", matched.size(), missed.size())));
  if (!matched.empty()) {
    doc.push_back(heading(3, "Claims that hold"));
    doc.push_back(bullets(matched));
  }
  if (!missed.empty()) {
    doc.push_back(heading(3, "Claims that do not hold"));
    doc.push_back(bullets(missed));
  }
  // ours against the paper's, figure by figure, and under the spec's default reading
  doc.push_back(heading(2, "Ours against the paper's, figure by figure"));
  doc.push_back(paragraph(
      "Every overshoot the paper reports, ours beside it with the relative difference (ours − paper) / paper, the "
      "reading of the contact transition the run used and the plant it ran on (each scenario's YAML header gives "
      "the plant's reasons); where the scenario's reading is not the spec's default (adaptation from t = 0, AVIC on "
      "f_d), the default reading's figure beside it. Every overshoot is taken relative to the step, "
      "max(0, (peak − f_d) / (f_d − f_0)) (the spec's definition), on the true contact force; paper-2-ntd's "
      "header gives Section 2's figures relative to the final force as well."));
  doc.push_back(table({"scenario", "controller", "paper %", "ours %", "difference", "reading", "plant",
                       "default reading %", "difference"},
                      figure_rows(in)));
  // a section per scenario
  for (const auto& s : in.scenarios) {
    doc.push_back(heading(2, s.name));
    if (!s.description.empty()) doc.push_back(paragraph(s.description));
    // the results; a column for the disturbance's peak where the plant has one
    const auto onset = std::find_if(in.rows.begin(), in.rows.end(), [&](const sim::ComparisonRow& r) {
      return r.scenario == s.name && r.metrics.disturbed();
    });
    const bool disturbed = onset != in.rows.end();
    std::vector<std::vector<std::string>> results;
    for (const auto& r : in.rows) {
      if (r.scenario != s.name) continue;
      results.push_back({r.controller, num(r.metrics.overshoot_pct, 2),
                         r.metrics.settled ? num(r.metrics.settling_time, 3) : "never", num(r.metrics.max_abs_error, 3),
                         num(r.metrics.rms_error, 3), num(r.paper_overshoot_pct, 2), num(r.paper_error_N, 3)});
      if (disturbed) results.back().push_back(num(r.metrics.disturbance_peak_pct, 2));
    }
    std::vector<std::string> columns{"controller",  "overshoot %",       "settling time s", "max abs error N",
                                     "RMS error N", "paper overshoot %", "paper error N"};
    if (disturbed) columns.emplace_back("disturbance peak %");
    doc.push_back(heading(3, "Results"));
    if (disturbed)
      doc.push_back(paragraph(fmt::format(
          "The contact's stiffness changes from {:.3g} s on: the overshoot is the contact's, taken before it; the "
          "disturbance's own peak is the last column, and the errors after settling cover it.",
          onset->metrics.disturbance_start)));
    doc.push_back(table(columns, results));
    // what the grinding leaves, where the scenario has a process section
    std::vector<std::vector<std::string>> process;
    for (const auto& r : in.rows) {
      if (r.scenario != s.name || r.extra.empty()) continue;
      std::vector<std::string> row{r.controller};
      for (const auto& [key, value] : r.extra) row.push_back(num(value, 4));
      process.push_back(row);
    }
    if (!process.empty()) {
      doc.push_back(heading(3, "What the grinding leaves"));
      doc.push_back(paragraph(
          "Preston removal over the tool's footprint (docs/process.md): the mean removal and its peak-to-valley "
          "along the centre line, the waviness Wa, Wq, Wt (ISO 16610-21 Gaussian band between the cut-off and the "
          "form cut-off), the same relative to the mean removal (independent of the Preston coefficient, which is "
          "estimated), and the across-raster peak-to-valley at mid-stroke. Roughness (Ra) is not modelled."));
      std::vector<std::string> header{"controller"};
      for (const auto& r : in.rows)
        if (r.scenario == s.name && !r.extra.empty()) {
          for (const auto& [key, value] : r.extra) header.push_back(key);
          break;
        }
      doc.push_back(table(header, process));
    }
    if (in.figures) {
      doc.push_back(heading(3, "Figures"));
      for (const auto& [stem, caption] :
           {std::pair{"force", "Contact force against the desired force and the band"},
            std::pair{"force-transient", "The contact transient"}, std::pair{"dx", "Compensation displacement δx"},
            std::pair{"gamma", "Adaptation state Γ"}})
        doc.push_back(image(fs::path(s.name) / (std::string(stem) + ".png"), caption));
      if (!process.empty()) {
        doc.push_back(image(fs::path(s.name) / "removal-profile.png", "Removal along the centre line"));
        doc.push_back(image(fs::path(s.name) / "waviness.png", "Waviness profiles"));
        for (const auto& row : process)
          doc.push_back(image(fs::path(s.name) / ("removal-" + row.front() + ".png"), "Removal map, " + row.front()));
      }
    } else {
      doc.push_back(paragraph("No figures: run `grindforce compare --plot` to draw them."));
    }
    doc.push_back(heading(3, "Plant and parameters"));
    doc.push_back(table({"", ""}, plant_rows(s)));
    doc.push_back(table({"controller", "law", "m kg", "b N s/m", "k N/m", "σ", "kp", "kd", "ki", "c_ff m/N", "NTD",
                         "adaptation", "guarded approach"},
                        controller_rows(s)));
  }
  return doc;
}

// a Markdown table cell: a bar would end the cell
std::string md_cell(const std::string& s) {
  std::string out;
  for (const char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string html_escape(std::string_view s) {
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

// a figure's bytes: a regular file of at most io::kMaxFigureBytes
std::string read_bytes(const fs::path& p) {
  try {
    return io::read_text_file(p, io::kMaxFigureBytes, "figure for the report");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace

std::vector<Finding> summarize(const ReportInput& in) {
  std::vector<Finding> out;
  for (const auto& s : in.scenarios) {
    const auto rows = rows_of(in, s.name);
    auto row = [&](const char* name) -> const sim::ComparisonRow* {
      const auto it = rows.find(name);
      return it == rows.end() ? nullptr : it->second;
    };
    const auto *cic = row("cic"), *avic = row("avic"), *dpavic = row("dpavic");
    // DPAVIC against CIC
    if (cic && dpavic)
      out.push_back(
          {s.name, "DPAVIC overshoots less than CIC", dpavic->metrics.overshoot_pct < cic->metrics.overshoot_pct,
           fmt::format("ours {:.2f} % against {:.2f} %", dpavic->metrics.overshoot_pct, cic->metrics.overshoot_pct)});
    // the full ordering
    // an ordering holds only where each figure exceeds the next by 10 %: closer is a tie, which
    // sensor noise alone can turn either way
    auto clearly_above = [](double x, double y) { return x > 1.1 * y; };
    if (cic && avic && dpavic && avic->paper_overshoot_pct) {
      const double c = cic->metrics.overshoot_pct, a = avic->metrics.overshoot_pct, d = dpavic->metrics.overshoot_pct;
      out.push_back({s.name, "overshoot CIC > AVIC > DPAVIC", clearly_above(c, a) && clearly_above(a, d),
                     fmt::format("ours CIC {:.2f} %, AVIC {:.2f} %, DPAVIC {:.2f} %", c, a, d)});
    }
    if (cic && avic && dpavic && avic->paper_error_N) {
      const double c = cic->metrics.max_abs_error, a = avic->metrics.max_abs_error, d = dpavic->metrics.max_abs_error;
      out.push_back({s.name, "force error CIC > AVIC > DPAVIC (each by more than 10 %)",
                     clearly_above(c, a) && clearly_above(a, d),
                     fmt::format("ours CIC {:.4f} N, AVIC {:.4f} N, DPAVIC {:.4f} N", c, a, d)});
    }
    // DPAVIC in the band
    if (dpavic && dpavic->paper_error_N) {
      const bool in_band = dpavic->metrics.settled && dpavic->metrics.max_abs_error <= s.metrics.band;
      out.push_back({s.name, fmt::format("DPAVIC stays within ±{:g} N", s.metrics.band), in_band,
                     fmt::format("ours max |error| {:.3f} N over the steady window", dpavic->metrics.max_abs_error)});
    }
    // what the grinding leaves: the waviness CIC > AVIC > DPAVIC (Section 6.4, Figure 19), on Wq
    auto extra = [](const sim::ComparisonRow* r, const char* name) {
      for (const auto& [key, value] : r->extra)
        if (key == name) return value;
      return std::numeric_limits<double>::quiet_NaN();
    };
    if (cic && avic && dpavic && std::isfinite(extra(cic, "wq_um"))) {
      const double c = extra(cic, "wq_um"), a = extra(avic, "wq_um"), d = extra(dpavic, "wq_um");
      out.push_back(
          {s.name, "surface waviness CIC > AVIC > DPAVIC (Wq, each by more than 10 %)",
           clearly_above(c, a) && clearly_above(a, d),
           fmt::format("ours Wq CIC {:.4g} µm, AVIC {:.4g} µm, DPAVIC {:.4g} µm ({:.3g} %, {:.3g} %, {:.3g} % "
                       "of the mean removal)",
                       c, a, d, extra(cic, "wq_rel_pct"), extra(avic, "wq_rel_pct"), extra(dpavic, "wq_rel_pct"))});
    }
    // the NTD against the plain step, step by step
    for (const auto& [label, plain] : rows) {
      const auto with = rows.find(label.substr(0, label.find('@')) + "_ntd" +
                                  (label.find('@') == std::string::npos ? "" : label.substr(label.find('@'))));
      if (label.find("_ntd") != std::string::npos || with == rows.end()) continue;
      out.push_back(
          {s.name, fmt::format("the NTD reduces the overshoot ({})", label),
           with->second->metrics.overshoot_pct < plain->metrics.overshoot_pct,
           fmt::format("ours {:.2f} % → {:.2f} %", plain->metrics.overshoot_pct, with->second->metrics.overshoot_pct)});
    }
  }
  return out;
}

std::string report_markdown(const ReportInput& in) {
  std::string out;
  for (const auto& b : document(in)) {
    switch (b.kind) {
      case Block::Kind::heading:
        out += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::Kind::paragraph: out += b.text + "\n\n"; break;
      case Block::Kind::bullets:
        for (const auto& item : b.items) out += "- " + item + "\n";
        out += "\n";
        break;
      case Block::Kind::table: {
        out += "|";
        for (const auto& h : b.items) out += " " + h + " |";
        out += "\n|";
        for (std::size_t i = 0; i < b.items.size(); ++i) out += "---|";
        out += "\n";
        for (const auto& r : b.rows) {
          out += "|";
          for (const auto& c : r) out.append(" ").append(md_cell(c)).append(" |");
          out += "\n";
        }
        out += "\n";
        break;
      }
      case Block::Kind::image: out += "![" + b.text + "](" + b.image.generic_string() + ")\n\n"; break;
    }
  }
  return out;
}

std::string report_html(const ReportInput& in) {
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>grindforce comparison report</title>\n"
      "<style>body{font-family:sans-serif;max-width:1450px;margin:2em auto;padding:0 1em;color:#222}"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}"
      "td:first-child,th:first-child{text-align:left}th{background:#eee}img{max-width:100%;border:1px solid #ddd}"
      "figure{margin:1em 0}</style>\n</head>\n<body>\n";
  for (const auto& b : document(in)) {
    switch (b.kind) {
      case Block::Kind::heading: out += fmt::format("<h{0}>{1}</h{0}>\n", b.level, html_escape(b.text)); break;
      case Block::Kind::paragraph: out += "<p>" + html_escape(b.text) + "</p>\n"; break;
      case Block::Kind::bullets:
        out += "<ul>\n";
        for (const auto& item : b.items) out += "<li>" + html_escape(item) + "</li>\n";
        out += "</ul>\n";
        break;
      case Block::Kind::table:
        out += "<table>\n<tr>";
        for (const auto& h : b.items) out += "<th>" + html_escape(h) + "</th>";
        out += "</tr>\n";
        for (const auto& r : b.rows) {
          out += "<tr>";
          for (const auto& c : r) out += "<td>" + html_escape(c) + "</td>";
          out += "</tr>\n";
        }
        out += "</table>\n";
        break;
      case Block::Kind::image:
        // the figure itself, inline
        out += "<figure><img alt=\"" + html_escape(b.text) + "\" src=\"data:image/png;base64," +
               base64(read_bytes(in.dir / b.image)) + "\"><figcaption>" + html_escape(b.text) +
               "</figcaption></figure>\n";
        break;
    }
  }
  return out + "</body>\n</html>\n";
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    // three bytes into four characters, padded with '=' at the end
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t j = 0; j < 3; ++j) v = (v << 8) | (j < n ? static_cast<unsigned char>(bytes[i + j]) : 0u);
    for (std::size_t j = 0; j < 4; ++j) out += j <= n ? kAlphabet[(v >> (18 - 6 * j)) & 0x3f] : '=';
  }
  return out;
}

void check_output_names(const std::vector<sim::Scenario>& scenarios) {
  // names compared as a case-insensitive file system would
  const auto lower = [](std::string_view name) {
    std::string out(name);
    for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  };
  for (const auto& s : scenarios) {
    for (const auto file : kCompareFiles)
      if (lower(s.name) == lower(file))
        throw std::invalid_argument(
            fmt::format("{}: the scenario's name '{}' is the name of a file compare writes "
                        "({}); rename the scenario",
                        s.source, s.name, file));
  }
}

}  // namespace grindforce::report
