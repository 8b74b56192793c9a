#pragma once
//! \file profile_filter.hpp
//! \brief The ISO 16610-21 Gaussian profile filter and the waviness parameters Wa, Wq, Wt.
//!
//! The filter's weighting function is s(x) = 1/(alpha lambda_c) exp(-pi (x/(alpha lambda_c))^2),
//! alpha = sqrt(ln 2 / pi), so its mean line transmits exp(-pi (alpha lambda_c / lambda)^2) of a
//! sinusoid of wavelength lambda: 50 % at the cut-off. The waviness profile is the band between two
//! cut-offs: the mean line at lambda_c (roughness removed) less the mean line at the long-wave
//! cut-off lambda_f (form removed).

#include <cstddef>
#include <span>
#include <vector>

namespace grindforce::process {

//! alpha = sqrt(ln 2 / pi) of ISO 16610-21.
inline constexpr double kGaussianAlpha = 0.46971863934982566;

//! The weighting function s(x) [1/m] at x [m] for the cut-off lambda_c [m].
double gaussian_weight(double x, double cutoff) noexcept;

//! The mean line's amplitude transmission of a sinusoid of wavelength lambda [m] [-].
double gaussian_transmission(double wavelength, double cutoff) noexcept;

//! Most weights a kernel may have: 10^7 (80 MB), checked before it is allocated.
inline constexpr double kMaxFilterWeights = 1e7;

//! The filter's discrete weights at spacing dx [m]: s(i dx) dx for |i dx| <= lambda_c (the weight
//! there is below 1e-6 of the peak), normalised to sum to 1; index 0 is x = -n dx. Throws
//! std::invalid_argument when there would be more than kMaxFilterWeights (2 floor(lambda_c / dx) + 1).
std::vector<double> gaussian_weights(double dx, double cutoff);

//! The mean line of a profile z sampled at dx [m]: z convolved with gaussian_weights. Only the
//! points a full kernel away from both ends are computed; the others are NaN (all of them, and no
//! kernel is built, when z is not longer than the kernel).
std::vector<double> gaussian_mean_line(std::span<const double> z, double dx, double cutoff);

//! The waviness parameters of a profile.
struct Waviness {
  double wa{0.0};         //!< arithmetic mean deviation of the waviness profile [m]
  double wq{0.0};         //!< root mean square of the waviness profile [m]
  double wt{0.0};         //!< its peak-to-valley height [m]
  std::size_t first{0};   //!< first evaluated point of the profile
  std::size_t count{0};   //!< number of points evaluated (0: the profile is too short)
  std::vector<double> w;  //!< the waviness profile, NaN outside the evaluated points [m]
};

//! The waviness of z sampled at dx [m]: the mean line at `cutoff` less the mean line at
//! `form_cutoff`, evaluated where both filters see the whole kernel (lambda_f in from each end);
//! count 0, and no filter run, when z is too short for that. Throws std::invalid_argument when dx,
//! the cut-offs or their order are not positive and finite.
Waviness waviness(std::span<const double> z, double dx, double cutoff, double form_cutoff);

}  // namespace grindforce::process
