#include "grindforce/identify/fit.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <unsupported/Eigen/NonLinearOptimization>

#include "grindforce/core/second_order_lag.hpp"
#include "grindforce/identify/cell_plant.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/one_d_plant.hpp"
#include "grindforce/sim/position_loop.hpp"

namespace grindforce::identify {
namespace {

// the two-sided 95 % quantile of the normal distribution, and chi^2_1's 95 % quantile
constexpr double kZ95 = 1.959963984540054;
constexpr double kChi2_95 = 3.841458820694124;
// the smallest interval half-width relative to its value: the fit's numerical resolution [-]
constexpr double kResolution = 1e-7;
// the contact fit's parameters, and their scales: alpha [-], k_e [N/m], c_e [N*s/m], x_s [m], bias [N], m_t [kg]
constexpr int kContactParameters = 6;
constexpr double kScale[kContactParameters] = {1.0, 1000.0, 10.0, 1e-3, 1.0, 1.0};

// an estimate with the interval value +- 1.96 sd, at least the numerical resolution wide (of the value,
// or of `scale` for a value whose truth may be 0)
Estimate estimate(double value, double sd, double scale = 0.0) {
  const double half = std::max(kZ95 * (std::isfinite(sd) ? sd : std::numeric_limits<double>::infinity()),
                               kResolution * std::max(std::abs(value), scale));
  return {value, value - half, value + half};
}

// the delays whose fit the data does not reject at 95 % against the best (likelihood ratio), on the
// mean squared residual: each delay's rows are those whose window of fresh samples it needs, so a
// longer delay fits fewer rows, and its sum alone would favour it
DelayEstimate delay_estimate(const std::vector<double>& sse, const std::vector<std::size_t>& rows) {
  DelayEstimate d;
  std::vector<double> mse(sse.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < sse.size(); ++i)
    if (rows[i] > 0 && std::isfinite(sse[i])) mse[i] = sse[i] / static_cast<double>(rows[i]);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mse.size(); ++i)
    if (mse[i] < best) best = mse[i], d.value = static_cast<int>(i);
  d.lo = d.hi = d.value;
  const double floor = std::max(best, std::numeric_limits<double>::min());
  for (std::size_t i = 0; i < mse.size(); ++i) {
    if (!std::isfinite(mse[i])) continue;
    const double ratio = static_cast<double>(rows[i]) * std::log(std::max(mse[i], floor) / floor);
    if (ratio <= kChi2_95) d.lo = std::min(d.lo, static_cast<int>(i)), d.hi = std::max(d.hi, static_cast<int>(i));
  }
  return d;
}

// the position loop's natural frequency [Hz] and damping ratio from the poles of z^2 - a1 z - a2
std::optional<std::pair<double, double>> loop_from_poles(double a1, double a2, double ts) {
  const double disc = a1 * a1 + 4.0 * a2;
  double sigma_sum = 0.0, wn2 = 0.0;  // s1 + s2 and s1 s2 [1/s, 1/s^2]
  if (disc < 0.0) {
    // a complex pair r exp(+-i theta): s = ln r / ts +- i theta / ts
    const double r2 = -a2;
    if (!(r2 > 0.0 && r2 < 1.0)) return std::nullopt;
    const double sigma = 0.5 * std::log(r2) / ts;
    const double omega = std::atan2(0.5 * std::sqrt(-disc), 0.5 * a1) / ts;
    sigma_sum = 2.0 * sigma;
    wn2 = sigma * sigma + omega * omega;
  } else {
    // two real poles, both in (0, 1)
    const double z1 = 0.5 * (a1 + std::sqrt(disc)), z2 = 0.5 * (a1 - std::sqrt(disc));
    if (!(z1 > 0.0 && z1 < 1.0 && z2 > 0.0 && z2 < 1.0)) return std::nullopt;
    const double s1 = std::log(z1) / ts, s2 = std::log(z2) / ts;
    sigma_sum = s1 + s2;
    wn2 = s1 * s2;
  }
  const double wn = std::sqrt(wn2);
  return std::pair{wn / (2.0 * std::numbers::pi), -sigma_sum / (2.0 * wn)};
}

// the velocity feed-forward beta of the loop whose ZOH step has the ARX's b1 (the step response's first
// sample: gamma0 with no feed-forward, plus phi01 times the kick 2 zeta wn beta), from its fn [Hz] and zeta
double feedforward_from_b1(double b1, double fn, double zeta, double ts) {
  const SecondOrderLagStep lag = discretize_second_order_lag(fn, zeta, ts);
  return (b1 - lag.gamma[0]) / (lag.phi[0][1] * second_order_lag_kick(fn, zeta, 1.0));
}

// the position loop's (fn [Hz], zeta, beta) from the ARX's (a1, a2, b1)
std::optional<std::array<double, 3>> loop_from_arx(double a1, double a2, double b1, double ts) {
  const auto poles = loop_from_poles(a1, a2, ts);
  if (!poles) return std::nullopt;
  return std::array<double, 3>{poles->first, poles->second, feedforward_from_b1(b1, poles->first, poles->second, ts)};
}

// the ARX fit of the position loop for one command delay
struct LoopFit {
  double sse{std::numeric_limits<double>::infinity()};
  std::size_t rows{0};
  Eigen::Vector3d theta{Eigen::Vector3d::Zero()};    // a1, a2, b1
  Eigen::Matrix3d inverse{Eigen::Matrix3d::Zero()};  // (A^T A)^-1
  double condition{0.0};
};

// whether sample k's x_measured was reported at it (not a late report's repeat)
bool fresh(const IdentificationData& d, std::size_t k) { return d.x_fresh.empty() || d.x_fresh[k] != 0; }

// whether sample k's f_measured is a new reading (not a held one)
bool force_fresh(const IdentificationData& d, std::size_t k) { return d.f_fresh.empty() || d.f_fresh[k] != 0; }

LoopFit fit_loop(const IdentificationData& d, const std::vector<char>& use, int delay) {
  // rows k with k-1, k, k+1 all in free space and every sample from the older command's, k-1-delay,
  // to k+1 fresh: after a stale or late cycle the hardware may have stepped a command more or less
  // than the model, which shows in the positions as long as that command is in the delay line
  const std::size_t n = d.size(), nd = static_cast<std::size_t>(delay);
  std::vector<std::size_t> ks;
  for (std::size_t k = nd + 1; k + 1 < n; ++k) {
    if (!(use[k - 1] && use[k] && use[k + 1])) continue;
    bool window = true;
    for (std::size_t j = k - 1 - nd; j <= k + 1 && window; ++j) window = fresh(d, j);
    if (window) ks.push_back(k);
  }
  LoopFit fit;
  fit.rows = ks.size();
  if (ks.size() < 10) return fit;
  // x(k+1) - u(k-1) = a1 (x(k) - u(k-1)) + a2 (x(k-1) - u(k-1)) + b1 (u(k) - u(k-1))
  Eigen::MatrixXd a(static_cast<Eigen::Index>(ks.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(ks.size()));
  for (std::size_t r = 0; r < ks.size(); ++r) {
    const std::size_t k = ks[r];
    const double u0 = d.x_command[k - nd], u1 = d.x_command[k - 1 - nd];
    const auto i = static_cast<Eigen::Index>(r);
    a(i, 0) = d.x_measured[k] - u1;
    a(i, 1) = d.x_measured[k - 1] - u1;
    a(i, 2) = u0 - u1;
    b(i) = d.x_measured[k + 1] - u1;
  }
  // least squares by a column-pivoting QR; the normal matrix's inverse for the covariance
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  fit.condition = s(2) > 0.0 ? s(0) / s(2) : std::numeric_limits<double>::infinity();
  if (!(fit.condition < 1e10)) return fit;
  fit.theta = a.colPivHouseholderQr().solve(b);
  fit.sse = (a * fit.theta - b).squaredNorm();
  fit.inverse = (a.transpose() * a).inverse();
  return fit;
}

// the contact and sensor model's one-step prediction residuals for a sensor delay
struct ContactModel {
  typedef double Scalar;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  typedef Eigen::VectorXd InputType;
  typedef Eigen::VectorXd ValueType;
  typedef Eigen::MatrixXd JacobianType;

  const IdentificationData* d{nullptr};
  std::size_t delay{0};
  std::size_t first{0};  // the first row k: k - delay >= 2 (the acceleration's backward difference)
  double x_ref{0.0};     // the surface's scaled parameter is (x_s - x_ref) / kScale[3]

  int inputs() const { return kContactParameters; }
  int values() const { return static_cast<int>(d->size() - first); }
  // 1 for a row whose readings and contact force come from fresh samples, every one from the positions
  // the sensor saw (k - delay - 2) to the reading (k): a stale or late cycle in between may have shifted
  // the hardware's sensor against its robot by a step; 0 for one left out
  double weight(std::size_t k) const {
    for (std::size_t i = k - delay - 2; i <= k; ++i)
      if (!fresh(*d, i) || !force_fresh(*d, i)) return 0.0;
    return 1.0;
  }
  // the rows the fit uses
  std::size_t used() const {
    std::size_t n = 0;
    for (std::size_t k = first; k < d->size(); ++k) n += weight(k) > 0.0 ? 1 : 0;
    return n;
  }

  // the parameters in SI units
  std::array<double, kContactParameters> unscale(const Eigen::VectorXd& q) const {
    return {q(0) * kScale[0],         q(1) * kScale[1], q(2) * kScale[2],
            x_ref + q(3) * kScale[3], q(4) * kScale[4], q(5) * kScale[5]};
  }
  // the tool's acceleration at sample j, the backward second difference the 1-D plant's sensor sees [m/s^2]
  double accel(std::size_t j) const {
    return sim::tool_acceleration(d->x_measured[j], d->x_measured[j - 1], d->x_measured[j - 2], d->sample_time);
  }

  int operator()(const Eigen::VectorXd& q, Eigen::VectorXd& r) const {
    const auto [alpha, ke, ce, xs, bias, mt] = unscale(q);
    const double ts = d->sample_time;
    for (std::size_t k = first; k < d->size(); ++k) {
      // the contact force and the tool's inertia the sensor saw delay samples ago
      const std::size_t j = k - delay;
      const double p = d->x_measured[j] - xs, p_prev = d->x_measured[j - 1] - xs;
      const double f = p > 0.0 ? std::max(0.0, ke * p + ce * (p - std::max(0.0, p_prev)) / ts) : 0.0;
      r(static_cast<Eigen::Index>(k - first)) = weight(k) * (d->f_measured[k] - (1.0 - alpha) * d->f_measured[k - 1] -
                                                             alpha * (f + mt * accel(j) + bias));
    }
    return 0;
  }

  int df(const Eigen::VectorXd& q, Eigen::MatrixXd& jac) const {
    const auto [alpha, ke, ce, xs, bias, mt] = unscale(q);
    const double ts = d->sample_time;
    for (std::size_t k = first; k < d->size(); ++k) {
      const std::size_t j = k - delay;
      const double a = accel(j);
      const double p = d->x_measured[j] - xs, p_prev = d->x_measured[j - 1] - xs;
      const double rate = (p - std::max(0.0, p_prev)) / ts;
      const double spring = ke * p + ce * rate;
      const bool pushing = p > 0.0 && spring > 0.0;
      const double f = pushing ? spring : 0.0;
      // d r / d parameter, each times its scale
      const auto i = static_cast<Eigen::Index>(k - first);
      const double w = weight(k);
      jac(i, 0) = w * (d->f_measured[k - 1] - f - mt * a - bias) * kScale[0];
      jac(i, 1) = pushing ? -w * alpha * p * kScale[1] : 0.0;
      jac(i, 2) = pushing ? -w * alpha * rate * kScale[2] : 0.0;
      const double dxs = pushing ? -ke + ce * (-1.0 + (p_prev > 0.0 ? 1.0 : 0.0)) / ts : 0.0;
      jac(i, 3) = -w * alpha * dxs * kScale[3];
      jac(i, 4) = -w * alpha * kScale[4];
      jac(i, 5) = -w * alpha * a * kScale[5];
    }
    return 0;
  }
};

// the contact fit for one sensor delay: its residual, parameters and their covariance
struct ContactFit {
  double sse{std::numeric_limits<double>::infinity()};
  std::size_t rows{0};
  std::array<double, kContactParameters> theta{};  // alpha, k_e, c_e, x_s, bias, m_t [SI]
  Eigen::Matrix<double, kContactParameters, kContactParameters> inverse{
      Eigen::Matrix<double, kContactParameters, kContactParameters>::Zero()};  // (J^T J)^-1, SI units
  double condition{0.0};
};

// linear least squares of y(k) = a y(k-1) + c1 p+ + c2 rate + c3 + c4 x'' at a fixed surface x_s
using LinearContact = Eigen::Matrix<double, 5, 1>;
std::optional<LinearContact> linear_contact(const ContactModel& m, double xs, double& sse) {
  const IdentificationData& d = *m.d;
  const auto rows = static_cast<Eigen::Index>(d.size() - m.first);
  Eigen::Matrix<double, 5, 5> ata = Eigen::Matrix<double, 5, 5>::Zero();
  LinearContact atb = LinearContact::Zero();
  double btb = 0.0;
  for (std::size_t k = m.first; k < d.size(); ++k) {
    if (m.weight(k) == 0.0) continue;
    const std::size_t j = k - m.delay;
    const double p = d.x_measured[j] - xs, p_prev = d.x_measured[j - 1] - xs;
    const bool in = p > 0.0;
    LinearContact row;
    row << d.f_measured[k - 1], in ? p : 0.0, in ? (p - std::max(0.0, p_prev)) / d.sample_time : 0.0, 1.0, m.accel(j);
    ata += row * row.transpose();
    atb += row * d.f_measured[k];
    btb += d.f_measured[k] * d.f_measured[k];
  }
  if (rows < 10) return std::nullopt;
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const LinearContact c = ldlt.solve(atb);
  if (!c.allFinite()) return std::nullopt;
  sse = btb - 2.0 * c.dot(atb) + c.dot(ata * c);
  return c;
}

ContactFit fit_contact(const IdentificationData& d, int delay, double x_on, double span) {
  ContactModel m;
  m.d = &d;
  m.delay = static_cast<std::size_t>(delay);
  m.first = m.delay + 2;
  ContactFit fit;
  if (d.size() < m.first + 10) return fit;
  // the start: the grid point of x_s whose linear fit leaves the least residual
  double best_sse = std::numeric_limits<double>::infinity(), best_xs = x_on;
  LinearContact best_c = LinearContact::Zero();
  constexpr int kGrid = 80;
  for (int g = 0; g <= kGrid; ++g) {
    const double xs = x_on - span + (span * 1.05) * static_cast<double>(g) / kGrid;
    double sse = 0.0;
    const auto c = linear_contact(m, xs, sse);
    if (c && sse < best_sse) best_sse = sse, best_xs = xs, best_c = *c;
  }
  if (!std::isfinite(best_sse)) return fit;
  const double alpha0 = std::clamp(1.0 - best_c(0), 1e-3, 1.0);
  m.x_ref = best_xs;
  Eigen::VectorXd q(kContactParameters);
  q << alpha0 / kScale[0], best_c(1) / alpha0 / kScale[1], best_c(2) / alpha0 / kScale[2], 0.0,
      best_c(3) / alpha0 / kScale[4], best_c(4) / alpha0 / kScale[5];
  // Levenberg-Marquardt (Eigen's MINPACK) on the full model, the push-only clip included
  Eigen::LevenbergMarquardt<ContactModel> lm(m);
  lm.parameters.ftol = 1e-15;
  lm.parameters.xtol = 1e-15;
  lm.parameters.maxfev = 400;
  lm.minimize(q);
  Eigen::VectorXd r(m.values());
  m(q, r);
  fit.sse = r.squaredNorm();
  fit.rows = m.used();
  fit.theta = m.unscale(q);
  // the covariance's shape: (J^T J)^-1 in scaled units, then in SI
  Eigen::MatrixXd jac(m.values(), kContactParameters);
  m.df(q, jac);
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
  const double lo = eig.eigenvalues()(0), hi = eig.eigenvalues()(kContactParameters - 1);
  fit.condition = lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity();
  if (!(fit.condition < 1e14)) return fit;
  const Eigen::MatrixXd inv = jtj.inverse();
  for (int i = 0; i < kContactParameters; ++i)
    for (int j = 0; j < kContactParameters; ++j) fit.inverse(i, j) = inv(i, j) * kScale[i] * kScale[j];
  return fit;
}

// the mean and standard deviation of f over the samples where `use` holds
std::pair<double, double> mean_sd(const std::vector<double>& f, const std::vector<char>& use) {
  double sum = 0.0, sq = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (use[k]) sum += f[k], ++n;
  if (n == 0) return {0.0, 0.0};
  const double mean = sum / static_cast<double>(n);
  for (std::size_t k = 0; k < f.size(); ++k)
    if (use[k]) sq += (f[k] - mean) * (f[k] - mean);
  return {mean, std::sqrt(sq / static_cast<double>(n))};
}

// the force's quantum when every change of the reading is a whole number of one step (an ADC's), else 0 [N]
double force_quantum(const std::vector<double>& f) {
  double q = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < f.size(); ++k)
    if (const double d = std::abs(f[k] - f[k - 1]); d > 0.0) q = std::min(q, d);
  if (!std::isfinite(q)) return 0.0;
  for (std::size_t k = 1; k < f.size(); ++k) {
    const double steps = std::abs(f[k] - f[k - 1]) / q;
    if (std::abs(steps - std::round(steps)) > 1e-3) return 0.0;
  }
  return q;
}

}  // namespace

void FitOptions::validate() const {
  if (max_delay < 0 || max_delay > sim::PositionLoopParams::kMaxDelay)
    throw std::invalid_argument(fmt::format("max_delay = {} is out of range: must satisfy 0 <= max_delay <= {}",
                                            max_delay, sim::PositionLoopParams::kMaxDelay));
  if (!(contact_threshold >= 0.0) || !std::isfinite(contact_threshold))
    throw std::invalid_argument(
        fmt::format("contact_threshold = {} is out of range: must be a finite force >= 0 N (0: from the rest noise)",
                    contact_threshold));
  if (min_samples < 10 || min_free < 10 || min_contact < 10)
    throw std::invalid_argument(fmt::format("min_samples = {}, min_free = {}, min_contact = {}: each must be >= 10",
                                            min_samples, min_free, min_contact));
  if (!(min_excitation > 0.0) || !std::isfinite(min_excitation))
    throw std::invalid_argument(
        fmt::format("min_excitation = {} is out of range: must be a finite length > 0 m", min_excitation));
}

IdentifiedCell fit_cell(const IdentificationData& data, const FitOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  options.validate();
  const IdentificationData& d = data;
  const std::size_t n = d.size();
  const std::string& src = d.source;
  // the columns agree and the samples suffice
  if (d.x_command.size() != n || d.x_measured.size() != n || d.f_measured.size() != n || d.phase.size() != n)
    throw std::invalid_argument(
        fmt::format("{}: the columns have different lengths (t {}, x_command {}, x_measured "
                    "{}, f_measured {}, phase {})",
                    src, n, d.x_command.size(), d.x_measured.size(), d.f_measured.size(), d.phase.size()));
  if (n < options.min_samples)
    throw std::invalid_argument(
        fmt::format("{}: too few samples: {} (at least {} are needed: rest, free-space excitation, approach and contact)",
                    src, n, options.min_samples));
  if (!(d.sample_time > 0.0) || !std::isfinite(d.sample_time))
    throw std::invalid_argument(fmt::format("{}: sample_time = {} s: must be > 0", src, d.sample_time));
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(d.x_command[k]) || !std::isfinite(d.x_measured[k]) || !std::isfinite(d.f_measured[k]))
      throw std::invalid_argument(fmt::format("{}: sample {} is not finite", src, k));
  IdentifiedCell cell;
  cell.sample_time = d.sample_time;
  cell.x_start = d.x_measured[0];
  cell.samples = n;
  cell.source = src;
  const double ts = d.sample_time;

  // the rest level and noise: the rest phase, or the free samples when there is none
  std::vector<char> rest(n, 0), free(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    rest[k] = d.phase[k] == Phase::rest;
    // labelled: the rest and the free-space excitation; found: everything before the contact
    free[k] = d.phase[k] == Phase::rest || d.phase[k] == Phase::free ||
              (!d.phases_labelled && d.phase[k] == Phase::approach);
  }
  if (std::count(rest.begin(), rest.end(), 1) < 10) rest = free;
  const auto [rest_mean, rest_sd] = mean_sd(d.f_measured, rest);
  const double threshold = options.contact_threshold > 0.0 ? options.contact_threshold : std::max(8.0 * rest_sd, 0.05);

  // refuse what the data cannot identify: the free space's excitation, then the contact
  cell.free_samples = static_cast<std::size_t>(std::count(free.begin(), free.end(), 1));
  if (cell.free_samples < options.min_free)
    throw std::invalid_argument(
        fmt::format("{}: too few samples in free space: {} (at least {} are needed to identify the position loop; the "
                    "identification experiment's free phase has {} s of excitation)",
                    src, cell.free_samples, options.min_free, 2.0));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < n; ++k)
    if (free[k]) lo = std::min(lo, d.x_command[k]), hi = std::max(hi, d.x_command[k]);
  if (!(hi - lo >= options.min_excitation))
    throw std::invalid_argument(fmt::format(
        "{}: no excitation in free space: x_command spans {:.3g} m over the {} free-space samples (at least {:.3g} m "
        "is needed to identify the position loop: steps or a PRBS of up to 0.5 mm, as the identification "
        "experiment commands)",
        src, hi - lo, cell.free_samples, options.min_excitation));
  // contact: a force over the threshold outside the labelled rest and free space, where a tool's mass
  // accelerated also pushes the sensor
  std::size_t first_contact = n;
  for (std::size_t k = 0; k < n; ++k)
    if (d.f_measured[k] - rest_mean > threshold && !(d.phases_labelled && free[k])) {
      first_contact = std::min(first_contact, k);
      ++cell.contact_samples;
    }
  if (cell.contact_samples < options.min_contact)
    throw std::invalid_argument(fmt::format(
        "{}: never in contact: {} samples of f_measured stand more than {:.3g} N above the rest level {:.4g} N (at "
        "least {} are needed; the largest force is {:.4g} N): the contact stiffness, damping, the surface and the "
        "sensor's cutoff and delay cannot be identified",
        src, cell.contact_samples, threshold, rest_mean, options.min_contact,
        *std::max_element(d.f_measured.begin(), d.f_measured.end())));

  // the position loop: ARX by linear least squares for each command delay, the least residual wins
  std::vector<LoopFit> loops;
  std::vector<double> loop_sse;
  std::vector<std::size_t> loop_rows;
  for (int delay = 0; delay <= options.max_delay; ++delay) {
    loops.push_back(fit_loop(d, free, delay));
    loop_sse.push_back(loops.back().sse);
    loop_rows.push_back(loops.back().rows);
  }
  cell.command_delay = delay_estimate(loop_sse, loop_rows);
  const LoopFit& loop = loops[static_cast<std::size_t>(cell.command_delay.value)];
  if (!std::isfinite(loop.sse))
    throw std::invalid_argument(fmt::format(
        "{}: no excitation in free space: the position loop's least squares are singular (condition {:.3g}) over "
        "the {} free-space samples; command steps or a PRBS there",
        src, loop.condition, cell.free_samples));
  const auto mapped = loop_from_arx(loop.theta(0), loop.theta(1), loop.theta(2), ts);
  if (!mapped)
    throw std::invalid_argument(fmt::format(
        "{}: the position loop's fit (a1 = {:.6g}, a2 = {:.6g}) has poles outside (0, 1) or on the negative axis: "
        "not a stable second-order lag sampled at {} s",
        src, loop.theta(0), loop.theta(1), ts));
  // its intervals: the delta method through the map to (fn, zeta, beta), by central differences
  {
    const double dof = std::max(1.0, static_cast<double>(loop.rows) - 3.0);
    const Eigen::Matrix3d cov = (loop.sse / dof) * loop.inverse;
    Eigen::Matrix3d jac = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-7 * std::max(1.0, std::abs(loop.theta(i)));
      Eigen::Vector3d up = loop.theta, down = up;
      up(i) += h;
      down(i) -= h;
      const auto a = loop_from_arx(up(0), up(1), up(2), ts), b = loop_from_arx(down(0), down(1), down(2), ts);
      if (a && b)
        for (int j = 0; j < 3; ++j) jac(j, i) = ((*a)[j] - (*b)[j]) / (2.0 * h);
    }
    const Eigen::Matrix3d var = jac * cov * jac.transpose();
    cell.natural_frequency_hz = estimate((*mapped)[0], std::sqrt(std::max(0.0, var(0, 0))));
    cell.damping_ratio = estimate((*mapped)[1], std::sqrt(std::max(0.0, var(1, 1))));
    cell.velocity_feedforward = estimate((*mapped)[2], std::sqrt(std::max(0.0, var(2, 2))), 1.0);
    cell.position_rms = std::sqrt(loop.sse / static_cast<double>(std::max<std::size_t>(1, loop.rows)));
  }

  // the contact and the sensor: for each sensor delay, a grid over the surface then Levenberg-Marquardt
  const double x_on = d.x_measured[first_contact];
  double x_min = x_on;
  for (std::size_t k = 0; k < n; ++k) x_min = std::min(x_min, d.x_measured[k]);
  const double span = std::clamp(x_on - x_min, 1e-4, 0.02);
  std::vector<ContactFit> contacts;
  std::vector<double> contact_sse;
  std::vector<std::size_t> contact_rows;
  for (int delay = 0; delay <= options.max_delay; ++delay) {
    contacts.push_back(fit_contact(d, delay, x_on, span));
    // a delay whose fresh rows are too few for the six parameters, or leave them singular, is no candidate
    const ContactFit& c = contacts.back();
    contact_sse.push_back(c.rows >= 10 && c.condition < 1e14 ? c.sse : std::numeric_limits<double>::infinity());
    contact_rows.push_back(contacts.back().rows);
  }
  cell.sensor_delay = delay_estimate(contact_sse, contact_rows);
  const ContactFit& contact = contacts[static_cast<std::size_t>(cell.sensor_delay.value)];
  if (!std::isfinite(contact_sse[static_cast<std::size_t>(cell.sensor_delay.value)]))
    throw std::invalid_argument(fmt::format(
        "{}: the contact data cannot separate the contact's stiffness, damping and surface from the sensor's "
        "filter and bias (the fit is singular, condition {:.3g}): excite the position in contact (a PRBS of a "
        "fraction of a millimetre at a low force, as the identification experiment does)",
        src, contact.condition));
  const auto [alpha, ke, ce, xs, bias, mt] = contact.theta;
  if (!(alpha > 0.0 && alpha <= 1.0) || !(ke > 0.0))
    throw std::invalid_argument(fmt::format(
        "{}: the contact fit gives no physical sensor and contact (alpha = {:.4g}, must be in (0, 1]; k_e = {:.4g} "
        "N/m, must be > 0): the data's force does not follow the position as a spring does",
        src, alpha, ke));
  {
    // the intervals: residual variance times (J^T J)^-1, through the maps to f_s and sigma
    const double dof = std::max(1.0, static_cast<double>(contact.rows) - kContactParameters);
    const double s2 = contact.sse / dof;
    const auto sd = [&](int i) { return std::sqrt(std::max(0.0, s2 * contact.inverse(i, i))); };
    cell.contact_stiffness = estimate(ke, sd(1));
    cell.contact_damping = estimate(ce, sd(2));
    cell.surface_position = estimate(xs, sd(3));
    cell.gap = estimate(xs - cell.x_start, sd(3));
    cell.bias = estimate(bias, sd(4));
    cell.tool_mass = estimate(mt, sd(5));
    const double a = std::min(alpha, 1.0 - 1e-12);
    const double fc = -std::log(1.0 - a) / (2.0 * std::numbers::pi * ts);
    cell.sensor_cutoff_hz = estimate(fc, sd(0) / ((1.0 - a) * 2.0 * std::numbers::pi * ts));
    // the noise before the filter: the residual is alpha n(k) plus the ADC's rounding e(k) - (1 - alpha) e(k-1)
    const double q = force_quantum(d.f_measured);
    const double rounding = q * q / 12.0 * (1.0 + (1.0 - alpha) * (1.0 - alpha));
    const double sigma = std::sqrt(std::max(0.0, s2 - rounding)) / alpha;
    const double rel = std::sqrt(1.0 / (2.0 * dof) + std::pow(sd(0) / alpha, 2.0));
    cell.noise_std = estimate(sigma, sigma * rel);
    cell.noise_std.lo = std::max(0.0, cell.noise_std.lo);
    cell.force_rms = std::sqrt(contact.sse / static_cast<double>(std::max<std::size_t>(1, contact.rows)));
  }
  // a contact that damps with negative damping, or a surface behind where the data started, is no
  // contact either: refused like a negative stiffness, where its whole interval is below zero
  if (cell.contact_damping.hi < 0.0 || cell.gap.hi < 0.0)
    throw std::invalid_argument(fmt::format(
        "{}: the contact fit gives no physical contact (c_e = {:.4g} N*s/m, 95 % up to {:.4g}, must be >= 0; gap "
        "= {:.4g} mm, 95 % up to {:.4g}, must be >= 0): the data's force does not follow the position as a "
        "spring and damper in front of the start and a tool's mass do",
        src, cell.contact_damping.value, cell.contact_damping.hi, 1e3 * cell.gap.value, 1e3 * cell.gap.hi));
  cell.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return cell;
}

ModelResponse model_response(const IdentifiedCell& cell, const IdentificationData& data) {
  const CellPlant plant = cell_plant(cell);
  const double ts = cell.sample_time;
  const std::size_t n = data.size();
  ModelResponse out;
  out.x_model.resize(n);
  out.f_model.resize(n);
  if (n == 0) return out;
  // the position loop on the commands
  sim::PositionLoop robot;
  robot.configure(plant.robot, ts);
  robot.reset(data.x_measured[0]);
  double x = data.x_measured[0];
  for (std::size_t k = 0; k < n; ++k) {
    out.x_model[k] = x;
    x = robot.step(data.x_command[k]);
  }
  // the contact and the sensor on the measured position, the surface moved to the model's 0
  sim::EnvironmentParams env = plant.environment;
  env.surface.feed_speed = 0.0;
  sim::Environment environment;
  environment.configure(env, ts);
  sim::SensorParams sp = plant.sensor;
  sp.noise_std = 0.0;
  sp.bits = 0;
  sim::ForceSensor sensor;
  sensor.configure(sp, ts);
  const double xs = cell.surface_position.value;
  environment.reset(data.x_measured[0] - xs);
  sensor.reset(0, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    // the contact force, and the tool's inertia from the measured position's backward second difference
    const double f = environment.contact_force(data.x_measured[k] - xs, data.t[k] - data.t[0]);
    const double accel =
        k >= 2 ? sim::tool_acceleration(data.x_measured[k], data.x_measured[k - 1], data.x_measured[k - 2], ts) : 0.0;
    out.f_model[k] = sensor.measure(plant.tool_mass > 0.0 ? f + plant.tool_mass * accel : f);
  }
  return out;
}

}  // namespace grindforce::identify
