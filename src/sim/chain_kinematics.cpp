#include "grindforce/sim/chain_kinematics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

// Every expression below is one of MuJoCo 2.2's in its order of operations (floating-point
// addition is commutative but not associative, so the grouping is what must match); this file is
// compiled with -ffp-contract=off so that no multiply-add is fused where MuJoCo's build fuses none.

namespace grindforce::sim {

namespace {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;
using Mat3 = std::array<double, 9>;

// a row-major matrix times a vector
[[gnu::always_inline]] inline Vec3 rot_vec_mat(const Vec3& v, const Mat3& m) noexcept {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

// the Hamilton product a b
[[gnu::always_inline]] inline Quat mul_quat(const Quat& a, const Quat& b) noexcept {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

// a unit quaternion's rotation matrix, row-major; the identity exactly for the null rotation
[[gnu::always_inline]] inline Mat3 quat_to_mat(const Quat& q) noexcept {
  if (q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double q00 = q[0] * q[0], q01 = q[0] * q[1], q02 = q[0] * q[2], q03 = q[0] * q[3];
  const double q11 = q[1] * q[1], q12 = q[1] * q[2], q13 = q[1] * q[3];
  const double q22 = q[2] * q[2], q23 = q[2] * q[3], q33 = q[3] * q[3];
  return {q00 + q11 - q22 - q33, 2 * (q12 - q03), 2 * (q13 + q02), 2 * (q12 + q03),      q00 - q11 + q22 - q33,
          2 * (q23 - q01),       2 * (q13 - q02), 2 * (q23 + q01), q00 - q11 - q22 + q33};
}

// v rotated by q (v + 2 q_xyz x (q_w v + q_xyz x v)); a zero v and the null rotation exactly
[[gnu::always_inline]] inline Vec3 rot_vec_quat(const Vec3& v, const Quat& q) noexcept {
  if (v[0] == 0 && v[1] == 0 && v[2] == 0) return {0, 0, 0};
  if (q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0) return v;
  const double t0 = q[0] * v[0] + q[2] * v[2] - q[3] * v[1];
  const double t1 = q[0] * v[1] + q[3] * v[0] - q[1] * v[2];
  const double t2 = q[0] * v[2] + q[1] * v[1] - q[2] * v[0];
  return {v[0] + 2 * (q[2] * t2 - q[3] * t1), v[1] + 2 * (q[3] * t0 - q[1] * t2), v[2] + 2 * (q[1] * t1 - q[2] * t0)};
}

// q scaled by 1/|q| (MuJoCo 2.2 rescales also when |q| is 1 to within rounding)
[[gnu::always_inline]] inline void normalize(Quat& q) noexcept {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (norm < mjMINVAL) {
    q = {1, 0, 0, 0};
    return;
  }
  const double inverse = 1 / norm;
  for (double& c : q) c *= inverse;
}

// a x b
[[gnu::always_inline]] inline Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// MuJoCo's array of 3 or 4 numbers as a fixed-size vector
template <std::size_t N>
std::array<double, N> copy_of(const mjtNum* p) {
  std::array<double, N> a{};
  std::copy(p, p + N, a.begin());
  return a;
}

[[noreturn]] void refuse(const std::string& why) {
  throw std::invalid_argument("SerialChainKinematics: the model is not the arm's serial chain: " + why);
}

}  // namespace

SerialChainKinematics::SerialChainKinematics(const mjModel_* m, int site) {
  // the shape evaluate() assumes: a chain of bodies, hinges in order, the site on the last body
  if (m->nbody != kBodies + 1) refuse(std::to_string(m->nbody) + " bodies, not " + std::to_string(kBodies + 1));
  if (m->njnt != kPandaJoints || m->nv != kPandaJoints || m->nq != kPandaJoints)
    refuse(std::to_string(m->njnt) + " joints, not " + std::to_string(kPandaJoints));
  if (site < 0 || site >= m->nsite || m->site_bodyid[site] != kBodies) refuse("the site is not on the last body");
  if (m->nmocap != 0) refuse("it has mocap bodies");
  int joints = 0;
  for (int i = 1; i <= kBodies; ++i) {
    if (m->body_parentid[i] != i - 1 || m->body_rootid[i] != 1) refuse("body " + std::to_string(i) + " is off the chain");
    if (m->body_jntnum[i] > 1) refuse("body " + std::to_string(i) + " has more than one joint");
    Body& b = bodies_[static_cast<std::size_t>(i - 1)];
    b.pos = copy_of<3>(m->body_pos + 3 * i);
    b.quat = copy_of<4>(m->body_quat + 4 * i);
    b.ipos = copy_of<3>(m->body_ipos + 3 * i);
    b.sameframe = m->body_sameframe[i] != 0;
    b.mass = m->body_mass[i];
    if (m->body_jntnum[i] == 1) {
      const int j = m->body_jntadr[i];
      if (j != joints || m->jnt_type[j] != mjJNT_HINGE || m->jnt_qposadr[j] != j || m->jnt_dofadr[j] != j ||
          m->dof_parentid[j] != j - 1)
        refuse("joint " + std::to_string(j) + " is not the chain's next hinge");
      b.joint = j;
      b.axis = copy_of<3>(m->jnt_axis + 3 * j);
      b.anchor = copy_of<3>(m->jnt_pos + 3 * j);
      b.qpos0 = m->qpos0[j];
      ++joints;
    }
  }
  if (joints != kPandaJoints) refuse(std::to_string(joints) + " hinges on the chain");
  site_pos_ = copy_of<3>(m->site_pos + 3 * site);
  site_quat_ = copy_of<4>(m->site_quat + 4 * site);
  site_sameframe_ = m->site_sameframe[site] != 0;
}

void SerialChainKinematics::evaluate(const PandaVector& q, SiteKinematics& out) const noexcept {
  // the bodies' frames from the base outwards (mj_kinematics), the world at the origin
  // (every element is written before it is read: no clearing)
  std::array<Vec3, kBodies> xpos;
  std::array<Quat, kBodies> xquat;
  std::array<Mat3, kBodies> xmat;
  std::array<Vec3, kPandaJoints> xaxis;
  std::array<Vec3, kPandaJoints> xanchor;
  // each hinge's rotation (independent of the chain, so computed first)
  std::array<Quat, kPandaJoints> local;
  for (const Body& b : bodies_) {
    if (b.joint < 0) continue;
    const auto j = static_cast<std::size_t>(b.joint);
    const double angle = q[j] - b.qpos0;
    local[j] = {1, 0, 0, 0};
    if (angle != 0) {
      const double s = std::sin(angle * 0.5);
      local[j] = {std::cos(angle * 0.5), b.axis[0] * s, b.axis[1] * s, b.axis[2] * s};
    }
  }
  Vec3 parent_pos{0, 0, 0};
  Quat parent_quat{1, 0, 0, 0};
  Mat3 parent_mat{1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (std::size_t i = 0; i < kBodies; ++i) {
    const Body& b = bodies_[i];
    // the fixed offset from the parent
    const Vec3 offset = rot_vec_mat(b.pos, parent_mat);
    Vec3 pos{parent_pos[0] + offset[0], parent_pos[1] + offset[1], parent_pos[2] + offset[2]};
    Quat quat = mul_quat(parent_quat, b.quat);
    // the hinge: its axis and anchor in the base, the rotation about it, the anchor kept in place
    if (b.joint >= 0) {
      const auto j = static_cast<std::size_t>(b.joint);
      const Vec3 axis = rot_vec_quat(b.axis, quat);
      Vec3 anchor = rot_vec_quat(b.anchor, quat);
      for (std::size_t a = 0; a < 3; ++a) anchor[a] += pos[a];
      quat = mul_quat(quat, local[j]);
      const Vec3 moved = rot_vec_quat(b.anchor, quat);
      for (std::size_t a = 0; a < 3; ++a) pos[a] += ((anchor[a] - pos[a]) - moved[a]);
      xaxis[j] = axis;
      xanchor[j] = anchor;
    }
    normalize(quat);
    xpos[i] = pos;
    xquat[i] = quat;
    xmat[i] = quat_to_mat(quat);
    parent_pos = pos;
    parent_quat = quat;
    parent_mat = xmat[i];
  }
  // the chain's centre of mass, summed from the tip inwards (mj_comPos's subtree_com of the root)
  Vec3 moment{0, 0, 0};
  double mass = 0.0;
  for (std::size_t k = kBodies; k-- > 0;) {
    const Body& b = bodies_[k];
    Vec3 xipos = xpos[k];
    if (!b.sameframe) {
      const Vec3 r = rot_vec_mat(b.ipos, xmat[k]);
      for (std::size_t a = 0; a < 3; ++a) xipos[a] = r[a] + xpos[k][a];
    }
    Vec3 subtree{0 + moment[0], 0 + moment[1], 0 + moment[2]};
    for (std::size_t a = 0; a < 3; ++a) subtree[a] += xipos[a] * b.mass;
    moment = subtree;
    mass = (0 + mass) + b.mass;
    if (k == 0 && mass < mjMINVAL) moment = xipos;
  }
  Vec3 com = moment;
  if (!(mass < mjMINVAL)) {
    const double inverse = 1.0 / std::max(mjMINVAL, mass);
    for (std::size_t a = 0; a < 3; ++a) com[a] = moment[a] * inverse;
  }
  // the site's frame (mj_local2Global)
  const std::size_t last = kBodies - 1;
  if (site_sameframe_) {
    out.position = xpos[last];
    out.rotation = xmat[last];
  } else {
    const Vec3 r = rot_vec_mat(site_pos_, xmat[last]);
    for (std::size_t a = 0; a < 3; ++a) out.position[a] = r[a] + xpos[last][a];
    out.rotation = quat_to_mat(mul_quat(xquat[last], site_quat_));
  }
  // the Jacobian's columns from the motion dofs about the centre of mass (mj_comPos, mj_jac)
  const Vec3 lever{out.position[0] - com[0], out.position[1] - com[1], out.position[2] - com[2]};
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const Vec3 to_com{com[0] - xanchor[j][0], com[1] - xanchor[j][1], com[2] - xanchor[j][2]};
    const Vec3 linear = cross(xaxis[j], to_com);
    const Vec3 turn = cross(xaxis[j], lever);
    for (std::size_t a = 0; a < 3; ++a) {
      out.jacr[j + kPandaJoints * a] = xaxis[j][a];
      out.jacp[j + kPandaJoints * a] = linear[a] + turn[a];
    }
  }
}

}  // namespace grindforce::sim
