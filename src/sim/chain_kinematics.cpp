#include "grindforce/sim/chain_kinematics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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

// the motion cross product vel x v of two 6-d motion vectors (rotation first)
[[gnu::always_inline]] inline void cross_motion(mjtNum res[6], const mjtNum vel[6], const mjtNum v[6]) noexcept {
  res[0] = -vel[2] * v[1] + vel[1] * v[2];
  res[1] = vel[2] * v[0] - vel[0] * v[2];
  res[2] = -vel[1] * v[0] + vel[0] * v[1];
  res[3] = -vel[2] * v[4] + vel[1] * v[5];
  res[4] = vel[2] * v[3] - vel[0] * v[5];
  res[5] = -vel[1] * v[3] + vel[0] * v[4];
  res[3] += -vel[5] * v[1] + vel[4] * v[2];
  res[4] += vel[5] * v[0] - vel[3] * v[2];
  res[5] += -vel[4] * v[0] + vel[3] * v[1];
}

// the force cross product vel x* f of a motion and a force vector
[[gnu::always_inline]] inline void cross_force(mjtNum res[6], const mjtNum vel[6], const mjtNum f[6]) noexcept {
  res[0] = -vel[2] * f[1] + vel[1] * f[2];
  res[1] = vel[2] * f[0] - vel[0] * f[2];
  res[2] = -vel[1] * f[0] + vel[0] * f[1];
  res[3] = -vel[2] * f[4] + vel[1] * f[5];
  res[4] = vel[2] * f[3] - vel[0] * f[5];
  res[5] = -vel[1] * f[3] + vel[0] * f[4];
  res[0] += -vel[5] * f[4] + vel[4] * f[5];
  res[1] += vel[5] * f[3] - vel[3] * f[5];
  res[2] += -vel[4] * f[3] + vel[3] * f[4];
}

// a 6-d vector times a body's inertia in its com-based form (10 numbers)
[[gnu::always_inline]] inline void mul_inert_vec(mjtNum res[6], const mjtNum i[10], const mjtNum v[6]) noexcept {
  res[0] = i[0] * v[0] + i[3] * v[1] + i[4] * v[2] - i[8] * v[4] + i[7] * v[5];
  res[1] = i[3] * v[0] + i[1] * v[1] + i[5] * v[2] + i[8] * v[3] - i[6] * v[5];
  res[2] = i[4] * v[0] + i[5] * v[1] + i[2] * v[2] - i[7] * v[3] + i[6] * v[4];
  res[3] = i[8] * v[1] - i[7] * v[2] + i[9] * v[3];
  res[4] = i[6] * v[2] - i[8] * v[0] + i[9] * v[4];
  res[5] = i[7] * v[0] - i[6] * v[1] + i[9] * v[5];
}

// the dot product of two 6-d vectors as MuJoCo's build sums it: two lanes of pairs, then the rest
[[gnu::always_inline]] inline mjtNum dot6(const mjtNum a[6], const mjtNum b[6]) noexcept {
  const mjtNum p0 = a[0] * b[0], p1 = a[1] * b[1], p2 = a[2] * b[2], p3 = a[3] * b[3];
  return ((p0 + p2) + (p1 + p3)) + (a[4] * b[4] + a[5] * b[5]);
}

// a chain's sparse joint-space matrix in MuJoCo's layout: dof i's row from its diagonal back to
// the root, i + 1 entries from madr(i)
constexpr int madr(int i) noexcept { return i * (i + 1) / 2; }
constexpr int kMassEntries = madr(kPandaJoints);

// the L'DL factorisation of the chain's M into LD (may be M), with 1/D, and 1/sqrt(D) when asked
// (mj_factorI); every loop unrolled in full (its bounds are the chain's constants), the operations
// and their order unchanged: 0.95 of the step's time
void factor_ld(const mjtNum* M, mjtNum* LD, mjtNum* diag_inv, mjtNum* diag_sqrt_inv) noexcept {
  if (LD != M)
#pragma GCC unroll 8
    for (int k = 0; k < kMassEntries; ++k) LD[k] = M[k];
#pragma GCC unroll 8
  for (int k = kPandaJoints - 1; k >= 0; --k) {
    const int kk = madr(k);
    if (LD[kk] < mjMINVAL) LD[kk] = mjMINVAL;
    int ki = kk + 1;
#pragma GCC unroll 8
    for (int i = k - 1; i >= 0; --i, ++ki) {
      const mjtNum tmp = LD[ki] / LD[kk];
#pragma GCC unroll 8
      for (int c = 0; c <= i; ++c) LD[madr(i) + c] += LD[ki + c] * -tmp;
      LD[ki] = tmp;
    }
  }
#pragma GCC unroll 8
  for (int i = 0; i < kPandaJoints; ++i) {
    const mjtNum di = LD[madr(i)];
    diag_inv[i] = 1.0 / di;
    if (diag_sqrt_inv != nullptr) diag_sqrt_inv[i] = 1.0 / std::sqrt(di);
  }
}

// x = inv(L'DL) y by the chain's factorisation (mj_solveLD for one vector; x may be y), unrolled as
// factor_ld is
void solve_ld(mjtNum* x, const mjtNum* y, const mjtNum* LD, const mjtNum* diag_inv) noexcept {
  if (x != y)
#pragma GCC unroll 8
    for (int i = 0; i < kPandaJoints; ++i) x[i] = y[i];
#pragma GCC unroll 8
  for (int i = kPandaJoints - 1; i >= 0; --i) {
    const mjtNum tmp = x[i];
    if (tmp == 0) continue;
    int a = madr(i) + 1;
#pragma GCC unroll 8
    for (int j = i - 1; j >= 0; --j) x[j] -= LD[a++] * tmp;
  }
#pragma GCC unroll 8
  for (int i = 0; i < kPandaJoints; ++i) x[i] *= diag_inv[i];
#pragma GCC unroll 8
  for (int i = 0; i < kPandaJoints; ++i) {
    int a = madr(i) + 1;
    mjtNum tmp = x[i];
#pragma GCC unroll 8
    for (int j = i - 1; j >= 0; --j) tmp -= LD[a++] * x[j];
    x[i] = tmp;
  }
}

// whether a body's applied wrench (mjData::xfrc_applied) is zero in all six components (mju_isZero)
[[gnu::always_inline]] inline bool no_wrench(const mjtNum* xfrc) noexcept {
  return xfrc[0] == 0 && xfrc[1] == 0 && xfrc[2] == 0 && xfrc[3] == 0 && xfrc[4] == 0 && xfrc[5] == 0;
}

// whether one of n numbers is NaN or beyond mjMAXVAL in size (mju_isBad's test, as mj_checkPos,
// mj_checkVel and mj_checkAcc apply it)
[[gnu::always_inline]] inline bool any_bad(const mjtNum* x, int n) noexcept {
  bool bad = false;
  for (int i = 0; i < n; ++i) bad |= x[i] != x[i] || x[i] > mjMAXVAL || x[i] < -mjMAXVAL;
  return bad;
}

// whether a joint limit is within its margin, tested as mj_instantiateLimit tests a hinge's two
// sides (the distance (range - q) * side against the margin; a NaN distance is not within)
bool limit_reached(const mjModel_* m, const mjData_* d) noexcept {
  if (m->opt.disableflags & mjDSBL_LIMIT) return false;
  for (int j = 0; j < m->njnt; ++j) {
    if (!m->jnt_limited[j]) continue;
    const mjtNum value = d->qpos[m->jnt_qposadr[j]];
    for (int side = -1; side <= 1; side += 2) {
      const mjtNum dist = (m->jnt_range[2 * j + (side + 1) / 2] - value) * side;
      if (dist < m->jnt_margin[j]) return true;
    }
  }
  return false;
}

// whether no dof has friction loss (mj_instantiateFriction adds a row for each dof that has)
bool no_friction_loss(const mjModel_* m) noexcept {
  for (int j = 0; j < m->nv; ++j)
    if (m->dof_frictionloss[j] != 0) return false;
  return true;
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
  // the shape the evaluation assumes: a chain of bodies, hinges in order, the site on the last body
  if (m->nbody != kBodies + 1) refuse(std::to_string(m->nbody) + " bodies, not " + std::to_string(kBodies + 1));
  if (m->njnt != kPandaJoints || m->nv != kPandaJoints || m->nq != kPandaJoints)
    refuse(std::to_string(m->njnt) + " joints, not " + std::to_string(kPandaJoints));
  if (site < 0 || site >= m->nsite || m->site_bodyid[site] != kBodies) refuse("the site is not on the last body");
  if (m->nmocap != 0 || m->ntendon != 0 || m->nu != 0) refuse("it has mocap bodies, tendons or actuators");
  if (m->ngeom > kMaxAttached || m->nsite > kMaxAttached)
    refuse(std::to_string(m->ngeom) + " geoms and " + std::to_string(m->nsite) + " sites, more than " +
           std::to_string(kMaxAttached) + " each");
  world_mass_ = m->body_mass[0];
  int joints = 0;
  for (int i = 1; i <= kBodies; ++i) {
    if (m->body_parentid[i] != i - 1 || m->body_rootid[i] != 1) refuse("body " + std::to_string(i) + " is off the chain");
    if (m->body_jntnum[i] > 1) refuse("body " + std::to_string(i) + " has more than one joint");
    Body& b = bodies_[static_cast<std::size_t>(i - 1)];
    b.pos = copy_of<3>(m->body_pos + 3 * i);
    b.quat = copy_of<4>(m->body_quat + 4 * i);
    b.ipos = copy_of<3>(m->body_ipos + 3 * i);
    b.iquat = copy_of<4>(m->body_iquat + 4 * i);
    b.inertia = copy_of<3>(m->body_inertia + 3 * i);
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
  // what step1() and step2() assume: no "simple" dofs in the mass matrix, damping on every dof
  // (integrated implicitly), no activations, Euler integration, force and torque sensors at sites
  if (m->nM != kMassEntries) refuse(std::to_string(m->nM) + " mass matrix entries, not " + std::to_string(kMassEntries));
  for (int j = 0; j < m->nv; ++j)
    if (m->dof_simplenum[j] != 0 || !(m->dof_damping[j] > 0) || m->dof_Madr[j] != madr(j))
      refuse("dof " + std::to_string(j) + " is a simple one, has no damping or is out of the chain's order");
  if (m->na != 0) refuse("it has activations");
  if (m->opt.integrator != mjINT_EULER) refuse("it does not integrate by Euler's method");
  for (int k = 0; k < m->nsensor; ++k)
    if ((m->sensor_type[k] != mjSENS_FORCE && m->sensor_type[k] != mjSENS_TORQUE) || m->sensor_objtype[k] != mjOBJ_SITE ||
        m->sensor_cutoff[k] != 0)
      refuse("sensor " + std::to_string(k) + " is not a force or torque sensor at a site without a cutoff");
  // what rides on the bodies: the geoms and the sites, each placed in its body's frame
  const auto attach = [](int body, const mjtNum* pos, const mjtNum* quat, mjtByte sameframe) {
    Attached a;
    a.body = body;
    a.pos = copy_of<3>(pos);
    a.quat = copy_of<4>(quat);
    a.sameframe = sameframe != 0;
    return a;
  };
  geoms_ = m->ngeom;
  for (int g = 0; g < m->ngeom; ++g)
    geom_[static_cast<std::size_t>(g)] = attach(m->geom_bodyid[g], m->geom_pos + 3 * g, m->geom_quat + 4 * g,
                                                m->geom_sameframe[g]);
  sites_ = m->nsite;
  for (int k = 0; k < m->nsite; ++k)
    site_[static_cast<std::size_t>(k)] = attach(m->site_bodyid[k], m->site_pos + 3 * k, m->site_quat + 4 * k,
                                                m->site_sameframe[k]);
  ik_site_ = site;
  // whether mj_sensorPos and mj_sensorVel have nothing to do: every sensor is read at the
  // acceleration stage (as force and torque sensors are)
  acc_sensors_only_ = true;
  for (int k = 0; k < m->nsensor; ++k)
    if (m->sensor_needstage[k] != mjSTAGE_ACC) acc_sensors_only_ = false;
}

template <std::size_t N>
void SerialChainKinematics::frames(const std::array<const PandaVector*, N>& q,
                                   const std::array<Frames*, N>& f) const noexcept {
  // N configurations side by side, body by body: each a chain of dependent operations that the
  // processor overlaps with the others' (the numbers are each configuration's alone)
  for (std::size_t n = 0; n < N; ++n) {
    // the world at the origin
    f[n]->xpos[0] = {0, 0, 0};
    f[n]->xquat[0] = {1, 0, 0, 0};
    f[n]->xmat[0] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  }
  // each hinge's rotation (independent of the chain, so computed first)
  std::array<std::array<Quat, kPandaJoints>, N> local;
  for (const Body& b : bodies_) {
    if (b.joint < 0) continue;
    const auto j = static_cast<std::size_t>(b.joint);
    for (std::size_t n = 0; n < N; ++n) {
      const double angle = (*q[n])[j] - b.qpos0;
      local[n][j] = {1, 0, 0, 0};
      if (angle != 0) {
        const double s = std::sin(angle * 0.5);
        local[n][j] = {std::cos(angle * 0.5), b.axis[0] * s, b.axis[1] * s, b.axis[2] * s};
      }
    }
  }
  // the bodies from the base outwards (mj_kinematics)
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const Body& b = bodies_[i - 1];
    for (std::size_t n = 0; n < N; ++n) {
      Frames& g = *f[n];
      // the fixed offset from the parent
      const Vec3 offset = rot_vec_mat(b.pos, g.xmat[i - 1]);
      Vec3 pos{g.xpos[i - 1][0] + offset[0], g.xpos[i - 1][1] + offset[1], g.xpos[i - 1][2] + offset[2]};
      Quat quat = mul_quat(g.xquat[i - 1], b.quat);
      // the hinge: its axis and anchor in the base, the rotation about it, the anchor kept in place
      if (b.joint >= 0) {
        const auto j = static_cast<std::size_t>(b.joint);
        const Vec3 axis = rot_vec_quat(b.axis, quat);
        Vec3 anchor = rot_vec_quat(b.anchor, quat);
        for (std::size_t a = 0; a < 3; ++a) anchor[a] += pos[a];
        quat = mul_quat(quat, local[n][j]);
        const Vec3 moved = rot_vec_quat(b.anchor, quat);
        for (std::size_t a = 0; a < 3; ++a) pos[a] += ((anchor[a] - pos[a]) - moved[a]);
        g.xaxis[j] = axis;
        g.xanchor[j] = anchor;
      }
      normalize(quat);
      g.xpos[i] = pos;
      g.xquat[i] = quat;
      g.xmat[i] = quat_to_mat(quat);
    }
  }
  for (std::size_t n = 0; n < N; ++n) {
    Frames& g = *f[n];
    // the centres of mass (mj_local2Global), the world's at the origin
    g.xipos[0] = {0, 0, 0};
    for (std::size_t i = 1; i <= kBodies; ++i) {
      const Body& b = bodies_[i - 1];
      g.xipos[i] = g.xpos[i];
      if (!b.sameframe) {
        const Vec3 r = rot_vec_mat(b.ipos, g.xmat[i]);
        for (std::size_t a = 0; a < 3; ++a) g.xipos[i][a] = r[a] + g.xpos[i][a];
      }
    }
    // the subtrees' centres of mass, summed from the tip inwards (mj_comPos)
    Vec3 moment{0, 0, 0};
    double mass = 0.0;
    for (std::size_t i = kBodies + 1; i-- > 0;) {
      const double m_i = i == 0 ? world_mass_ : bodies_[i - 1].mass;
      Vec3 subtree{0 + moment[0], 0 + moment[1], 0 + moment[2]};
      if (i == kBodies) subtree = {0, 0, 0};
      for (std::size_t a = 0; a < 3; ++a) subtree[a] += g.xipos[i][a] * m_i;
      mass = (i == kBodies ? 0.0 : 0 + mass) + m_i;
      moment = subtree;
      if (mass < mjMINVAL) {
        g.subtree_com[i] = g.xipos[i];
      } else {
        const double inverse = 1.0 / std::max(mjMINVAL, mass);
        for (std::size_t a = 0; a < 3; ++a) g.subtree_com[i][a] = subtree[a] * inverse;
      }
    }
  }
}

void SerialChainKinematics::place(const Attached& a, const Frames& f, Vec3& pos, Mat3& mat) noexcept {
  const auto b = static_cast<std::size_t>(a.body);
  if (a.sameframe) {
    pos = f.xpos[b];
    mat = f.xmat[b];
    return;
  }
  const Vec3 r = rot_vec_mat(a.pos, f.xmat[b]);
  for (std::size_t k = 0; k < 3; ++k) pos[k] = r[k] + f.xpos[b][k];
  mat = quat_to_mat(mul_quat(f.xquat[b], a.quat));
}

void SerialChainKinematics::evaluate(const PandaVector& q, SiteKinematics& out) const noexcept {
  // the frames, then the site's frame and Jacobian
  Frames f;
  frames<1>({&q}, {&f});
  site_jacobian(f, out);
}

void SerialChainKinematics::site_jacobian(const Frames& f, SiteKinematics& out) const noexcept {
  // the site's frame (mj_local2Global)
  place(site_[static_cast<std::size_t>(ik_site_)], f, out.position, out.rotation);
  // the Jacobian's columns from the motion dofs about the chain's centre of mass (mj_comPos, mj_jac)
  const Vec3& com = f.subtree_com[1];
  const Vec3 lever{out.position[0] - com[0], out.position[1] - com[1], out.position[2] - com[2]};
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const Vec3 to_com{com[0] - f.xanchor[j][0], com[1] - f.xanchor[j][1], com[2] - f.xanchor[j][2]};
    const Vec3 linear = cross(f.xaxis[j], to_com);
    const Vec3 turn = cross(f.xaxis[j], lever);
    for (std::size_t a = 0; a < 3; ++a) {
      out.jacr[j + kPandaJoints * a] = f.xaxis[j][a];
      out.jacp[j + kPandaJoints * a] = linear[a] + turn[a];
    }
  }
}

void SerialChainKinematics::forward(mjData_* d) const noexcept {
  // the frames at the state's joint positions
  PandaVector q;
  for (std::size_t j = 0; j < kPandaJoints; ++j) q[j] = d->qpos[j];
  Frames f;
  frames<1>({&q}, {&f});
  write(f, d);
}

void SerialChainKinematics::forward(mjData_* d, const PandaVector& q, SiteKinematics& out) const noexcept {
  // both configurations' frames side by side, then each one's outputs
  PandaVector qd;
  for (std::size_t j = 0; j < kPandaJoints; ++j) qd[j] = d->qpos[j];
  Frames fd, fq;
  frames<2>({&qd, &q}, {&fd, &fq});
  write(fd, d);
  site_jacobian(fq, out);
}

void SerialChainKinematics::write(const Frames& f, mjData_* d) const noexcept {
  // the bodies and hinges (mj_kinematics)
  const auto put = [](mjtNum* dst, const auto& src) {
    for (std::size_t k = 0; k < src.size(); ++k) dst[k] = src[k];
  };
  for (std::size_t i = 0; i <= kBodies; ++i) {
    put(d->xpos + 3 * i, f.xpos[i]);
    put(d->xquat + 4 * i, f.xquat[i]);
    put(d->xmat + 9 * i, f.xmat[i]);
    put(d->xipos + 3 * i, f.xipos[i]);
  }
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    put(d->xanchor + 3 * j, f.xanchor[j]);
    put(d->xaxis + 3 * j, f.xaxis[j]);
  }
  // the inertial frames' orientations, the world's the identity
  std::array<Mat3, kBodies + 1> ximat;
  ximat[0] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const Body& b = bodies_[i - 1];
    ximat[i] = b.sameframe ? f.xmat[i] : quat_to_mat(mul_quat(f.xquat[i], b.iquat));
    put(d->ximat + 9 * i, ximat[i]);
  }
  put(d->ximat, ximat[0]);
  // the geoms and the sites
  for (int g = 0; g < geoms_; ++g) {
    Vec3 pos;
    Mat3 mat;
    place(geom_[static_cast<std::size_t>(g)], f, pos, mat);
    put(d->geom_xpos + 3 * g, pos);
    put(d->geom_xmat + 9 * g, mat);
  }
  for (int k = 0; k < sites_; ++k) {
    Vec3 pos;
    Mat3 mat;
    place(site_[static_cast<std::size_t>(k)], f, pos, mat);
    put(d->site_xpos + 3 * k, pos);
    put(d->site_xmat + 9 * k, mat);
  }
  // the subtrees' centres of mass, the inertias about the chain's, the motion dofs (mj_comPos)
  for (std::size_t i = 0; i <= kBodies; ++i) put(d->subtree_com + 3 * i, f.subtree_com[i]);
  const Vec3& com = f.subtree_com[1];
  // (MuJoCo 2.2 leaves the world's inertia as it is: zero from mj_makeData)
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const Body& b = bodies_[i - 1];
    const Vec3 dif{f.xipos[i][0] - com[0], f.xipos[i][1] - com[1], f.xipos[i][2] - com[2]};
    const Mat3& mat = ximat[i];
    const double* in = b.inertia.data();
    // mat diag(inertia) mat' (each term mat(r,k) (mat(c,k) inertia(k))), less mass [dif]x[dif]x,
    // then mass dif and mass (mju_inertCom)
    const auto rot = [&](std::size_t r, std::size_t c) {
      return mat[3 * r] * (mat[3 * c] * in[0]) + mat[3 * r + 1] * (mat[3 * c + 1] * in[1]) +
             mat[3 * r + 2] * (mat[3 * c + 2] * in[2]);
    };
    mjtNum* res = d->cinert + 10 * i;
    res[0] = rot(0, 0);
    res[1] = rot(1, 1);
    res[2] = rot(2, 2);
    res[3] = rot(0, 1);
    res[4] = rot(0, 2);
    res[5] = rot(1, 2);
    const double mass = b.mass;
    res[0] += mass * (dif[1] * dif[1] + dif[2] * dif[2]);
    res[1] += mass * (dif[0] * dif[0] + dif[2] * dif[2]);
    res[2] += mass * (dif[0] * dif[0] + dif[1] * dif[1]);
    res[3] -= mass * dif[0] * dif[1];
    res[4] -= mass * dif[0] * dif[2];
    res[5] -= mass * dif[1] * dif[2];
    res[6] = mass * dif[0];
    res[7] = mass * dif[1];
    res[8] = mass * dif[2];
    res[9] = mass;
  }
  for (std::size_t j = 0; j < kPandaJoints; ++j) {
    const Vec3 to_com{com[0] - f.xanchor[j][0], com[1] - f.xanchor[j][1], com[2] - f.xanchor[j][2]};
    put(d->cdof + 6 * j, f.xaxis[j]);
    put(d->cdof + 6 * j + 3, cross(f.xaxis[j], to_com));
  }
}

void SerialChainKinematics::step1(const mjModel_* m, mjData_* d, const PandaVector* q,
                                  SiteKinematics* out) const noexcept {
  // MuJoCo 2.2's mj_step1 call by call, its kinematics and centres of mass by the chain; a call
  // is left out, or replaced by the few numbers it writes, only where this model and state give it
  // nothing else to do (checked below, call by call, against MuJoCo 2.2.2's code)
  // the checks: MuJoCo's own (a warning and a reset) when a position or velocity is bad
  if (any_bad(d->qpos, m->nq)) mj_checkPos(m, d);
  if (any_bad(d->qvel, m->nv)) mj_checkVel(m, d);
  // the position stage (mj_fwdPosition), another configuration's site alongside when asked
  if (q != nullptr && out != nullptr) forward(d, *q, *out);
  else
    forward(d);
  // cameras and lights, tendons: none on the chain (the constructor refuses tendons)
  if (m->ncam != 0 || m->nlight != 0) mj_camlight(m, d);
  if (m->ntendon != 0) mj_tendon(m, d);
  inertia(m, d);
  constraints(m, d);
  // actuators' transmission: none (refused by the constructor)
  if (m->nu != 0) mj_transmission(m, d);
  // the constraints' projection: nothing to project without constraints
  if (d->nefc != 0) mj_projectConstraint(m, d);
  // the position sensors (none: all are read at the acceleration stage, noise off) and energy
  const bool stage_sensors = !acc_sensors_only_ || (m->opt.enableflags & mjENBL_SENSORNOISE);
  if (stage_sensors) mj_sensorPos(m, d);
  if (m->opt.enableflags & mjENBL_ENERGY) {
    mj_energyPos(m, d);
  } else {
    d->energy[0] = 0;
    d->energy[1] = 0;
  }
  // the velocity stage, its sensors (none) and energy (only when enabled)
  velocity(m, d);
  if (stage_sensors) mj_sensorVel(m, d);
  if (m->opt.enableflags & mjENBL_ENERGY) mj_energyVel(m, d);
  // the control callback, as mj_step1 ends (none is installed by the project)
  if (mjcb_control != nullptr) mjcb_control(m, d);
}

void SerialChainKinematics::constraints(const mjModel_* m, mjData_* d) noexcept {
  // contacts (mj_collision): none found when contacts or constraints are disabled or there is no
  // room for them, MuJoCo's search otherwise
  if ((m->opt.disableflags & (mjDSBL_CONSTRAINT | mjDSBL_CONTACT)) || m->nconmax == 0 || m->nbody <= 1) {
    d->ncon = 0;
  } else {
    mj_collision(m, d);
  }
  // the constraints (mj_makeConstraint): MuJoCo's own when a contact, an equality, a friction
  // loss or a joint limit within its margin can make one
  if (d->ncon != 0 || m->neq != 0 || !no_friction_loss(m) || limit_reached(m, d)) {
    mj_makeConstraint(m, d);
    return;
  }
  // none: the counts cleared, the high-water marks as mj_makeConstraint keeps them
  d->ne = 0;
  d->nf = 0;
  d->nefc = 0;
  if (!(m->opt.disableflags & mjDSBL_CONSTRAINT) && m->njmax != 0) d->maxuse_con = std::max(d->maxuse_con, d->ncon);
}

void SerialChainKinematics::velocity(const mjModel_* m, mjData_* d) const noexcept {
  // the bodies' spatial velocities and the motion dofs' rates, from the base outwards (mj_comVel)
  std::fill(d->cvel, d->cvel + 6, 0.0);
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const Body& b = bodies_[i - 1];
    mjtNum* cvel = d->cvel + 6 * i;
    const mjtNum* parent = d->cvel + 6 * (i - 1);
    for (std::size_t k = 0; k < 6; ++k) cvel[k] = parent[k];
    if (b.joint < 0) continue;
    const auto j = static_cast<std::size_t>(b.joint);
    const mjtNum* cdof = d->cdof + 6 * j;
    cross_motion(d->cdof_dot + 6 * j, cvel, cdof);
    for (std::size_t k = 0; k < 6; ++k) cvel[k] += cdof[k] * d->qvel[j];
  }
  // the passive forces (mj_passive): the hinges' springs and the dofs' dampers by the chain, in
  // MuJoCo's operations; MuJoCo's own with tendons, a fluid or a passive-force callback
  if (m->ntendon == 0 && !(m->opt.viscosity > 0) && !(m->opt.density > 0) && mjcb_passive == nullptr) {
    for (int i = 0; i < m->nv; ++i) d->qfrc_passive[i] = 0;
    if (!(m->opt.disableflags & mjDSBL_PASSIVE)) {
      for (const Body& b : bodies_)
        if (b.joint >= 0)
          d->qfrc_passive[b.joint] -= m->jnt_stiffness[b.joint] * (d->qpos[b.joint] - m->qpos_spring[b.joint]);
      for (int i = 0; i < m->nv; ++i) d->qfrc_passive[i] -= d->qvel[i] * m->dof_damping[i];
    }
  } else {
    mj_passive(m, d);
  }
  // the constraints' reference accelerations (none without constraints)
  if (d->nefc != 0) mj_referenceConstraint(m, d);
  // the bias forces by the recursive Newton-Euler without accelerations (mj_rne with flg_acc 0):
  // the bodies' accelerations against gravity outwards, their forces inwards, then on the dofs
  std::array<std::array<mjtNum, 6>, kBodies + 1> cacc;
  std::array<std::array<mjtNum, 6>, kBodies + 1> cfrc;
  cacc[0] = {0, 0, 0, 0, 0, 0};
  if (!(m->opt.disableflags & mjDSBL_GRAVITY))
    for (std::size_t k = 0; k < 3; ++k) cacc[0][3 + k] = m->opt.gravity[k] * -1;
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const Body& b = bodies_[i - 1];
    std::array<mjtNum, 6> tmp{0, 0, 0, 0, 0, 0};
    if (b.joint >= 0) {
      const auto j = static_cast<std::size_t>(b.joint);
      for (std::size_t k = 0; k < 6; ++k) tmp[k] = d->cdof_dot[6 * j + k] * d->qvel[j];
    }
    for (std::size_t k = 0; k < 6; ++k) cacc[i][k] = cacc[i - 1][k] + tmp[k];
    const mjtNum* inertia = d->cinert + 10 * i;
    const mjtNum* cvel = d->cvel + 6 * i;
    mul_inert_vec(cfrc[i].data(), inertia, cacc[i].data());
    mjtNum momentum[6], gyro[6];
    mul_inert_vec(momentum, inertia, cvel);
    cross_force(gyro, cvel, momentum);
    for (std::size_t k = 0; k < 6; ++k) cfrc[i][k] += gyro[k];
  }
  for (std::size_t i = kBodies; i > 1; --i)
    for (std::size_t k = 0; k < 6; ++k) cfrc[i - 1][k] += cfrc[i][k];
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const int j = bodies_[i - 1].joint;
    if (j >= 0) d->qfrc_bias[j] = dot6(d->cdof + 6 * j, cfrc[i].data());
  }
}

void SerialChainKinematics::sensors(const mjModel_* m, mjData_* d) const noexcept {
  // contacts or equality constraints would load the bodies too: MuJoCo's own then
  if (d->ncon != 0 || d->ne != 0) {
    mj_sensorAcc(m, d);
    return;
  }
  // the external forces: each body's applied force and torque about the chain's centre of mass,
  // torque first (mj_rnePostConstraint)
  const mjtNum* com = d->subtree_com + 3;
  std::fill(d->cfrc_ext, d->cfrc_ext + 6 * (kBodies + 1), 0.0);
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const mjtNum* xfrc = d->xfrc_applied + 6 * i;
    if (no_wrench(xfrc)) continue;
    const Vec3 force{xfrc[0], xfrc[1], xfrc[2]};
    const Vec3 dif{com[0] - d->xipos[3 * i], com[1] - d->xipos[3 * i + 1], com[2] - d->xipos[3 * i + 2]};
    const Vec3 moment = cross(dif, force);
    mjtNum* ext = d->cfrc_ext + 6 * i;
    for (std::size_t k = 0; k < 3; ++k) {
      ext[k] += xfrc[3 + k] - moment[k];
      ext[3 + k] += force[k];
    }
  }
  // the bodies' accelerations outwards and their interaction forces with their parents inwards
  std::fill(d->cacc, d->cacc + 6, 0.0);
  if (!(m->opt.disableflags & mjDSBL_GRAVITY))
    for (std::size_t k = 0; k < 3; ++k) d->cacc[3 + k] = m->opt.gravity[k] * -1;
  std::fill(d->cfrc_int, d->cfrc_int + 6, 0.0);
  for (std::size_t i = 1; i <= kBodies; ++i) {
    const int j = bodies_[i - 1].joint;
    mjtNum* cacc = d->cacc + 6 * i;
    const mjtNum* parent = d->cacc + 6 * (i - 1);
    std::array<mjtNum, 6> bias{0, 0, 0, 0, 0, 0}, driven{0, 0, 0, 0, 0, 0};
    if (j >= 0) {
      for (std::size_t k = 0; k < 6; ++k) bias[k] = d->cdof_dot[6 * j + k] * d->qvel[j];
      for (std::size_t k = 0; k < 6; ++k) driven[k] = d->cdof[6 * j + k] * d->qacc[j];
    }
    for (std::size_t k = 0; k < 6; ++k) cacc[k] = parent[k] + bias[k];
    for (std::size_t k = 0; k < 6; ++k) cacc[k] += driven[k];
    const mjtNum* inertia = d->cinert + 10 * i;
    const mjtNum* cvel = d->cvel + 6 * i;
    mjtNum body[6], momentum[6], gyro[6];
    mul_inert_vec(body, inertia, cacc);
    mul_inert_vec(momentum, inertia, cvel);
    cross_force(gyro, cvel, momentum);
    for (std::size_t k = 0; k < 6; ++k) body[k] += gyro[k];
    for (std::size_t k = 0; k < 6; ++k) d->cfrc_int[6 * i + k] = body[k] - d->cfrc_ext[6 * i + k];
  }
  for (std::size_t i = kBodies; i > 0; --i)
    for (std::size_t k = 0; k < 6; ++k) d->cfrc_int[6 * (i - 1) + k] += d->cfrc_int[6 * i + k];
  // the force and torque sensors: the interaction force at the site, in the site's frame
  for (int s = 0; s < m->nsensor; ++s) {
    const int site = m->sensor_objid[s];
    const auto body = static_cast<std::size_t>(m->site_bodyid[site]);
    const mjtNum* f = d->cfrc_int + 6 * body;
    const mjtNum* pos = d->site_xpos + 3 * site;
    const mjtNum* rot = d->site_xmat + 9 * site;
    const Vec3 dif{pos[0] - com[0], pos[1] - com[1], pos[2] - com[2]};
    const Vec3 fvec{f[3], f[4], f[5]};
    const Vec3 moment = cross(dif, fvec);
    const bool force = m->sensor_type[s] == mjSENS_FORCE;
    const Vec3 v = force ? fvec : Vec3{f[0] - moment[0], f[1] - moment[1], f[2] - moment[2]};
    mjtNum* out = d->sensordata + m->sensor_adr[s];
    for (std::size_t k = 0; k < 3; ++k) out[k] = rot[k] * v[0] + rot[3 + k] * v[1] + rot[6 + k] * v[2];
  }
}

void SerialChainKinematics::step2(const mjModel_* m, mjData_* d) const noexcept {
  // MuJoCo 2.2's mj_step2 call by call, the force and torque sensors by the chain
  // the actuation (mj_fwdActuation): without actuators, no actuator force on the dofs
  if (m->nu != 0) {
    mj_fwdActuation(m, d);
  } else {
    for (int i = 0; i < m->nv; ++i) d->qfrc_actuator[i] = 0;
  }
  acceleration(m, d);
  // the constraint forces (mj_fwdConstraint): without constraints, none, and the acceleration and
  // its warm start the smooth one
  if (d->nefc != 0) {
    mj_fwdConstraint(m, d);
  } else {
    for (int i = 0; i < m->nv; ++i) {
      d->qacc[i] = d->qacc_smooth[i];
      d->qacc_warmstart[i] = d->qacc_smooth[i];
      d->qfrc_constraint[i] = 0;
    }
    d->solver_iter = 0;
  }
  if (!(m->opt.disableflags & mjDSBL_SENSOR)) sensors(m, d);
  // the check: MuJoCo's own (a warning, a reset and mj_forward) when an acceleration is bad
  if (any_bad(d->qacc, m->nv)) mj_checkAcc(m, d);
  // the accelerations kept for the solver's warm start, then the semi-implicit Euler step
  for (int k = 0; k < m->nv; ++k) d->qacc_warmstart[k] = d->qacc[k];
  euler(m, d);
}

void SerialChainKinematics::inertia(const mjModel_* m, mjData_* d) const noexcept {
  // the composite inertias, from the tip inwards, then the joint-space inertia over each dof's
  // ancestors (mj_crb), then its factorisation (mj_factorM); the loops unrolled as factor_ld's
  // (0.98 of the step's time; the velocity's loops unrolled measured slower, the sensors' no faster)
#pragma GCC unroll 8
  for (int k = 0; k < 10 * (kBodies + 1); ++k) d->crb[k] = d->cinert[k];
#pragma GCC unroll 8
  for (int i = kBodies; i > 1; --i)
#pragma GCC unroll 8
    for (int k = 0; k < 10; ++k) d->crb[10 * (i - 1) + k] += d->crb[10 * i + k];
#pragma GCC unroll 8
  for (int i = 0; i < kPandaJoints; ++i) {
    int adr = madr(i);
    d->qM[adr] = m->dof_armature[i];
#pragma GCC unroll 8
    for (int j = 1; j <= i; ++j) d->qM[adr + j] = 0;
    mjtNum buf[6];
    mul_inert_vec(buf, d->crb + 10 * m->dof_bodyid[i], d->cdof + 6 * i);
#pragma GCC unroll 8
    for (int j = i; j >= 0; --j) d->qM[adr++] += dot6(d->cdof + 6 * j, buf);
  }
  factor_ld(d->qM, d->qLD, d->qLDiagInv, d->qLDiagSqrtInv);
}

void SerialChainKinematics::acceleration(const mjModel_* m, mjData_* d) const noexcept {
  // the forces but the constraints' (bias forces are subtracted), the bodies' applied wrenches
  // through their Jacobians at their centres of mass, then the unconstrained acceleration
  // (mj_fwdAcceleration, mj_xfrcAccumulate, mj_applyFT)
  const int nv = m->nv;
  for (int i = 0; i < nv; ++i) d->qfrc_smooth[i] = d->qfrc_passive[i] - d->qfrc_bias[i];
  for (int i = 0; i < nv; ++i) d->qfrc_smooth[i] += d->qfrc_applied[i];
  for (int i = 0; i < nv; ++i) d->qfrc_smooth[i] += d->qfrc_actuator[i];
  const mjtNum* com = d->subtree_com + 3;
  for (std::size_t b = 1; b <= kBodies; ++b) {
    const mjtNum* xfrc = d->xfrc_applied + 6 * b;
    if (no_wrench(xfrc)) continue;
    // the Jacobian at the centre of mass: the dofs of the body and its ancestors (mj_jac)
    std::array<std::array<mjtNum, kPandaJoints>, 3> jacp{}, jacr{};
    const Vec3 lever{d->xipos[3 * b] - com[0], d->xipos[3 * b + 1] - com[1], d->xipos[3 * b + 2] - com[2]};
    for (std::size_t i = b; i >= 1; --i) {
      const int j = bodies_[i - 1].joint;
      if (j < 0) continue;
      const mjtNum* cdof = d->cdof + 6 * j;
      const Vec3 axis{cdof[0], cdof[1], cdof[2]};
      const Vec3 turn = cross(axis, lever);
      for (std::size_t a = 0; a < 3; ++a) {
        jacr[a][static_cast<std::size_t>(j)] = cdof[a];
        jacp[a][static_cast<std::size_t>(j)] = cdof[3 + a] + turn[a];
      }
    }
    // the force through jacp, then the torque through jacr (mju_mulMatTVec, zero rows skipped)
    for (const auto& [jac, w] : {std::pair{&jacp, xfrc}, std::pair{&jacr, xfrc + 3}}) {
      std::array<mjtNum, kPandaJoints> q{};
      for (std::size_t a = 0; a < 3; ++a)
        if (w[a] != 0)
          for (std::size_t j = 0; j < kPandaJoints; ++j) q[j] += (*jac)[a][j] * w[a];
      for (std::size_t j = 0; j < kPandaJoints; ++j) d->qfrc_smooth[j] += q[j];
    }
  }
  solve_ld(d->qacc_smooth, d->qfrc_smooth, d->qLD, d->qLDiagInv);
}

void SerialChainKinematics::euler(const mjModel_* m, mjData_* d) const noexcept {
  // the joint damping implicit, (M + h B) qacc = the smooth and constraint forces; then the
  // velocities, the positions with the new velocities and the time (mj_Euler, mj_advance)
  const int nv = m->nv;
  const mjtNum h = m->opt.timestep;
  for (int k = 0; k < kMassEntries; ++k) d->qH[k] = d->qM[k];
  for (int i = 0; i < nv; ++i) d->qH[madr(i)] += h * m->dof_damping[i];
  factor_ld(d->qH, d->qH, d->qHDiagInv, nullptr);
  std::array<mjtNum, kPandaJoints> qfrc{}, qacc{};
  for (int i = 0; i < nv; ++i) qfrc[static_cast<std::size_t>(i)] = d->qfrc_smooth[i] + d->qfrc_constraint[i];
  solve_ld(qacc.data(), qfrc.data(), d->qH, d->qHDiagInv);
  for (int i = 0; i < nv; ++i) d->qvel[i] += qacc[static_cast<std::size_t>(i)] * h;
  for (int i = 0; i < nv; ++i) d->qpos[i] += d->qvel[i] * h;
  d->time += h;
}

}  // namespace grindforce::sim
