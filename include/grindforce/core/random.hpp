#pragma once
//! \file random.hpp
//! \brief Deterministic random numbers: std::mt19937_64 with distributions written here.
//!
//! The engine's output sequence is fixed by the C++ standard; the standard library's
//! distributions are not, so they differ between implementations. These are specified here, so a
//! seed gives the same numbers on every platform with IEEE-754 doubles and a correctly rounded libm
//! for log, sqrt, sin and cos.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace grindforce {

//! The project's random engine.
using RandomEngine = std::mt19937_64;

//! A uniform double in the open interval (0, 1): the top 53 bits of one draw, offset by half a step.
inline double uniform_open01(RandomEngine& rng) noexcept {
  constexpr double step = 1.0 / 9007199254740992.0;  // 2^-53
  return (static_cast<double>(rng() >> 11) + 0.5) * step;
}

//! Standard normal samples by the Box-Muller transform; each pair of uniforms gives two samples.
class NormalDistribution {
 public:
  //! A distribution with the given mean and standard deviation.
  explicit NormalDistribution(double mean = 0.0, double stddev = 1.0) noexcept : mean_(mean), stddev_(stddev) {}
  //! The next sample; real-time safe.
  double operator()(RandomEngine& rng) noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return mean_ + stddev_ * spare_;
    }
    const double u1 = uniform_open01(rng);
    const double u2 = uniform_open01(rng);
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return mean_ + stddev_ * radius * std::cos(angle);
  }
  //! Forgets a cached sample, so the next call draws afresh.
  void reset() noexcept { has_spare_ = false; }

 private:
  double mean_;
  double stddev_;
  double spare_{0.0};
  bool has_spare_{false};
};

}  // namespace grindforce
