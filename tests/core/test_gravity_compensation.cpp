// The gravity and zero-drift model and its compensator: the exact inverse, a trajectory with
// identified parameters, and every kind of bad sample.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"

namespace grindforce {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// the sensor's orientation at sample k of a smooth 1000-sample path: the tool axis wandering up to
// 40 deg from the vertical, spinning slowly about itself
Eigen::Quaterniond path_orientation(int k) {
  const double t = static_cast<double>(k) / 1000.0;
  const Eigen::Quaterniond home(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  const double tilt = 40.0 * std::numbers::pi / 180.0 * std::sin(std::numbers::pi * t);
  const double azimuth = 2.0 * std::numbers::pi * 1.5 * t;
  const Eigen::Vector3d axis(-std::sin(azimuth), std::cos(azimuth), 0.0);
  return Eigen::AngleAxisd(tilt, axis) * home * Eigen::AngleAxisd(std::numbers::pi * t, Eigen::Vector3d::UnitZ());
}

// a contact wrench that changes along the path, so compensation cannot just subtract a constant
Wrench path_contact(int k) {
  const double t = static_cast<double>(k) / 1000.0;
  return Wrench{{0.3 * std::sin(7.0 * t), -0.2 * t, -5.0 - std::cos(3.0 * t)}, {0.01 * t, -0.02 * std::sin(t), 0.005}};
}

GravityCompensator configured(const GravityParams& p) {
  GravityCompensator c;
  c.configure(p);
  return c;
}

// b has the tilt's signs and the weight's magnitude (spec: (G c1 s2, -G s1, -G c1 c2))
TEST(GravityParams, WeightInBaseFollowsTheSpec) {
  const GravityParams p = GravityParams::paper();
  const Eigen::Vector3d b = p.gravity_in_base();
  EXPECT_NEAR(b.norm(), 8.956, 1e-12);
  EXPECT_NEAR(b.y(), -8.956 * std::sin(0.8052 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_GT(b.x(), 0.0);
  EXPECT_LT(b.z(), -8.9);
}

// a bad parameter is refused with its field, value and range
TEST(GravityParams, ValidateNamesTheField) {
  GravityParams p = GravityParams::paper();
  p.weight = -1.0;
  try {
    p.validate("calib");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("calib.weight = -1"), std::string::npos) << e.what();
  }
  p = GravityParams::paper();
  p.com.y() = kNaN;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = GravityParams::paper();
  p.tilt_y = 2.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// with the true parameters the compensator gives back exactly the contact wrench added
TEST(GravityCompensator, TrueParametersInvertTheModel) {
  const GravityParams truth = GravityParams::paper();
  const GravityCompensator c = configured(truth);
  for (int k = 0; k < 1000; k += 37) {
    const Eigen::Quaterniond q = path_orientation(k);
    const Wrench g = gravity_wrench(truth, q), e = path_contact(k);
    Wrench out;
    ASSERT_EQ(c.compensate(q, Wrench{g.force + e.force, g.torque + e.torque}, out), Status::ok);
    EXPECT_LT((out.force - e.force).norm(), 1e-12);
    EXPECT_LT((out.torque - e.torque).norm(), 1e-13);
  }
}

// the figure: along 1000 samples, parameters identified from 10 noisy poses leave less than
// 0.1 N and 0.03 N*m; uncompensated, the weight and the drift are several newtons
TEST(GravityCompensator, IdentifiedParametersLeaveLessThanThePapersResidual) {
  const GravityParams truth = GravityParams::paper();
  for (const std::uint64_t seed : {3u, 11u, 29u}) {
    RandomEngine rng(seed);
    const auto orientations = suggest_poses(10, 60.0);
    const GravityIdentification id = identify_gravity(synthesize_poses(truth, orientations, 0.05, 0.002, rng));
    const GravityCompensator c = configured(id.params);
    double worst_f = 0.0, worst_m = 0.0, raw_f = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const Eigen::Quaterniond q = path_orientation(k);
      const Wrench g = gravity_wrench(truth, q), e = path_contact(k);
      const Wrench measured{g.force + e.force, g.torque + e.torque};
      Wrench out;
      ASSERT_EQ(c.compensate(q, measured, out), Status::ok);
      worst_f = std::max(worst_f, (out.force - e.force).cwiseAbs().maxCoeff());
      worst_m = std::max(worst_m, (out.torque - e.torque).cwiseAbs().maxCoeff());
      raw_f = std::max(raw_f, (measured.force - e.force).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_f, 0.1) << "seed " << seed;
    EXPECT_LT(worst_m, 0.03) << "seed " << seed;
    EXPECT_GT(raw_f, 5.0) << "seed " << seed;
  }
}

// NaN or inf anywhere: a fault, and the output untouched
TEST(GravityCompensator, NonFiniteInputIsAFault) {
  const GravityCompensator c = configured(GravityParams::paper());
  const Eigen::Quaterniond q = path_orientation(100);
  const Wrench good = gravity_wrench(GravityParams::paper(), q);
  const Wrench sentinel{{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}};
  for (int i = 0; i < 6; ++i) {
    Wrench bad = good;
    (i < 3 ? bad.force[i] : bad.torque[i - 3]) = i % 2 == 0 ? kNaN : kInf;
    Wrench out = sentinel;
    EXPECT_EQ(c.compensate(q, bad, out), Status::non_finite_input) << i;
    EXPECT_EQ(out.force, sentinel.force);
    EXPECT_EQ(out.torque, sentinel.torque);
  }
  Wrench out = sentinel;
  Eigen::Quaterniond nan_q = q;
  nan_q.w() = kNaN;
  EXPECT_EQ(c.compensate(nan_q, good, out), Status::non_finite_input);
  EXPECT_EQ(out.force, sentinel.force);
}

// a quaternion whose norm is off by more than 1e-3 is refused; within it, it is normalised
TEST(GravityCompensator, QuaternionNormIsChecked) {
  const GravityParams truth = GravityParams::paper();
  const GravityCompensator c = configured(truth);
  const Eigen::Quaterniond q = path_orientation(500);
  const Wrench g = gravity_wrench(truth, q);
  Wrench out;
  Eigen::Quaterniond scaled = q;
  scaled.coeffs() *= 1.0 + 0.9e-3;
  EXPECT_EQ(c.compensate(scaled, g, out), Status::ok);
  EXPECT_LT(out.force.norm(), 1e-12);
  scaled.coeffs() = q.coeffs() * (1.0 + 1.1e-3);
  EXPECT_EQ(c.compensate(scaled, g, out), Status::input_out_of_range);
}

// an unconfigured compensator refuses to run
TEST(GravityCompensator, UnconfiguredIsAFault) {
  const GravityCompensator c;
  Wrench out;
  EXPECT_EQ(c.compensate(Eigen::Quaterniond::Identity(), Wrench{}, out), Status::not_configured);
  EXPECT_FALSE(c.configured());
}

}  // namespace
}  // namespace grindforce
