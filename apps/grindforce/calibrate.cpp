#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "commands.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/io/calibration_io.hpp"
#include "grindforce/io/json.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/text_file.hpp"
#include "grindforce/report/figures.hpp"
#include "grindforce/sim/comparison.hpp"
#include "grindforce/sim/trace_csv.hpp"

namespace grindforce::cli {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct CalibrateOptions {
  std::string poses;
  std::string out;
  std::size_t synthesize{0};
  std::size_t suggest{0};
  std::uint64_t seed{1};
  double force_noise{0.05};
  double torque_noise{0.002};
  double max_tilt{60.0};
  std::string truth;
  bool plot{false};
};

// one file written whole or not at all, its directory made if needed
void write_whole(const std::string& path, const std::string& content) {
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) ensure_directory(dir.string());
  io::OutputBatch batch;
  batch.add(path, content);
  batch.commit();
}

// "(a, b, c)" with the given decimals
std::string triple(const Eigen::Vector3d& v, int decimals) {
  return fmt::format("({:.{}f}, {:.{}f}, {:.{}f})", v.x(), decimals, v.y(), decimals, v.z(), decimals);
}

// the summary of a calibration, as the YAML holds it
void print_summary(const GravityIdentification& c, const std::string& source) {
  const GravityParams& p = c.params;
  fmt::print("calibration from {}: {} poses\n", source, c.poses);
  fmt::print("  weight G             {:.4f} N\n", p.weight);
  fmt::print("  centre of mass r     {} m\n", triple(p.com, 5));
  fmt::print("  base tilt th1, th2   {:.4f}, {:.4f} deg\n", p.tilt_x / kDeg, p.tilt_y / kDeg);
  fmt::print("  force bias F0        {} N\n", triple(p.force_bias, 4));
  fmt::print("  torque bias M0       {} N*m\n", triple(p.torque_bias, 5));
  fmt::print("  residual RMS         force {} N, torque {} N*m\n", triple(c.force_rms, 4), triple(c.torque_rms, 5));
  fmt::print("  condition            torque step {:.3g}, force step {:.3g}\n", c.torque_condition, c.force_condition);
  std::string outliers;
  for (const auto i : c.outliers)
    outliers += fmt::format("{}pose {} (row {})", outliers.empty() ? "" : ", ", i + 1, i + 1);
  fmt::print("  outliers             {}\n", outliers.empty() ? "none" : outliers);
}

// calibrate POSES.csv: identify, print, write the YAML
int run_identify(const CalibrateOptions& o) {
  const auto poses = io::parse_poses_csv(io::read_text_file(o.poses, io::kMaxPoseCsvBytes, "pose CSV"), o.poses);
  const GravityIdentification c = identify_gravity(poses);
  const std::string out = o.out.empty() ? "calib.yaml" : o.out;
  write_whole(out, io::calibration_yaml(c));
  print_summary(c, o.poses);
  fmt::print("wrote {}\n", out);
  // the paper's Figure 8: each pose's wrench before and after compensation, data then figure
  if (o.plot) {
    const std::filesystem::path dir = std::filesystem::absolute(out).parent_path();
    const std::filesystem::path csv = dir / "calibration-wrench.csv";
    write_whole(csv.string(), io::calibration_wrench_csv(poses, c.params));
    report::plot_calibration(csv, dir, std::filesystem::path(o.poses).filename().string());
    fmt::print("wrote {} and calibration-wrench.png, .svg beside it\n", csv.string());
  }
  return 0;
}

// calibrate --synthesize N: noisy poses of a known tool at suggested orientations
int run_synthesize(const CalibrateOptions& o) {
  const GravityParams truth = o.truth.empty()
                                  ? GravityParams::paper()
                                  : io::parse_calibration_yaml(io::read_text_file(o.truth, io::kMaxCalibrationBytes,
                                                                                  "calibration file"),
                                                               o.truth);
  const auto orientations = suggest_poses(o.synthesize, o.max_tilt);
  RandomEngine rng(o.seed);
  const auto poses = synthesize_poses(truth, orientations, o.force_noise, o.torque_noise, rng);
  const std::string out = o.out.empty() ? "poses.csv" : o.out;
  write_whole(out, io::poses_csv(poses));
  fmt::print("wrote {} poses to {}: truth {}, tilt cone {} deg, seed {}, noise {} N and {} N*m per axis\n", poses.size(),
             out, o.truth.empty() ? "the paper's Tables 1 and 2" : o.truth, o.max_tilt, o.seed, o.force_noise,
             o.torque_noise);
  return 0;
}

// calibrate --suggest-poses N: orientations to drive the robot to, and how well they condition
int run_suggest(const CalibrateOptions& o) {
  const auto orientations = suggest_poses(o.suggest, o.max_tilt);
  const auto [torque, force] = pose_set_condition(orientations, GravityParams::paper());
  const std::string summary = fmt::format(
      "{} orientations within {} deg of the tool hanging straight down; condition (for the paper's tool) "
      "torque step {:.3g}, force step {:.3g}\n",
      orientations.size(), o.max_tilt, torque, force);
  if (o.out.empty()) {
    fmt::print("{}", io::orientations_csv(orientations));
    fmt::print(stderr, "{}", summary);
    return 0;
  }
  write_whole(o.out, io::orientations_csv(orientations));
  fmt::print("{}wrote {}\n", summary, o.out);
  return 0;
}

int run_calibrate(const CalibrateOptions& o) {
  // exactly one of the three modes
  const int modes = (o.poses.empty() ? 0 : 1) + (o.synthesize > 0 ? 1 : 0) + (o.suggest > 0 ? 1 : 0);
  if (modes != 1)
    throw std::invalid_argument("calibrate: give exactly one of POSES.csv, --synthesize N or --suggest-poses N");
  if (o.plot && o.poses.empty()) throw std::invalid_argument("calibrate: --plot goes with POSES.csv");
  if (o.synthesize > 0) return run_synthesize(o);
  if (o.suggest > 0) return run_suggest(o);
  return run_identify(o);
}

}  // namespace

Command add_calibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Identify the tool's weight, centre of mass, base tilt and sensor zero drift from static poses");
  cmd->add_option("poses", o->poses, "Pose CSV: qw,qx,qy,qz,fx,fy,fz,mx,my,mz (sensor in the base frame; raw wrench)");
  cmd->add_option("--out", o->out, "Output file (calib.yaml; --synthesize: poses.csv; --suggest-poses: stdout)");
  // the counts within a range, checked on the text before it is converted (a negative one would wrap)
  const CLI::Range counts(std::int64_t{3}, static_cast<std::int64_t>(kMaxPoses), "3 to 1000000");
  cmd->add_option("--synthesize", o->synthesize, "Write N synthetic noisy poses of a known tool instead")
      ->type_name("N")
      ->check(counts);
  cmd->add_option("--suggest-poses", o->suggest, "Print N well-conditioned orientations to drive the robot to")
      ->type_name("N")
      ->check(counts);
  cmd->add_option("--seed", o->seed, "Seed of the synthetic noise")->capture_default_str();
  cmd->add_option("--force-noise", o->force_noise, "Synthetic force noise per axis [N]")
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--torque-noise", o->torque_noise, "Synthetic torque noise per axis [N*m]")
      ->capture_default_str()
      ->type_name("NM");
  cmd->add_option("--truth", o->truth,
                  "Calibration YAML of the tool to synthesize (default: the paper's Tables 1 and 2)");
  cmd->add_option("--max-tilt", o->max_tilt, "Tilt cone of suggested or synthetic poses [deg]")
      ->capture_default_str()
      ->type_name("DEG");
  cmd->add_flag("--plot", o->plot,
                "With POSES.csv: draw each pose's wrench before and after compensation (calibration-wrench.png/.svg, "
                "needs gnuplot) beside the YAML");
  cmd->footer(
      "Writes YAML keys weight_N, com_m, tilt_deg, force_bias_N, torque_bias_Nm, residual_rms {force_N,\n"
      "torque_Nm}, condition {torque_step, force_step}, poses, outliers; a bad file writes nothing.");
  return [o] { return run_calibrate(*o); };
}

}  // namespace grindforce::cli
