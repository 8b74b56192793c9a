// Figures and the comparison report: what `compare --plot` and `simulate --plot` leave behind, the
// redraw from a saved run, the message without gnuplot, the progress bar, and the report's summary.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "grindforce/report/figures.hpp"
#include "grindforce/report/report.hpp"
#include "grindforce/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace grindforce::report {
namespace {

namespace fs = std::filesystem;
using grindforce::test::Outcome;
using grindforce::test::read_text;
using grindforce::test::run_grindforce;
using grindforce::test::TempDir;

// a decoded PNG: its size, how many pixels are not the white background, and how many of those are
// coloured (curves and the band; axes, grid and text are grey)
struct PngInfo {
  bool ok{false};
  unsigned width{0}, height{0};
  std::size_t ink{0};
  std::size_t coloured{0};
};

PngInfo decode_png(const fs::path& path) {
  PngInfo info;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return info;
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) return info;
  info.ok = true;
  info.width = image.width;
  info.height = image.height;
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) {
    if (pixels[i] != 255 || pixels[i + 1] != 255 || pixels[i + 2] != 255) ++info.ink;
    const auto [lo, hi] = std::minmax({pixels[i], pixels[i + 1], pixels[i + 2]});
    if (hi - lo > 30) ++info.coloured;
  }
  return info;
}

// each test in a fresh directory under the system temp directory, removed afterwards; the binary runs there
class ReportTest : public ::testing::Test {
 protected:
  // runs `grindforce ARGS` (shell text) in the directory; `prefix` goes before it (an environment change, a wrapper)
  Outcome run(const std::string& args, const std::string& prefix = "") const {
    return run_grindforce(dir_, dir_, args, prefix);
  }

  TempDir tmp_{"grindforce-report-"};
  const fs::path dir_ = tmp_.path();
};

// every expected figure exists, decodes as a 1400x800 PNG and is not blank; the SVGs are SVG
TEST_F(ReportTest, ComparePlotWritesEveryFigure) {
  const Outcome r = run("compare paper-2-ntd paper-6.2-slope --plot --out cmp");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("\r"), std::string::npos) << "a progress bar on a non-terminal stderr";
  for (const char* scenario : {"paper-2-ntd", "paper-6.2-slope"}) {
    for (const auto& file : figure_files(dir_ / "cmp" / scenario)) {
      ASSERT_TRUE(fs::exists(file)) << file;
      if (file.extension() == ".png") {
        const PngInfo png = decode_png(file);
        ASSERT_TRUE(png.ok) << file;
        EXPECT_EQ(png.width, 1400u) << file;
        EXPECT_EQ(png.height, 800u) << file;
        // axes, grid, legend and curves carry ink, but not most of the picture; curves are drawn
        // (an empty frame with axes, grid and titles has no coloured pixel at all)
        EXPECT_GT(png.ink, png.width * png.height / 200) << file;
        EXPECT_LT(png.ink, png.width * png.height / 2) << file;
        EXPECT_GT(png.coloured, 1000u) << file;
      } else {
        EXPECT_NE(read_text(file).find("<svg"), std::string::npos) << file;
      }
    }
    // no staged file is left behind
    for (const auto& e : fs::directory_iterator(dir_ / "cmp" / scenario))
      EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

// the report: every image and link of report.md resolves; report.html holds the figures inline
TEST_F(ReportTest, ReportLinksResolveAndHtmlIsSelfContained) {
  ASSERT_EQ(run("compare paper-6.1-flat paper-6.3-curvature --plot --out cmp").code, 0);
  const std::string md = read_text(dir_ / "cmp" / "report.md");
  const std::regex link(R"(\]\(([^)]+)\))");
  std::size_t links = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it, ++links)
    EXPECT_TRUE(fs::exists(dir_ / "cmp" / (*it)[1].str())) << (*it)[1].str();
  EXPECT_EQ(links, 2u * 4u);
  EXPECT_NE(md.find("## Summary"), std::string::npos);
  EXPECT_NE(md.find("## paper-6.3-curvature"), std::string::npos);
  EXPECT_NE(md.find("k_e = 298.15 N/m"), std::string::npos);
  const std::string html = read_text(dir_ / "cmp" / "report.html");
  std::size_t inline_images = 0;
  for (auto at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
       at = html.find("src=\"data:image/png;base64,", at + 1))
    ++inline_images;
  EXPECT_EQ(inline_images, 8u);
  EXPECT_EQ(html.find("src=\"paper-"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

// without --plot the report still comes, without figures and saying how to get them
TEST_F(ReportTest, ReportWithoutPlotHasNoImages) {
  ASSERT_EQ(run("compare paper-6.1-flat --out cmp").code, 0);
  const std::string md = read_text(dir_ / "cmp" / "report.md");
  EXPECT_EQ(md.find("!["), std::string::npos);
  EXPECT_NE(md.find("--plot"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "cmp" / "paper-6.1-flat" / "force.png"));
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "paper-6.1-flat" / "dpavic" / "trace.csv"));
}

// `plot DIR` draws a saved run's figures again, for simulate and for compare runs
TEST_F(ReportTest, PlotRedrawsASavedRun) {
  ASSERT_EQ(run("simulate paper-6.1-flat --out sim").code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "force.png"));
  const Outcome r = run("plot sim");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(decode_png(dir_ / "sim" / "force.png").ok);
  ASSERT_EQ(run("compare paper-6.1-flat --plot --out cmp").code, 0);
  fs::remove(dir_ / "cmp" / "paper-6.1-flat" / "dx.png");
  ASSERT_EQ(run("plot cmp").code, 0);
  EXPECT_TRUE(decode_png(dir_ / "cmp" / "paper-6.1-flat" / "dx.png").ok);
  const Outcome empty = run("plot nowhere");
  EXPECT_NE(empty.code, 0);
}

// --plot without gnuplot on PATH: the message says what to install, the exit is non-zero, and the
// data are there
TEST_F(ReportTest, PlotWithoutGnuplotFailsButKeepsTheData) {
  const Outcome r = run("simulate paper-6.1-flat --plot --out sim", "env PATH=/nonexistent ");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("gnuplot"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("apt-get install gnuplot-nox"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "sim" / "trace.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "sim" / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "force.png"));
  const Outcome c = run("compare paper-6.1-flat --plot --out cmp", "env PATH=/nonexistent ");
  EXPECT_NE(c.code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "compare.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "report.md"));
}

// on a terminal, compare shows a progress bar with the scenario and the time left
TEST_F(ReportTest, ProgressBarOnATerminalOnly) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no `script` to make a terminal";
  const char* exe = std::getenv("GRINDFORCE_EXE");
  const fs::path log = dir_ / "tty.txt";
  const std::string cmd = "cd '" + dir_.string() + "' && script -qec \"'" + std::string(exe) +
                          "' compare paper-6.1-flat paper-6.2-slope --out cmp\" '" + log.string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string text = read_text(log);
  EXPECT_NE(text.find("paper-6.2-slope"), std::string::npos);
  EXPECT_NE(text.find("s left"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("/6 "), std::string::npos);
}

// calibrate --plot: the paper's Figure 8, raw and compensated wrench per pose; the compensated one
// is the noise left after a good calibration
TEST_F(ReportTest, CalibratePlotDrawsTheWrenchBeforeAndAfter) {
  ASSERT_EQ(run("calibrate --synthesize 10 --seed 3 --out poses.csv").code, 0);
  const Outcome r = run("calibrate poses.csv --out cal/calib.yaml --plot");
  ASSERT_EQ(r.code, 0) << r.err;
  const PngInfo png = decode_png(dir_ / "cal" / "calibration-wrench.png");
  ASSERT_TRUE(png.ok);
  EXPECT_EQ(png.width, 1400u);
  EXPECT_EQ(png.height, 900u);
  EXPECT_GT(png.coloured, 2000u);
  EXPECT_NE(read_text(dir_ / "cal" / "calibration-wrench.svg").find("<svg"), std::string::npos);
  // the data behind it: the raw force is newtons of weight, the compensated only noise
  const std::string csv = read_text(dir_ / "cal" / "calibration-wrench.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("pose,fx,fy,fz,mx,my,mz,fx_compensated", 0), 0u) << line;
  double raw_peak = 0.0, left_peak = 0.0;
  int rows = 0;
  while (std::getline(lines, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 13u);
    for (int i = 1; i <= 3; ++i) raw_peak = std::max(raw_peak, std::abs(v[static_cast<std::size_t>(i)]));
    for (int i = 7; i <= 9; ++i) left_peak = std::max(left_peak, std::abs(v[static_cast<std::size_t>(i)]));
    ++rows;
  }
  EXPECT_EQ(rows, 10);
  EXPECT_GT(raw_peak, 5.0);
  EXPECT_LT(left_peak, 0.2);
  // --plot belongs to identification only
  EXPECT_NE(run("calibrate --synthesize 10 --plot --out p2.csv").code, 0);
}

// figure by figure: ours and the paper's with the relative difference, the reading, and the spec's
// default reading's figure beside the adaptive laws of a scenario that reads the transition otherwise
TEST(ReportSummary, FigureByFigureShowsBothReadings) {
  ReportInput in;
  in.scenarios.push_back(sim::load_scenario("paper-6.1-flat"));
  auto row = [](const char* name, double overshoot, std::optional<double> paper) {
    sim::ComparisonRow r;
    r.scenario = "paper-6.1-flat";
    r.controller = name;
    r.metrics.overshoot_pct = overshoot;
    r.paper_overshoot_pct = paper;
    return r;
  };
  in.rows = {row("cic", 34.0, 34.0), row("avic", 12.0, 15.0)};
  in.default_rows = {row("cic", 34.0, 34.0), row("avic", 60.0, 15.0)};
  const std::string md = report_markdown(in);
  EXPECT_NE(md.find(
                "| paper-6.1-flat | avic | 15.00 | 12.00 | -20.0 % | adapts from contact (0.1 N), on f_r | 298.15 N/m, "
                "3.454 N·s/m, 2.371 mm gap, 196.46 Hz"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 60.00 | +300.0 % |"), std::string::npos) << md;
  // CIC does not adapt: no reading, no default-reading figure
  EXPECT_NE(md.find("| paper-6.1-flat | cic | 34.00 | 34.00 | +0.0 % | — |"), std::string::npos) << md;
  // and the scenario's default reading is what the report was given it from
  const auto d = sim::spec_default_reading(in.scenarios.front());
  ASSERT_TRUE(d.has_value());
  EXPECT_FALSE(d->find_controller("avic")->params.adapt_from_contact);
  EXPECT_FALSE(d->find_controller("avic")->params.use_ntd);
  EXPECT_TRUE(d->find_controller("dpavic")->params.use_ntd);
  EXPECT_FALSE(sim::spec_default_reading(sim::load_scenario("paper-5-curved")).has_value());
}

// the summary's verdicts follow the rows
TEST(ReportSummary, FindingsFollowTheFigures) {
  ReportInput in;
  in.scenarios.push_back(sim::load_scenario("paper-6.1-flat"));
  auto row = [](const char* name, double overshoot, double error, std::optional<double> paper) {
    sim::ComparisonRow r;
    r.scenario = "paper-6.1-flat";
    r.controller = name;
    r.metrics.overshoot_pct = overshoot;
    r.metrics.max_abs_error = error;
    r.metrics.settled = true;
    r.paper_overshoot_pct = paper;
    r.paper_error_N = paper ? std::optional<double>(0.2) : std::nullopt;
    return r;
  };
  in.rows = {row("cic", 30.0, 0.3, 34.0), row("avic", 20.0, 0.25, 13.0), row("dpavic", 2.0, 0.1, 1.3)};
  auto holds = [&](const std::string& claim) {
    for (const auto& f : summarize(in))
      if (f.claim == claim) return f.holds;
    ADD_FAILURE() << "no finding " << claim;
    return false;
  };
  EXPECT_TRUE(holds("overshoot CIC > AVIC > DPAVIC"));
  EXPECT_TRUE(holds("DPAVIC stays within ±0.2 N"));
  // a difference within 10 % is a tie, not an ordering
  in.rows[1].metrics.overshoot_pct = 2.1;
  EXPECT_FALSE(holds("overshoot CIC > AVIC > DPAVIC"));
  in.rows[1].metrics.overshoot_pct = 40.0;
  in.rows[2].metrics.max_abs_error = 0.3;
  EXPECT_FALSE(holds("overshoot CIC > AVIC > DPAVIC"));
  EXPECT_FALSE(holds("DPAVIC stays within ±0.2 N"));
  EXPECT_TRUE(holds("DPAVIC overshoots less than CIC"));
}

// compare --plot was slow because gnuplot evaluated the unit conversions once per point: the figures
// now drawn from columns computed beforehand (dx in mm, the removal map in mm and um) are byte for
// byte the ones gnuplot draws from the run's own files with those expressions, and no staged data
// file is left behind
TEST_F(ReportTest, SlowPlotFiguresFromPrecomputedColumnsAreGnuplotsOwn) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  ASSERT_EQ(run("simulate paper-6.4-grinding --controller dpavic --plot --out sim").code, 0);
  const fs::path sim = dir_ / "sim";
  // the same figures, by gnuplot's expressions on trace.csv and removal.csv, as PNGs
  const std::string preamble =
      "set encoding utf8\nreset\nset datafile separator ','\nset grid\nset key top right box opaque\n"
      "set terminal pngcairo size 1400,800 enhanced font 'Sans,13'\n";
  const std::string script =
      preamble + "set output '" + (dir_ / "dx-ref.png").string() +
      "'\nset title 'paper-6.4-grinding: compensation displacement' noenhanced\nset xlabel 'time t [s]'\n"
      "set ylabel 'δx, pressing-positive [mm]'\n\nplot '" +
      (sim / "trace.csv").string() +
      "' skip 1 using 1:($8*1000) with lines lw 2 lc rgb '#2ca02c' title 'dpavic' noenhanced\nunset multiplot\n" +
      preamble.substr(std::string("set encoding utf8\n").size()) + "set output '" + (dir_ / "removal-ref.png").string() +
      "'\nset title 'paper-6.4-grinding / dpavic: removal map' noenhanced\nset xlabel 'x along the feed [mm]'\n"
      "set ylabel 'y across [mm]'\nset cblabel 'removed depth [µm]'\nset palette rgbformulae 33,13,10\n"
      "set size ratio -1\nunset grid\nunset key\nplot '" +
      (sim / "removal.csv").string() +
      "' skip 1 using ($1*1000):($2*1000):($3*1e6) with image notitle\nunset multiplot\nunset output\n";
  {
    std::ofstream out(dir_ / "ref.gp");
    out << script;
  }
  ASSERT_EQ(std::system(("gnuplot '" + (dir_ / "ref.gp").string() + "'").c_str()), 0);
  EXPECT_EQ(read_text(sim / "dx.png"), read_text(dir_ / "dx-ref.png"));
  EXPECT_EQ(read_text(sim / "removal-dpavic.png"), read_text(dir_ / "removal-ref.png"));
  for (const auto& e : fs::directory_iterator(sim))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

// every file under `root` (relative path to its bytes), and whether any staged file is left
std::map<std::string, std::string> tree_bytes(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).generic_string()] = read_text(e.path());
  return files;
}

// compare runs and draws in parallel: one run and one gnuplot at a time or two at once give the
// same files byte for byte (the traces, the tables, every figure and the report that embeds them)
TEST_F(ReportTest, ComparePlotJobsGiveTheSameFiles) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const std::string scenarios = "paper-6.1-flat paper-6.4-grinding panda-6.1-flat";
  const Outcome one = run("compare " + scenarios + " --plot --jobs 1 --out one");
  ASSERT_EQ(one.code, 0) << one.err;
  const Outcome two = run("compare " + scenarios + " --plot --jobs 2 --out two");
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(one.out.substr(0, one.out.find("wrote ")), two.out.substr(0, two.out.find("wrote ")));
  const auto a = tree_bytes(dir_ / "one"), b = tree_bytes(dir_ / "two");
  ASSERT_EQ(a.size(), b.size());
  std::size_t figures = 0;
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between --jobs 1 and --jobs 2";
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
    figures += name.ends_with(".png") ? 1 : 0;
  }
  // four figures a scenario, and the removal maps (one a controller), profile and waviness of the grinding
  EXPECT_EQ(figures, 4u * 3u + 3u + 2u);
  EXPECT_TRUE(a.count("panda-6.1-flat/dpavic/joints.csv"));
  EXPECT_TRUE(a.count("paper-6.4-grinding/removal-dpavic.png"));
  // --jobs out of its range is refused, naming the flag
  const Outcome bad = run("compare paper-6.1-flat --jobs 300 --out bad");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--jobs"), std::string::npos) << bad.err;
}

// a gnuplot that stops reading after its first figure (it answers that it has drawn it, then closes
// its input): the next figure's commands meet a broken pipe, which fails compare naming that figure
// rather than ending the process by SIGPIPE, and no figure nor any staged file is left; the data are
// written
TEST_F(ReportTest, ComparePlotGnuplotThatStopsReadingLeavesNoFigure) {
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  {
    std::ofstream fake(bin / "gnuplot");
    fake << "#!/bin/sh\nwhile read -r line; do case \"$line\" in \"print sprintf('grindforce-figure-done\"*) break;; "
            "esac; done\nexec 0<&-\necho 'grindforce-figure-done 0'\nsleep 0.5\n";
  }
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const Outcome r = run("compare paper-6.1-flat --plot --jobs 1 --out cmp",
                        "env PATH='" + bin.string() + ":/usr/bin:/bin' ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("gnuplot failed on cmp/paper-6.1-flat/force-transient.png"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "paper-6.1-flat" / "cic" / "trace.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "compare.csv"));
  for (const auto& [name, bytes] : tree_bytes(dir_ / "cmp")) {
    EXPECT_FALSE(name.ends_with(".png") || name.ends_with(".svg")) << name;
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
  }
}

// a figure gnuplot cannot draw (a removal map and profiles whose files are missing: no data in the
// plot) fails the whole batch: the error names the first such figure in the batch's order, and no
// figure of the batch is left in place (the force figures drawn beside it are removed too)
TEST_F(ReportTest, FigureBatchFailureNamesTheFigureAndLeavesNone) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  ASSERT_EQ(run("compare paper-6.1-flat --out cmp").code, 0);
  const fs::path scenario = dir_ / "cmp" / "paper-6.1-flat";
  FigureBatch batch(2);
  batch.add_runs({"paper-6.1-flat", {{"cic", scenario / "cic" / "trace.csv"}}, 0.2, scenario});
  batch.add_process("paper-6.1-flat", {{"cic", scenario / "none.csv", scenario / "none-profile.csv"}}, scenario);
  try {
    batch.render();
    ADD_FAILURE() << "a figure without data was drawn";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot failed on " + (scenario / "removal-cic.png").string()),
              std::string::npos)
        << e.what();
  }
  for (const auto& [name, bytes] : tree_bytes(dir_ / "cmp")) {
    EXPECT_FALSE(name.ends_with(".png") || name.ends_with(".svg")) << name;
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
  }
}

// RFC 4648's test vectors
TEST(ReportBase64, Rfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

}  // namespace
}  // namespace grindforce::report
