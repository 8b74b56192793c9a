#include "grindforce/report/identify_figures.hpp"

#include <fmt/format.h>

#include "gnuplot.hpp"

namespace grindforce::report {

using detail::gp_quote;
using detail::gp_string;
using detail::GpFigure;

std::vector<std::filesystem::path> plot_identification(const std::filesystem::path& csv,
                                                       const std::filesystem::path& out_dir, const std::string& title) {
  detail::require_gnuplot();
  const std::string data = gp_quote(csv);
  // one panel: the columns measured and model over one phase's own time span, or its first `window`
  // seconds [s] (0: all of it) where an excitation is too dense to see over the whole phase; a phase
  // the data does not have is drawn empty, saying so
  const auto panel = [&](const char* name, int phase, int measured, int model, double scale, const char* unit,
                         bool with_command, double window) {
    std::string plot = fmt::format(
        "set title '{0}'\nset ylabel '{1}'\nset autoscale x\n"
        "stats {2} skip 1 using ($2 == {3} ? $1 : 1/0) name 'P' nooutput\n"
        "if (P_records > 1) {{ set xrange [P_min:({4} > 0 && P_min + {4} < P_max ? P_min + {4} : P_max)] }} "
        "else {{ set title '{0} (no samples)' }}\n"
        "plot ",
        name, unit, data, phase, window);
    if (with_command)
      plot +=
          fmt::format("{} skip 1 using 1:($2 == {} ? $3*{} : 1/0) with steps lw 1 lc rgb '#999999' title 'commanded', ",
                      data, phase, scale);
    plot += fmt::format(
        "{0} skip 1 using 1:($2 == {1} ? ${2}*{4} : 1/0) with lines lw 2 lc rgb '#1f77b4' title 'measured', "
        "{0} skip 1 using 1:($2 == {1} ? ${3}*{4} : 1/0) with lines lw 2 dt 2 lc rgb '#d62728' title 'model'\n",
        data, phase, measured, model, scale);
    return plot;
  };
  // six panels: the sensor at rest, the free-space PRBS (its first 0.3 s), the approach, the press and
  // the contact PRBS, the contact's position (1 s of it), the retract
  const std::string commands = fmt::format(
      "set multiplot layout 3,2 title {} noenhanced\nset xlabel 't [s]'\nset key below horizontal\n"
      "set grid\n{}{}{}{}{}{}unset multiplot",
      gp_string(title + ": measured against the identified model"),
      panel("rest: force", 0, 6, 7, 1.0, "force [N]", false, 0.0),
      panel("free space: position (first 0.3 s)", 1, 4, 5, 1e3, "position [mm]", true, 0.3),
      panel("approach: force", 2, 6, 7, 1.0, "force [N]", false, 0.0),
      panel("contact: force", 3, 6, 7, 1.0, "force [N]", false, 0.0),
      panel("contact: position (first 1 s)", 3, 4, 5, 1e3, "position [mm]", true, 1.0),
      panel("retract: force", 4, 6, 7, 1.0, "force [N]", false, 0.0));
  return detail::render(out_dir, {GpFigure{"identify", 1400, 1400, commands}});
}

}  // namespace grindforce::report
