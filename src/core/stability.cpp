#include "grindforce/core/stability.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "grindforce/core/second_order_lag.hpp"
#include "grindforce/core/validation.hpp"

namespace grindforce {
namespace {

constexpr int kMax = LoopPlant::kMaxStates;
using Row = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMax>;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// the loop's state, numbered: each entry is the index of a state variable, or -1 when absent
struct Layout {
  int x{-1}, vr{-1}, up{-1}, xp{-1}, xpp{-1}, yf{-1};
  int dx{-1}, v{-1}, gamma{-1}, integral{-1}, e1{-1}, ed1{-1};
  int cmd0{-1}, sdl0{-1};  // first of the command and sensor delay lines
  int n{0};
  int add() { return n++; }
};

// the discrete loop matrix A with s(k+1) = A s(k), built by propagating each quantity of one
// sample as a linear form (a row) over the state at its start, in the simulator's order
int build_loop(const ImpedanceParams& p, const LoopPlant& m, Matrix& a) {
  // the gains the law runs on; its feed-forward acts on f_r, outside the loop, and drops out
  const LawTraits& law = law_traits(p.law);
  const LawGains g = law_gains(p);
  const double kp = g.kp, kd = g.kd, ki = g.ki, sigma = g.sigma;
  const double ts = p.ts;
  const int nr = m.robot_delay_samples, ns = m.sensor_delay_samples;

  // number the states
  Layout s;
  s.x = s.add();
  if (m.robot_second_order) s.vr = s.add();
  const double kick = m.robot_second_order ? second_order_lag_kick(m.robot_natural_frequency_hz, m.robot_damping_ratio,
                                                                   m.robot_velocity_feedforward)
                                           : 0.0;
  if (kick != 0.0) s.up = s.add();
  if (m.damping > 0.0 || m.tool_mass > 0.0) s.xp = s.add();
  if (m.tool_mass > 0.0) s.xpp = s.add();
  if (m.sensor_cutoff_hz > 0.0) s.yf = s.add();
  s.dx = s.add();
  s.v = s.add();
  if (law.adaptive) {
    s.gamma = s.add();
    s.e1 = s.add();
  }
  if (law.pid) {
    s.integral = s.add();
    s.ed1 = s.add();
  }
  if (nr > 0) s.cmd0 = s.n, s.n += nr;
  if (ns > 0) s.sdl0 = s.n, s.n += ns;
  if (s.n > kMax) return -1;
  const int n = s.n;

  auto unit = [n](int i) {
    Row r = Row::Zero(n);
    if (i >= 0) r(i) = 1.0;
    return r;
  };
  const Row zero = Row::Zero(n);
  // 1. contact force from the position (and the penetration rate), and the tool's inertia the sensor carries
  Row fe = m.stiffness * unit(s.x);
  if (m.damping > 0.0) fe += m.damping / ts * (unit(s.x) - unit(s.xp));
  if (s.xpp >= 0) fe += m.tool_mass / (ts * ts) * (unit(s.x) - 2.0 * unit(s.xp) + unit(s.xpp));
  // 2. the sensor: low-pass, then delay
  Row yf = fe;
  if (s.yf >= 0) {
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * m.sensor_cutoff_hz * ts);
    yf = unit(s.yf) + alpha * (fe - unit(s.yf));
  }
  const Row fm = ns > 0 ? unit(s.sdl0 + ns - 1) : yf;
  // 3. the control law (deviations: the desired force is a constant and drops out)
  const Row eps = -fm;
  const Row e1 = s.e1 >= 0 ? unit(s.e1) : zero;
  const Row eps_rate = s.ed1 >= 0 ? Row((eps - e1) / ts) : zero;
  Row gamma = zero, integral = zero;
  if (s.gamma >= 0) {
    const Row pid_prev = kp * e1 + kd * (s.ed1 >= 0 ? unit(s.ed1) : zero) +
                         ki * (s.integral >= 0 ? unit(s.integral) : zero);
    gamma = unit(s.gamma) - sigma / p.b * pid_prev;
  }
  if (s.integral >= 0) integral = unit(s.integral) + ts * eps;
  // the literal lambda form linearised at rest contributes nothing; the product form adds b Gamma
  const Row adapt = p.adaptation == DampingAdaptation::product ? Row(p.b * gamma) : zero;
  const Row accel = (kp * eps + kd * eps_rate - p.b * unit(s.v) - adapt - p.k * unit(s.dx)) / p.m;
  const Row v = unit(s.v) + ts * accel;
  const Row dx = unit(s.dx) + ts * v;
  // 4. the robot, driven by the command delayed nr samples
  const Row u = nr > 0 ? unit(s.cmd0 + nr - 1) : dx;
  Row x = u, vr = zero;
  if (s.vr >= 0) {
    // the velocity feed-forward's kick by the command's step, then the held command's exact step
    const Row v_kicked = s.up >= 0 ? Row(unit(s.vr) + kick * (u - unit(s.up))) : unit(s.vr);
    const SecondOrderLagStep lag = discretize_second_order_lag(m.robot_natural_frequency_hz, m.robot_damping_ratio, ts);
    x = lag.phi[0][0] * unit(s.x) + lag.phi[0][1] * v_kicked + lag.gamma[0] * u;
    vr = lag.phi[1][0] * unit(s.x) + lag.phi[1][1] * v_kicked + lag.gamma[1] * u;
  }

  // the next state, row by row
  a.setZero(n, n);
  a.row(s.x) = x;
  if (s.vr >= 0) a.row(s.vr) = vr;
  if (s.up >= 0) a.row(s.up) = u;
  if (s.xp >= 0) a.row(s.xp) = unit(s.x);
  if (s.xpp >= 0) a.row(s.xpp) = unit(s.xp);
  if (s.yf >= 0) a.row(s.yf) = yf;
  a.row(s.dx) = dx;
  a.row(s.v) = v;
  if (s.gamma >= 0) a.row(s.gamma) = gamma;
  if (s.e1 >= 0) a.row(s.e1) = eps;
  if (s.integral >= 0) a.row(s.integral) = integral;
  if (s.ed1 >= 0) a.row(s.ed1) = eps_rate;
  for (int i = 0; i < nr; ++i) a.row(s.cmd0 + i) = i == 0 ? dx : unit(s.cmd0 + i - 1);
  for (int i = 0; i < ns; ++i) a.row(s.sdl0 + i) = i == 0 ? yf : unit(s.sdl0 + i - 1);
  return n;
}

// removes every state that feeds no other state (its column is zero off the diagonal); its
// eigenvalue is its own diagonal entry and says nothing about the loop
int drop_non_feeding(Matrix& a, int n) {
  bool changed = true;
  while (changed && n > 0) {
    changed = false;
    for (int j = 0; j < n; ++j) {
      double off = 0.0;
      for (int i = 0; i < n; ++i)
        if (i != j) off += std::abs(a(i, j));
      if (off != 0.0) continue;
      // move the last state into j's place and shrink
      const int last = n - 1;
      if (j != last) {
        a.row(j).head(n) = a.row(last).head(n);
        a.col(j).head(n) = a.col(last).head(n);
        a(j, j) = a(last, last);
      }
      a.conservativeResize(last, last);
      n = last;
      changed = true;
      break;
    }
  }
  return n;
}

// balances the matrix in place by a diagonal similarity of powers of two (Parlett and Reinsch, as
// LAPACK's dgebal without permutations): its eigenvalues are unchanged and exactly so, but rows and
// columns of like norm let the eigen-solver find them accurately when the entries span many decades
// (stiff contact: k_e ts / m against 1); false when an entry is not finite
bool balance(Matrix& a, int n) {
  if (!a.topLeftCorner(n, n).allFinite()) return false;
  constexpr double radix = 2.0, radix2 = radix * radix;
  for (int sweep = 0, changed = 1; changed != 0 && sweep < 100; ++sweep) {
    changed = 0;
    for (int i = 0; i < n; ++i) {
      // the off-diagonal norms of row i and column i
      double c = 0.0, r = 0.0;
      for (int j = 0; j < n; ++j)
        if (j != i) c += std::abs(a(j, i)), r += std::abs(a(i, j));
      if (c == 0.0 || r == 0.0) continue;
      // the power of two that brings them closest
      const double s = c + r;
      double f = 1.0;
      for (double g = r / radix; c < g; c *= radix2) f *= radix;
      for (double g = r * radix; c > g; c /= radix2) f /= radix;
      if ((c + r) / f >= 0.95 * s) continue;
      a.row(i).head(n) /= f;
      a.col(i).head(n) *= f;
      changed = 1;
    }
  }
  return true;
}

// the Routh array's first column for a_n s^n + ... + a_0 (a[0] = a_n); degree <= 4
void routh(const double* coef, int degree, double* first) {
  double row[2][3] = {};
  for (int i = 0; i <= degree; ++i) row[i % 2][i / 2] = coef[i];
  first[0] = row[0][0];
  if (degree >= 1) first[1] = row[1][0];
  for (int r = 2; r <= degree; ++r) {
    // next row from the two above it
    double next[3] = {};
    const double pivot = row[1][0];
    for (int c = 0; c < 2; ++c)
      next[c] = pivot != 0.0 ? (pivot * row[0][c + 1] - row[0][0] * row[1][c + 1]) / pivot : kNaN;
    for (int c = 0; c < 3; ++c) {
      row[0][c] = row[1][c];
      row[1][c] = next[c];
    }
    first[r] = row[1][0];
  }
}

}  // namespace

void LoopPlant::validate() const {
  namespace v = validation;
  // each field that applies, named by its scenario key
  for (const auto& f : kLoopPlantParameters) {
    if (f.applies != nullptr && !f.applies(*this)) continue;
    const ranges::Allowed& a = f.spec.allowed;
    v::require_allowed(f.spec.key, f.value(*this), a, a.lo, a.hi, f.spec.unit);
  }
  // both delays together within the analysis's size
  v::require_closed_interval("plant.robot.delay_samples + sensor.delay_samples",
                             robot_delay_samples + sensor_delay_samples, 0.0, kMaxStates - 12.0);
}

StabilityVerdict analyze_stability(const ImpedanceParams& params, const LoopPlant& loop) noexcept {
  StabilityVerdict out;
  Matrix a;
  int n = build_loop(params, loop, a);
  if (n < 0) {
    out.spectral_radius = kNaN;
    return out;
  }
  n = drop_non_feeding(a, n);
  out.states = n;
  if (n == 0) {
    out.stable = true;
    return out;
  }
  // eigenvalues only, of the balanced matrix
  if (!balance(a, n)) {
    out.spectral_radius = kNaN;
    return out;
  }
  Eigen::EigenSolver<Matrix> solver;
  solver.compute(a.topLeftCorner(n, n), false);
  if (solver.info() != Eigen::Success) {
    out.spectral_radius = kNaN;
    return out;
  }
  const auto& z = solver.eigenvalues();
  // the slowest mode, and the least damped oscillatory one
  const auto equivalent = [&](std::complex<double> zi, double& zeta, double& freq_hz) {
    const std::complex<double> si = std::log(zi) / params.ts;
    freq_hz = std::abs(si) / (2.0 * std::numbers::pi);
    zeta = std::abs(si) > 0.0 ? -si.real() / std::abs(si) : 1.0;
  };
  double radius = 0.0;
  std::complex<double> dominant{};
  out.least_damping_ratio = out.least_damped_frequency_hz = kNaN;
  for (int i = 0; i < n; ++i) {
    out.poles[static_cast<std::size_t>(i)] = z(i);
    const double r = std::abs(z(i));
    if (r > radius) radius = r, dominant = z(i);
    // a complex pair, or a negative real pole (which rings at half the sample rate)
    if (z(i).imag() > 0.0 || (z(i).imag() == 0.0 && z(i).real() < 0.0)) {
      double zeta = 0.0, freq = 0.0;
      equivalent(z(i), zeta, freq);
      if (!(zeta >= out.least_damping_ratio)) out.least_damping_ratio = zeta, out.least_damped_frequency_hz = freq;
    }
  }
  out.spectral_radius = radius;
  out.stable = radius < 1.0;
  out.dominant_pole = {dominant.real(), std::abs(dominant.imag())};
  out.slowest_time_constant_s = radius < 1.0 ? -params.ts / std::log(radius) : std::numeric_limits<double>::infinity();
  if (radius > 0.0) equivalent(out.dominant_pole, out.dominant_damping_ratio, out.dominant_frequency_hz);
  return out;
}

RouthVerdict paper_routh_verdict(const ImpedanceParams& p, double ke) noexcept {
  RouthVerdict out;
  const double ts = p.ts;
  double c[5] = {};
  int degree = 0;
  if (!law_traits(p.law).adaptive) {
    // m s^2 + b s + (k + k_e) (the admittance's feed-forward is outside the loop)
    c[0] = p.m, c[1] = p.b, c[2] = p.k + ke;
    degree = 2;
  } else {
    const LawGains g = law_gains(p);
    const double kp = g.kp, kd = g.kd, ki = g.ki;
    c[0] = ts * p.m;
    c[1] = ts * (p.b + kd * ke);
    c[2] = ts * (p.k + kp * ke) + p.sigma * kd * ke;
    c[3] = p.sigma * kp * ke;
    c[4] = p.sigma * ki * ke;
    degree = 4;
    // without integral gain the constant term vanishes; its root s = 0 comes from multiplying the
    // characteristic equation by s^2, not from the loop: divide it out
    if (c[4] == 0.0) degree = 3;
  }
  out.degree = degree;
  for (int i = 0; i <= degree; ++i) out.coefficients[i] = c[i];
  routh(c, degree, out.first_column);
  bool stable = true;
  for (int i = 0; i <= degree; ++i) stable = stable && c[i] > 0.0 && out.first_column[i] > 0.0;
  out.stable = stable;
  return out;
}

std::optional<StiffnessInterval> stiffness_margin(const ImpedanceParams& params, const LoopPlant& loop, double lo,
                                                  double hi, int grid) {
  validation::require_in("stiffness range low end", lo, ranges::kStiffness);
  validation::require_in("stiffness range high end", hi, ranges::kStiffness);
  validation::require_greater("stiffness range high end", hi, lo);
  grid = std::max(grid, 2);
  LoopPlant m = loop;
  auto stable_at = [&](double ke) {
    m.stiffness = ke;
    return analyze_stability(params, m).stable;
  };
  // the bisected boundary between a stable and an unstable stiffness
  auto boundary = [&](double in, double out) {
    for (int i = 0; i < 60 && std::abs(out - in) > 1e-6 * in; ++i) {
      const double mid = std::sqrt(in * out);
      (stable_at(mid) ? in : out) = mid;
    }
    return in;
  };
  // scan the grid for stable runs
  std::optional<StiffnessInterval> best;
  bool best_has_nominal = false;
  const double ratio = std::pow(hi / lo, 1.0 / (grid - 1));
  int start = -1;
  for (int i = 0; i <= grid; ++i) {
    const double ke = i < grid ? lo * std::pow(ratio, i) : 0.0;
    const bool ok = i < grid && stable_at(std::min(ke, hi));
    if (ok && start < 0) start = i;
    if (!ok && start >= 0) {
      // refine the run's ends, unless they are the interval's own ends
      const double first = lo * std::pow(ratio, start), last = std::min(hi, lo * std::pow(ratio, i - 1));
      StiffnessInterval run{start == 0 ? lo : boundary(first, first / ratio),
                            i == grid ? hi : boundary(last, last * ratio)};
      const bool has_nominal = loop.stiffness >= run.lo && loop.stiffness <= run.hi;
      if (!best || (has_nominal && !best_has_nominal) ||
          (has_nominal == best_has_nominal && run.hi / run.lo > best->hi / best->lo)) {
        best = run;
        best_has_nominal = has_nominal;
      }
      start = -1;
    }
  }
  return best;
}

std::optional<double> largest_stable_sigma(const ImpedanceParams& params, const LoopPlant& loop) {
  if (!law_traits(params.law).adaptive) return std::nullopt;
  ImpedanceParams p = params;
  auto stable_at = [&](double sigma) {
    p.sigma = sigma;
    return analyze_stability(p, loop).stable;
  };
  if (stable_at(params.sigma)) return params.sigma;
  // shrink by decades to a stable sigma, then bisect the boundary
  double bad = params.sigma, good = params.sigma;
  for (int i = 0; i < 12; ++i) {
    good /= 10.0;
    if (stable_at(good)) break;
    bad = good;
    if (i == 11) return std::nullopt;
  }
  while ((bad - good) > 1e-6 * good) {
    const double mid = 0.5 * (good + bad);
    (stable_at(mid) ? good : bad) = mid;
  }
  return good;
}

std::optional<double> smallest_stable_damping(const ImpedanceParams& params, const LoopPlant& loop) {
  ImpedanceParams p = params;
  auto stable_at = [&](double b) {
    p.b = b;
    return analyze_stability(p, loop).stable;
  };
  if (stable_at(params.b)) return params.b;
  // the explicit integration itself diverges once ts*b/m > 2, so the search stays below that
  const double ceiling = std::min(1000.0 * params.b, 2.0 * params.m / params.ts);
  double bad = params.b, good = params.b;
  while (true) {
    good = std::min(2.0 * good, ceiling);
    if (stable_at(good)) break;
    if (good >= ceiling) return std::nullopt;
    bad = good;
  }
  while ((good - bad) > 1e-6 * good) {
    const double mid = 0.5 * (good + bad);
    (stable_at(mid) ? good : bad) = mid;
  }
  return good;
}

}  // namespace grindforce
