#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/report/run_report.hpp"

namespace grindforce::cli {

Command add_plot(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto band = std::make_shared<double>(0.2);
  CLI::App* cmd = app.add_subcommand("plot", "Draw the figures of a saved simulate, compare or run directory");
  cmd->add_option("dir", *dir, "The --out directory of a simulate or compare run, or a `run`'s output directory")
      ->required();
  cmd->add_option("--band", *band, "A run's force band half-width [N] (simulations take it from metrics.json)")
      ->check(CLI::Range(1e-6, 1e3));
  cmd->footer(
      "Needs gnuplot. A simulation: force, force-transient, dx and gamma as PNG and SVG next to the data.\n"
      "A `run` (DIR/stats.json and DIR/trace.csv): run-force, run-position, run-state and run-timing, and\n"
      "DIR/report.html with them, the force within the band, the faults and the packet and timing figures.");
  return [dir, band] {
    if (report::is_run_directory(*dir)) {
      const auto files = report::plot_run(*dir, *band);
      const auto s = report::summarize_run_trace(std::filesystem::path(*dir) / "trace.csv", *band);
      fmt::print("{} cycles; within ±{} N for {:.2f} % of the active cycles after {:.3f} s; max |error| {:.3f} N\n",
                 s.cycles, *band, 100.0 * s.in_band_fraction, s.first_in_band, s.max_error_after_band);
      fmt::print("drew {} figure files and report.html under {}\n", files.size() - 1, *dir);
      return 0;
    }
    const auto files = report::plot_saved(*dir);
    grindforce::io::add_outputs(*dir, files);
    fmt::print("drew {} figure files under {}\n", files.size(), *dir);
    return 0;
  };
}

}  // namespace grindforce::cli
