#pragma once
// the report's gnuplot driver, shared by its figure files (private to the report library)

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace grindforce::report::detail {

// one figure: its file stem, size and the gnuplot commands that draw it (run once per terminal)
struct GpFigure {
  std::string stem;
  int width{1400}, height{800};
  std::string commands;
};

// a path as a gnuplot single-quoted string ('' is a quote inside one)
std::string gp_quote(const std::filesystem::path& p);
// text as a gnuplot single-quoted string: quotes doubled, line breaks as spaces
std::string gp_string(std::string_view text);
// throws, saying what to install, when gnuplot is missing
void require_gnuplot();
// one figure and the directory its files go to
struct GpPlacedFigure {
  std::filesystem::path dir;
  GpFigure figure;
};

// renders figures through `jobs` gnuplots at once (0: one per processor; at most 8, and one per
// figure), each given the next figure as soon as it has drawn its last: each to a staged PNG and SVG,
// all moved into place only when every figure is drawn, removed otherwise; the files written, in the
// order of the figures
std::vector<std::filesystem::path> render(const std::vector<GpPlacedFigure>& figures, int jobs);
// renders figures into one directory, one gnuplot per processor (as above)
std::vector<std::filesystem::path> render(const std::filesystem::path& out_dir, const std::vector<GpFigure>& figures);

}  // namespace grindforce::report::detail
