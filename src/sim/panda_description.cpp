#include "grindforce/sim/panda_description.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace grindforce::sim {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;
// the capacities the model asks MuJoCo for: with contacts off a row per joint limit side and per
// dof's friction loss is the most it can use, and 8 to spare; no contact is made, 8 to spare; a
// scratch stack of mjtNums [8 bytes each] of which a step uses about 0.2 %
constexpr int kConstraintRows = 3 * kPandaJoints + 8;
constexpr int kContacts = 8;
constexpr int kStackNumbers = 1 << 16;

// a number MuJoCo reads back to the same double
std::string num(double x) { return fmt::format("{:.17g}", x); }

// the pose attributes of a body placed by one MDH row (joint angle zero): RotX(alpha) TransX(a) TransZ(d)
std::string mdh_pose(const MdhRow& r) {
  const double px = r.a;
  const double py = -std::sin(r.alpha) * r.d;
  const double pz = std::cos(r.alpha) * r.d;
  return fmt::format(R"(pos="{} {} {}" quat="{} {} 0 0")", num(px), num(py), num(pz), num(std::cos(r.alpha / 2.0)),
                     num(std::sin(r.alpha / 2.0)));
}

}  // namespace

std::array<MdhRow, kPandaJoints + 1> panda_mdh() {
  return {{{0.0, 0.333, 0.0},
           {0.0, 0.0, -kHalfPi},
           {0.0, 0.316, kHalfPi},
           {0.0825, 0.0, kHalfPi},
           {-0.0825, 0.384, -kHalfPi},
           {0.0, 0.0, kHalfPi},
           {0.088, 0.0, kHalfPi},
           {0.0, 0.107, 0.0}}};
}

PandaLimits panda_limits() {
  return {{-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973},
          {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973},
          {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61},
          {87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0}};
}

std::array<LinkInertia, kPandaJoints> panda_gaz_inertia() {
  return {{
      {4.970684, {3.875e-3, 2.081e-3, -0.04762}, {0.70337, 0.70661, 9.117e-3, -1.39e-4, 6.772e-3, 1.9169e-2}},
      {0.646926, {-3.141e-3, -2.872e-2, 3.495e-3}, {7.962e-3, 2.811e-2, 2.5995e-2, -3.925e-3, 1.0254e-2, 7.04e-4}},
      {3.228604, {2.7518e-2, 3.9252e-2, -6.6502e-2}, {3.7242e-2, 3.6155e-2, 1.083e-2, -4.761e-3, -1.1396e-2, -1.2805e-2}},
      {3.587895, {-5.317e-2, 1.04419e-1, 2.7454e-2}, {2.5853e-2, 1.9552e-2, 2.8323e-2, 7.796e-3, -1.332e-3, 8.641e-3}},
      {1.225946, {-1.1953e-2, 4.1065e-2, -3.8437e-2}, {3.5549e-2, 2.9474e-2, 8.627e-3, -2.117e-3, -4.037e-3, 2.29e-4}},
      {1.666555, {6.0149e-2, -1.4117e-2, -1.0517e-2}, {1.964e-3, 4.354e-3, 5.433e-3, 1.09e-4, -1.158e-3, 3.41e-4}},
      {0.735522, {1.0517e-2, -4.252e-3, 6.1597e-2}, {1.2516e-2, 1.0027e-2, 4.815e-3, -4.28e-4, -1.196e-3, -7.41e-4}},
  }};
}

PandaVector panda_joint_damping() { return {120.0, 120.0, 100.0, 100.0, 20.0, 15.0, 6.0}; }

std::string panda_mjcf(const PandaToolParams& tool, double timestep, const PandaVector& damping) {
  const auto mdh = panda_mdh();
  const auto links = panda_gaz_inertia();
  const PandaLimits lim = panda_limits();
  std::string xml;
  // header: Euler integration (implicit in joint damping), gravity, no native contact; the
  // capacities this arm can use, so the compiler's mjData and every mjData made from the model
  // take about 0.5 MB, not MuJoCo's defaults of about 10 MB that are zeroed, page by page
  xml += fmt::format(
      "<mujoco model=\"grindforce-panda\">\n"
      "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
      "  <size njmax=\"{}\" nconmax=\"{}\" nstack=\"{}\"/>\n"
      "  <option timestep=\"{}\" integrator=\"Euler\" gravity=\"0 0 {}\">\n"
      "    <flag contact=\"disable\"/>\n"
      "  </option>\n"
      "  <worldbody>\n"
      "    <body name=\"link0\">\n"
      "      <inertial pos=\"-0.041018 -0.00014 0.049974\" mass=\"0.629769\" diaginertia=\"0.003 0.003 0.003\"/>\n",
      kConstraintRows, kContacts, kStackNumbers, num(timestep), num(-tool.gravity));
  // the chain: one body per MDH frame, each with its hinge and Gaz's inertia
  std::string indent = "      ";
  for (int i = 0; i < kPandaJoints; ++i) {
    const auto& l = links[static_cast<std::size_t>(i)];
    const auto& I = l.inertia;
    const auto u = static_cast<std::size_t>(i);
    xml += fmt::format("{}<body name=\"link{}\" {}>\n", indent, i + 1, mdh_pose(mdh[u]));
    xml += fmt::format("{}  <joint name=\"joint{}\" axis=\"0 0 1\" range=\"{} {}\" damping=\"{}\"/>\n", indent, i + 1,
                       num(lim.q_min[u]), num(lim.q_max[u]), num(damping[u]));
    xml += fmt::format("{}  <inertial pos=\"{} {} {}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n", indent,
                       num(l.com.x()), num(l.com.y()), num(l.com.z()), num(l.mass), num(I[0]), num(I[1]), num(I[2]),
                       num(I[3]), num(I[4]), num(I[5]));
    indent += "  ";
  }
  // the flange, then the sensor site and the tool (a disc of the tool's weight at its centre of mass)
  const double mass = tool.weight / tool.gravity;
  const double r = tool.disc_radius;
  const double ixy = mass * r * r / 4.0;
  xml += fmt::format("{}<body name=\"flange\" {}>\n", indent, mdh_pose(mdh[kPandaJoints]));
  xml += fmt::format("{}  <body name=\"tool\">\n", indent);
  xml += fmt::format("{}    <inertial pos=\"{} {} {}\" mass=\"{}\" diaginertia=\"{} {} {}\"/>\n", indent,
                     num(tool.com.x()), num(tool.com.y()), num(tool.com.z()), num(mass), num(ixy), num(ixy),
                     num(2.0 * ixy));
  xml += fmt::format("{}    <site name=\"ft_site\" pos=\"0 0 0\"/>\n", indent);
  xml += fmt::format("{}    <site name=\"tcp\" pos=\"0 0 {}\"/>\n", indent, num(tool.length));
  xml += fmt::format(
      "{}    <geom type=\"cylinder\" size=\"{} 0.005\" pos=\"0 0 {}\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n",
      indent, num(r), num(tool.length - 0.005));
  xml += fmt::format("{}  </body>\n{}</body>\n", indent, indent);
  // close the chain
  for (int i = kPandaJoints; i >= 0; --i) {
    indent.resize(indent.size() - 2);
    xml += indent + "</body>\n";
  }
  // the 6-axis sensor between flange and tool
  xml +=
      "  </worldbody>\n"
      "  <sensor>\n"
      "    <force name=\"ft_force\" site=\"ft_site\"/>\n"
      "    <torque name=\"ft_torque\" site=\"ft_site\"/>\n"
      "  </sensor>\n"
      "</mujoco>\n";
  return xml;
}

Eigen::Isometry3d panda_mdh_flange(const PandaVector& q) {
  const auto mdh = panda_mdh();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // T_i = RotX(alpha) TransX(a) RotZ(theta) TransZ(d), theta = q_i, then the flange with theta = 0
  for (std::size_t i = 0; i <= kPandaJoints; ++i) {
    const double theta = i < kPandaJoints ? q[i] : 0.0;
    T = T * Eigen::AngleAxisd(mdh[i].alpha, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(mdh[i].a, 0.0, 0.0) *
        Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0.0, 0.0, mdh[i].d);
  }
  return T;
}

}  // namespace grindforce::sim
