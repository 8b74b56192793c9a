#include "grindforce/io/calibration_io.hpp"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "grindforce/io/key_reader.hpp"

namespace grindforce::io {
namespace {

constexpr std::array<std::string_view, 10> kColumns = {"qw", "qx", "qy", "qz", "fx", "fy", "fz", "mx", "my", "mz"};
constexpr double kDeg = std::numbers::pi / 180.0;

// the lines of a text without their line ends ("\n" or "\r\n"); a final line end adds no line
std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const auto eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
  }
  return lines;
}

// the comma-separated cells of a line, empty ones included
std::vector<std::string_view> cells_of(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

// "'fz'" for a column index, "(none)" past the last
std::string column_name(std::size_t c) { return c < kColumns.size() ? fmt::format("'{}'", kColumns[c]) : "(none)"; }

// a cell as the messages echo it: at most 40 characters, anything unprintable as '?', and how long
// it was when cut
std::string shown(std::string_view cell) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (const char c : cell.substr(0, kMax)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (cell.size() > kMax) out += fmt::format("... ({} characters)", cell.size());
  return out;
}

// the header: exactly the ten names, in order
void check_header(std::string_view line, const std::string& src) {
  const auto cells = cells_of(line);
  for (std::size_t c = 0; c < std::max(cells.size(), kColumns.size()); ++c) {
    if (c >= cells.size())
      throw std::invalid_argument(fmt::format("{}: header (line 1), column {} {}: missing (expected {})", src, c + 1,
                                              column_name(c), kPoseCsvHeader));
    if (c >= kColumns.size())
      throw std::invalid_argument(fmt::format("{}: header (line 1), column {} '{}': an extra column (expected {})", src,
                                              c + 1, shown(cells[c]), kPoseCsvHeader));
    if (cells[c] != kColumns[c])
      throw std::invalid_argument(fmt::format("{}: header (line 1), column {}: expected {}, got '{}' (expected {})", src,
                                              c + 1, column_name(c), shown(cells[c]), kPoseCsvHeader));
  }
}

// one cell as a finite number, the whole cell consumed
double cell_number(std::string_view cell, const std::string& where) {
  double v = 0.0;
  const auto [next, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (cell.empty() || ec != std::errc() || next != cell.data() + cell.size())
    throw std::invalid_argument(where + ": '" + shown(cell) + "' is not a number");
  if (!std::isfinite(v)) throw std::invalid_argument(where + ": '" + shown(cell) + "' is not finite");
  return v;
}

// "[a, b, c]" with shortest round-trip decimals
template <class V>
std::string list(const V& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{}", i > 0 ? ", " : "", v[i]);
  return out + "]";
}

// exactly n finite numbers at `key` (a number when n is 1, else a list of n)
Eigen::VectorXd finite_numbers(KeyReader& in, const std::string& key, Eigen::Index n) {
  if (!in.has(key)) in.fail(key, "missing (required)" + in.near_miss(key));
  // one number, or a list of exactly n
  const std::vector<double> v = n == 1 ? std::vector<double>{in.number(key)} : in.numbers(key);
  if (static_cast<Eigen::Index>(v.size()) != n) in.fail(key, fmt::format("expected a list of {} numbers", n));
  // each finite
  Eigen::VectorXd out(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out[i] = v[static_cast<std::size_t>(i)];
    if (!std::isfinite(out[i])) in.fail(key, "expected a finite number");
  }
  return out;
}

}  // namespace

std::vector<GravityPose> parse_poses_csv(std::string_view text, std::string_view source) {
  const std::string src(source);
  // what spreadsheets add: a UTF-8 byte order mark before the header, blank lines after the rows
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  auto lines = lines_of(text);
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string_view::npos) lines.pop_back();
  if (lines.empty())
    throw std::invalid_argument(src + ": empty file (expected the header " + std::string(kPoseCsvHeader) + ")");
  check_header(lines.front(), src);
  if (lines.size() - 1 > kMaxPoses)
    throw std::invalid_argument(
        fmt::format("{}: {} data rows; at most {} poses are read", src, lines.size() - 1, kMaxPoses));
  std::vector<GravityPose> poses;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::size_t row = l;
    const auto cells = cells_of(lines[l]);
    const std::string at = fmt::format("{}: row {} (line {})", src, row, l + 1);
    // exactly ten cells
    if (cells.size() < kColumns.size())
      throw std::invalid_argument(fmt::format("{}, column {} {}: missing (the row has {} of {} cells)", at,
                                              cells.size() + 1, column_name(cells.size()), cells.size(),
                                              kColumns.size()));
    if (cells.size() > kColumns.size())
      throw std::invalid_argument(fmt::format("{}, column {}: an extra cell '{}' (a row has {} cells: {})", at,
                                              kColumns.size() + 1, shown(cells[kColumns.size()]), kColumns.size(),
                                              kPoseCsvHeader));
    // ten finite numbers
    std::array<double, 10> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c)
      v[c] = cell_number(cells[c], fmt::format("{}, column {} {}", at, c + 1, column_name(c)));
    // a unit quaternion
    GravityPose pose;
    pose.orientation = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
    const double norm = pose.orientation.norm();
    if (!(std::abs(norm - 1.0) <= GravityCompensator::kQuaternionTolerance))
      throw std::invalid_argument(
          fmt::format("{}, columns 1-4 'qw'..'qz': the quaternion's norm is {:.6g}, off from 1 by "
                      "more than 1e-3",
                      at, norm));
    pose.wrench.force = {v[4], v[5], v[6]};
    pose.wrench.torque = {v[7], v[8], v[9]};
    poses.push_back(pose);
  }
  if (poses.size() < 3)
    throw std::invalid_argument(fmt::format("{}: {} data row(s); at least 3 poses are needed", src, poses.size()));
  return poses;
}

std::string poses_csv(std::span<const GravityPose> poses) {
  std::string out(kPoseCsvHeader);
  out += '\n';
  for (const auto& p : poses) {
    const Eigen::Quaterniond& q = p.orientation;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", q.w(), q.x(), q.y(), q.z(), p.wrench.force.x(),
                       p.wrench.force.y(), p.wrench.force.z(), p.wrench.torque.x(), p.wrench.torque.y(),
                       p.wrench.torque.z());
  }
  return out;
}

std::string orientations_csv(std::span<const Eigen::Quaterniond> orientations) {
  std::string out(kOrientationCsvHeader);
  out += '\n';
  for (const auto& q : orientations) out += fmt::format("{},{},{},{}\n", q.w(), q.x(), q.y(), q.z());
  return out;
}

std::string calibration_yaml(const GravityIdentification& c) {
  const GravityParams& p = c.params;
  std::string outliers = "[";
  for (std::size_t i = 0; i < c.outliers.size(); ++i)
    outliers += fmt::format("{}{}", i > 0 ? ", " : "", c.outliers[i] + 1);
  outliers += "]";
  return fmt::format(
      "# grindforce calibrate: the tool's weight and centre of mass, the base's tilt and the sensor's zero drift\n"
      "weight_N: {}\n"
      "com_m: {}\n"
      "tilt_deg: [{}, {}]\n"
      "force_bias_N: {}\n"
      "torque_bias_Nm: {}\n"
      "residual_rms:\n  force_N: {}\n  torque_Nm: {}\n"
      "condition:\n  torque_step: {}\n  force_step: {}\n"
      "poses: {}\n"
      "outliers: {}  # pose numbers (data rows of the CSV) whose residual is far outside the rest\n",
      p.weight, list(p.com), p.tilt_x / kDeg, p.tilt_y / kDeg, list(p.force_bias), list(p.torque_bias), list(c.force_rms),
      list(c.torque_rms), c.torque_condition, c.force_condition, c.poses, outliers);
}

GravityParams parse_calibration_yaml(std::string_view text, std::string_view source) {
  KeyReader in(std::string(source), text, {.document = "calibration"});
  GravityParams p;
  p.weight = finite_numbers(in, "weight_N", 1)[0];
  p.com = finite_numbers(in, "com_m", 3);
  const Eigen::VectorXd tilt = finite_numbers(in, "tilt_deg", 2);
  p.tilt_x = tilt[0] * kDeg;
  p.tilt_y = tilt[1] * kDeg;
  p.force_bias = finite_numbers(in, "force_bias_N", 3);
  p.torque_bias = finite_numbers(in, "torque_bias_Nm", 3);
  // what calibration_yaml writes besides the parameters is allowed and ignored; nothing else is
  for (const char* written : {"residual_rms", "condition", "poses", "outliers"}) in.ignore(written);
  in.finish();
  p.validate(std::string(source));
  return p;
}

std::string calibration_wrench_csv(std::span<const GravityPose> poses, const GravityParams& params) {
  GravityCompensator compensator;
  compensator.configure(params);
  std::string out(kCalibrationWrenchCsvHeader);
  out += '\n';
  for (std::size_t i = 0; i < poses.size(); ++i) {
    // the raw wrench, then what compensation leaves of it
    Wrench left;
    if (compensator.compensate(poses[i].orientation, poses[i].wrench, left) != Status::ok)
      throw std::invalid_argument(fmt::format("pose {}: cannot be compensated (non-finite or non-unit)", i + 1));
    const Wrench& raw = poses[i].wrench;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", i + 1, raw.force.x(), raw.force.y(), raw.force.z(),
                       raw.torque.x(), raw.torque.y(), raw.torque.z(), left.force.x(), left.force.y(), left.force.z(),
                       left.torque.x(), left.torque.y(), left.torque.z());
  }
  return out;
}

}  // namespace grindforce::io
