#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/study/study.hpp"
#include "grindforce/study/study_figures.hpp"
#include "progress.hpp"

namespace grindforce::cli {
namespace {

struct StudyCommandOptions {
  std::string family;
  std::string laws{"cic,avic,dpavic,admittance"};
  std::string protocols{"a,b,c"};
  std::string out{"out/study"};
  bool plot{false};
  study::StudyOptions study{};
};

// "x,y,z" as its items, each non-empty
std::vector<std::string> items(const std::string& option, const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t start = 0;;) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw std::invalid_argument(fmt::format("{} {}: an empty item; give NAME,NAME,...", option, text));
    out.push_back(item);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

int run_study(StudyCommandOptions o) {
  // the family, the laws and the protocols, checked before anything is written
  const study::Family family = study::load_family(o.family);
  o.study.laws = items("--laws", o.laws);
  o.study.protocols.clear();
  for (const auto& p : items("--protocols", o.protocols)) {
    if (p != "a" && p != "b" && p != "c")
      throw std::invalid_argument(fmt::format("--protocols {}: '{}' is not a protocol (a, b, c)", o.protocols, p));
    const study::Protocol protocol = p == "a"   ? study::Protocol::given
                                     : p == "b" ? study::Protocol::per_cell
                                                : study::Protocol::family;
    for (const auto q : o.study.protocols)
      if (q == protocol) throw std::invalid_argument(fmt::format("--protocols {}: '{}' is given twice", o.protocols, p));
    o.study.protocols.push_back(protocol);
  }
  o.study.validate();
  for (const auto& law : o.study.laws) study::controller_for(family, law);
  // the output directory first
  namespace fs = std::filesystem;
  const fs::path dir(o.out);
  const std::vector<fs::path> results{dir / "study.csv", dir / "study.md", dir / "study.html", dir / "base.yaml"};
  std::vector<fs::path> outputs = results;
  outputs.push_back(dir / io::kManifestName);
  io::prepare_output_directory(dir, outputs);

  // the study, with a progress bar: cells x laws x protocols done, and the time left
  std::optional<ProgressBar> bar;
  std::mutex bar_mutex;
  const study::StudyResult result =
      study::run_study(family, o.study, [&](std::size_t /*done*/, std::size_t total, const std::string& what) {
        std::lock_guard<std::mutex> lock(bar_mutex);
        if (!bar) bar.emplace(total);
        bar->advance();
        bar->start(what);
      });
  bar.reset();

  // everything together, or nothing
  const std::string markdown = study::study_markdown(result);
  {
    io::OutputBatch batch;
    batch.add(results[0], study::study_csv(result));
    batch.add(results[1], markdown);
    batch.add(results[2], study::study_html(result, false));
    batch.add(results[3], family.base_yaml);
    batch.commit();
  }
  io::replace_outputs(dir, results);
  fmt::print("{}\nwrote {}/study.csv, study.md, study.html and base.yaml ({:.1f} s on {} thread(s))\n", markdown, o.out,
             result.elapsed_s, result.jobs);
  // the figures
  if (o.plot) {
    io::add_outputs(dir, study::plot_study(result, dir));
    // the page again, with the figures inline
    {
      io::OutputBatch batch;
      batch.add(results[2], study::study_html(result, true));
      batch.commit();
    }
    fmt::print("drew study-<metric> and study-failures-<protocol> (.png, .svg) in {}\n", o.out);
  }
  return 0;
}

}  // namespace

Command add_study(CLI::App& app) {
  auto options = std::make_shared<StudyCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Compare the laws over a family of cells: given sets, tuned per cell, tuned for the family");
  cmd->add_option("family", options->family, "Built-in family (paper-cells, panda-cells) or a family YAML file")
      ->required();
  cmd->add_option("--cells", options->study.cells, "Cells of the study")->capture_default_str();
  cmd->add_option("--laws", options->laws, "Laws compared, comma-separated")->capture_default_str();
  cmd->add_option("--protocols", options->protocols,
                  "Protocols, comma-separated: a (given sets), b (tuned per cell), c (tuned for the family)")
      ->capture_default_str();
  cmd->add_option("--train", options->study.training, "Training cells of protocol (c), drawn apart from the study's")
      ->capture_default_str();
  cmd->add_option("--evaluations", options->study.evaluations,
                  "Candidates per tuning (default: 300 on the 1-D plant, 40 on the arm)");
  cmd->add_option("--budget", options->study.budget_s,
                  "Wall-clock limit of each tuning [s] (0: none; with one, results depend on the machine's speed)")
      ->capture_default_str();
  cmd->add_option("--margin", options->study.margin, "Stability margin: spectral radius <= 1 - margin")
      ->capture_default_str();
  cmd->add_option("--jobs", options->study.jobs,
                  "Worker threads (default: every core); the result does not depend on it");
  cmd->add_option("--seed", options->study.seed, "Seed of the cells, the tunings and the bootstrap")
      ->capture_default_str();
  cmd->add_option("--out", options->out, "Output directory")->capture_default_str();
  cmd->add_flag("--plot", options->plot, "Draw box plots per metric and the failure maps (needs gnuplot)");
  cmd->footer(
      "Writes DIR/study.csv (one row per cell x law x protocol, the cell's parameters as columns named by their\n"
      "scenario keys), DIR/study.md (per law and protocol: fraction stable with margin, median / p90 / worst of\n"
      "overshoot, settling time and steady max error, paired win rates and bootstrap 95 % intervals),\n"
      "DIR/study.html (the same, with the figures) and DIR/base.yaml: any row reproduces with\n"
      "grindforce simulate DIR/base.yaml --set KEY=VALUE ... (its parameters and its set).\n"
      "Deterministic for a seed whatever --jobs (without --budget).");
  return [options] { return run_study(*options); };
}

}  // namespace grindforce::cli
