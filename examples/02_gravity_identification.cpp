// Example 2: identify the tool's weight and the sensor's zero drift, then compensate.
//
// Drive the robot (tool in the air) to the suggested orientations, record the raw wrench at each,
// identify, and the GravityCompensator removes weight and drift from every later reading. Here the
// "recordings" are synthesised from a known tool (Table 1's 11.6 N spindle) with sensor noise, so
// the example can check what it identified.
#include <cmath>
#include <cstdio>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/random.hpp"

int main() {
  using namespace grindforce;
  // the orientations to record, spread over a 60 degree cone about the vertical
  const std::vector<Eigen::Quaterniond> orientations = suggest_poses(12, 60.0);

  // what the sensor would read there (your recordings), from a tool you would not know
  GravityParams tool;
  tool.weight = 11.6;
  tool.com = Eigen::Vector3d(0.002, -0.001, 0.08);
  tool.force_bias = Eigen::Vector3d(0.6, -0.4, 1.2);
  tool.torque_bias = Eigen::Vector3d(0.02, 0.01, -0.03);
  RandomEngine rng(7);
  const std::vector<GravityPose> recorded = synthesize_poses(tool, orientations, 0.05, 0.002, rng);

  // identify: two least-squares steps, with residuals and the condition of the pose set
  const GravityIdentification id = identify_gravity(recorded);
  std::printf("weight %.3f N (true %.1f), com z %.4f m (true %.3f), %zu poses, %zu outliers\n", id.params.weight,
              tool.weight, id.params.com.z(), tool.com.z(), id.poses, id.outliers.size());

  // compensate a new reading: the tool pressing 5 N along the sensor's z at a tilted pose
  GravityCompensator compensator;
  compensator.configure(id.params);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY()));
  Wrench raw = gravity_wrench(tool, q);
  raw.force.z() += 5.0;
  Wrench contact;
  if (compensator.compensate(q, raw, contact) != Status::ok) return 1;
  std::printf("contact force z %.3f N (5 N pressed)\n", contact.force.z());
  return std::abs(id.params.weight - tool.weight) < 0.1 && std::abs(contact.force.z() - 5.0) < 0.1 ? 0 : 1;
}
