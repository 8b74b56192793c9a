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
  // one panel: the columns measured and model over the samples of one phase, scaled
  const auto panel = [&](const char* name, int phase, int measured, int model, double scale, const char* unit,
                         bool with_command) {
    std::string plot = fmt::format("set title '{}'\nset ylabel '{}'\nplot ", name, unit);
    if (with_command)
      plot += fmt::format(
          "{} skip 1 using 1:($2 == {} ? $3*{} : 1/0) with steps lw 1 lc rgb '#999999' title "
          "'commanded', ",
          data, phase, scale);
    plot += fmt::format(
        "{0} skip 1 using 1:($2 == {1} ? ${2}*{4} : 1/0) with lines lw 2 lc rgb '#1f77b4' title 'measured', "
        "{0} skip 1 using 1:($2 == {1} ? ${3}*{4} : 1/0) with lines lw 2 dt 2 lc rgb '#d62728' title 'model'\n",
        data, phase, measured, model, scale);
    return plot;
  };
  const std::string commands = fmt::format(
      "set multiplot layout 3,2 title {} noenhanced\nset xlabel 't [s]'\nset key top left\n{}{}{}{}{}{}"
      "unset multiplot",
      gp_string(title + ": measured against the identified model"),
      panel("rest: force", 0, 6, 7, 1.0, "force [N]", false),
      panel("free space: position", 1, 4, 5, 1e3, "position [mm]", true),
      panel("approach: force", 2, 6, 7, 1.0, "force [N]", false),
      panel("contact: force", 3, 6, 7, 1.0, "force [N]", false),
      panel("contact: position", 3, 4, 5, 1e3, "position [mm]", true),
      panel("retract: force", 4, 6, 7, 1.0, "force [N]", false));
  return detail::render(out_dir, {GpFigure{"identify", 1400, 1200, commands}});
}

}  // namespace grindforce::report
