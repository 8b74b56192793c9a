#include "grindforce/study/study_figures.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "../report/gnuplot.hpp"

namespace grindforce::study {

std::vector<std::filesystem::path> plot_study(const StudyResult& r, const std::filesystem::path& dir) {
  using report::detail::gp_string;
  using report::detail::GpFigure;
  report::detail::require_gnuplot();
  const StudyOptions& opt = r.options;
  const std::size_t laws = opt.laws.size();
  std::vector<GpFigure> figures;
  // a box per law and protocol for each metric, over the cells it is stable (and settles) on
  for (const auto& metric : study_metrics()) {
    std::string data, plots, tics;
    std::size_t block = 0;
    for (std::size_t p = 0; p < opt.protocols.size(); ++p) {
      for (std::size_t l = 0; l < laws; ++l) {
        const double x = static_cast<double>(p * (laws + 1) + l + 1);
        std::string values;
        for (std::size_t c = 0; c < opt.cells; ++c)
          if (const Outcome* o = r.find(opt.protocols[p], c, opt.laws[l]))
            if (const auto v = metric_of(*o, metric); v && std::isfinite(*v)) values += fmt::format("{:.9g}\n", *v);
        tics += fmt::format("{}{} {}", tics.empty() ? "" : ", ",
                            gp_string(opt.laws[l] + " " + protocol_letter(opt.protocols[p])), x);
        if (values.empty()) continue;
        data += fmt::format("$b{} << EOD\n{}EOD\n", block, values);
        plots += fmt::format("{}$b{} using ({}):1 with boxplot lc {} notitle", plots.empty() ? "" : ", ", block, x,
                             l + 1);
        ++block;
      }
    }
    // what another figure of the script set is undone first
    std::string commands = data + fmt::format("unset logscale\nunset label\nset key off\nset xrange [0.3:{}]\n",
                                              static_cast<double>((opt.protocols.size() - 1) * (laws + 1) + laws) + 0.7);
    commands += "set style fill solid 0.4 border -1\nset style boxplot outliers pointtype 7\n";
    commands += fmt::format("set title {}\nset ylabel {}\nset xtics ({}) rotate by -30\nset grid ytics\n",
                            gp_string(fmt::format("{}: {} per law and protocol (a given, b tuned per cell, c tuned "
                                                  "for the family), stable cells only",
                                                  r.family.name, metric)),
                            gp_string(metric), tics);
    commands += plots.empty() ? std::string("set label 1 'no stable cell' at graph 0.5,0.5 center\nplot 2 notitle\n")
                              : "plot " + plots + "\n";
    figures.push_back(GpFigure{"study-" + metric, 1400, 800, commands});
  }
  // where each law fails: contact stiffness against loop delay, a panel per law
  for (const Protocol protocol : opt.protocols) {
    std::string commands = fmt::format("set multiplot layout 1,{} title {}\n", laws,
                                       gp_string(fmt::format("{}: stable with margin (o) or not (x), protocol {}",
                                                             r.family.name, protocol_label(protocol))));
    for (std::size_t l = 0; l < laws; ++l) {
      std::string good, bad;
      for (std::size_t c = 0; c < opt.cells; ++c) {
        const Outcome* o = r.find(protocol, c, opt.laws[l]);
        if (o == nullptr) continue;
        const sim::Scenario& s = r.cells[c].scenario;
        // a small jitter by the cell's index, so cells of one delay do not hide each other
        const double delay = s.plant.robot.delay_samples + s.sensor.delay_samples + 0.06 * (static_cast<int>(c % 7) - 3);
        (o->with_margin ? good : bad) += fmt::format("{:.9g},{:.9g}\n", s.plant.environment.stiffness, delay);
      }
      // each kind of point only when there is one, so gnuplot never sees an empty set
      std::string plot;
      if (!good.empty()) {
        commands += fmt::format("$g{} << EOD\n{}EOD\n", l, good);
        plot += fmt::format("$g{} using 1:2 with points pt 6 lc rgb '#1a9850'", l);
      }
      if (!bad.empty()) {
        commands += fmt::format("$x{} << EOD\n{}EOD\n", l, bad);
        plot += fmt::format("{}$x{} using 1:2 with points pt 2 lc rgb '#d73027'", plot.empty() ? "" : ", ", l);
      }
      commands += fmt::format(
          "set title {}\nset autoscale xy\nset logscale x\nset xlabel 'contact stiffness [N/m]'\n"
          "set ylabel 'loop delay, robot + sensor [samples]'\nset key off\nplot {}\n",
          gp_string(opt.laws[l]), plot);
    }
    commands += "unset multiplot\nunset logscale\n";
    figures.push_back(
        GpFigure{"study-failures-" + protocol_letter(protocol), 700 * static_cast<int>(laws), 700, commands});
  }
  return report::detail::render(dir, figures);
}

}  // namespace grindforce::study
