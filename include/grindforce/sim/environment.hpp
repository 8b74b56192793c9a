#pragma once
//! \file environment.hpp
//! \brief The 1-D contact environment: a unilateral spring-damper under a moving surface.
//!
//! All positions are along the pressing axis n, pressing-positive: the surface position x_e(t)
//! grows when the surface recedes from the tool (the tool must advance to keep contact). The tool
//! feeds along the surface at a constant speed, so a surface profile over the path length s
//! becomes x_e(t) = profile(feed_speed * t).

#include <array>
#include <cstdint>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"
#include "grindforce/sim/thin_wall.hpp"

namespace grindforce::sim {

//! Shape of the workpiece surface along the feed.
enum class SurfaceProfile : std::uint8_t {
  flat,      //!< x_e = 0
  slope,     //!< x_e = s * tan(angle): positive angles recede from the tool
  arc,       //!< a circular arc of radius R with its apex at s = center (convex: towards the tool)
  sinusoid,  //!< x_e = amplitude * sin(2 pi s / wavelength)
};

//! Surface profile parameters (`plant.environment.surface.*`).
struct SurfaceParams {
  SurfaceProfile profile{SurfaceProfile::flat};  //!< the profile's shape
  double feed_speed{0.03};                       //!< tool speed along the surface [m/s]; 0..10
  double angle_deg{0.0};                         //!< slope angle [deg]; -80 <= angle <= 80 (slope)
  double radius{0.5};      //!< arc radius [m]; > 0 and larger than the path's distance to center (arc)
  double center{0.15};     //!< path position of the arc's apex [m] (arc)
  bool convex{true};       //!< arc bulges towards the tool (true) or away from it (arc)
  double amplitude{0.0};   //!< sinusoid amplitude [m] (sinusoid)
  double wavelength{0.1};  //!< sinusoid wavelength [m]; > 0 (sinusoid)

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "plant.environment.surface") const;
  //! Surface position x_e at path length s [m] (pressing-positive; 0 at s = 0 for arc and slope).
  double position(double s) const noexcept;
};

//! Kind of stiffness disturbance over time.
enum class DisturbanceKind : std::uint8_t {
  none,      //!< constant stiffness
  step,      //!< k_e + delta from `start` on
  sinusoid,  //!< k_e + amplitude * sin(2 pi frequency (t - start)) from `start` on
};

//! A change of the contact stiffness over time (`plant.environment.disturbance.*`).
struct StiffnessDisturbance {
  DisturbanceKind kind{DisturbanceKind::none};  //!< none, step or sinusoid
  double start{0.0};                            //!< time the disturbance begins [s]; >= 0
  double delta{0.0};                            //!< stiffness change of a step [N/m]
  double amplitude{0.0};                        //!< stiffness amplitude of a sinusoid [N/m]
  double frequency_hz{1.0};                     //!< frequency of a sinusoid [Hz]; 0.1..1e4
};

//! A region of the workpiece of another contact stiffness (`plant.environment.patch.*`): the
//! stiffness disturbance at a place, met when the tool gets there. Over the path length
//! [start, start + length] the stiffness is `stiffness` instead of k_e; with `edge` > 0 it blends
//! over `edge` metres on each side of both ends by a smoothstep (3u^2 - 2u^3), centred on the end.
struct StiffnessPatch {
  bool enabled{false};       //!< the patch exists
  double start{0.1};         //!< path length where the patch begins [m]; finite
  double length{0.05};       //!< its extent along the path [m]; > 0
  double stiffness{3000.0};  //!< contact stiffness on the patch [N/m]; 1..1e9
  double edge{0.0};          //!< width of the smooth blend at each end [m]; 0 (a sharp edge) .. length

  //! How much of the patch is under path length s: 0 off it, 1 on it, smooth in between [-].
  double weight(double s) const noexcept;
};

//! Contact environment parameters (`plant.environment.*`).
struct EnvironmentParams {
  double stiffness{2000.0};            //!< contact stiffness k_e [N/m]; 1..1e9
  double damping{0.0};                 //!< contact damping c_e [N*s/m]; 0..1e5
  SurfaceParams surface{};             //!< the surface along the feed
  StiffnessDisturbance disturbance{};  //!< the stiffness over time
  StiffnessPatch patch{};              //!< a region of another stiffness along the path
  ThinWallParams thin_wall{};          //!< the workpiece's own compliance and resonance (off: rigid)

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range; checks
  //! that the disturbed stiffness stays positive.
  void validate(std::string_view prefix = "plant.environment") const;
  //! Contact stiffness at time t [N/m], the disturbance over time only.
  double stiffness_at(double t) const noexcept;
  //! Contact stiffness at time t [s] with the tool at path length s [m]: the disturbance over
  //! time, plus the patch's change (patch.stiffness - stiffness) times its weight at s [N/m].
  double stiffness_at(double t, double s) const noexcept;
  //! The first time the stiffness departs from k_e [s]: the disturbance's start, or the time the
  //! reference path (feed_speed * t) reaches the patch's first blend, whichever is earlier;
  //! +infinity when neither changes the stiffness. On the arm the contact follows the reference
  //! path within its tracking lag, so it meets the patch within that lag of this time.
  double disturbance_onset() const noexcept;
};

//! The schema of `plant.environment.*`'s own numbers: what validate() checks and docs/parameters.md lists.
inline constexpr std::array<ranges::Field<EnvironmentParams>, 2> kEnvironmentParameters{{
    {{"stiffness", "N/m", ranges::within(ranges::kStiffness), "contact stiffness k_e"}, &EnvironmentParams::stiffness},
    {{"damping", "N*s/m", ranges::within(ranges::kContactDamping), "contact damping c_e"}, &EnvironmentParams::damping},
}};

//! The schema of `plant.environment.surface.*`.
inline constexpr std::array<ranges::Field<SurfaceParams>, 6> kSurfaceParameters{{
    {{"feed_speed", "m/s", ranges::within(ranges::kFeedSpeed), "tool speed along the surface"},
     &SurfaceParams::feed_speed},
    {{"angle_deg", "deg", ranges::closed(-80.0, 80.0), "slope angle, positive receding from the tool", "slope"},
     &SurfaceParams::angle_deg},
    {{"radius", "m", ranges::above_up_to(0.0, ranges::kLength.hi),
      "arc radius, larger than the path's distance to center", "arc"},
     &SurfaceParams::radius},
    {{"center", "m", ranges::closed(-ranges::kLength.hi, ranges::kLength.hi), "path position of the arc's apex", "arc"},
     &SurfaceParams::center},
    {{"amplitude", "m", ranges::closed(-ranges::kLength.hi, ranges::kLength.hi), "sinusoid amplitude", "sinusoid"},
     &SurfaceParams::amplitude},
    {{"wavelength", "m", ranges::above_up_to(0.0, ranges::kLength.hi), "sinusoid wavelength", "sinusoid"},
     &SurfaceParams::wavelength},
}};

//! The schema of `plant.environment.disturbance.*`; validate() also keeps the disturbed stiffness
//! within the physical range.
inline constexpr std::array<ranges::Field<StiffnessDisturbance>, 4> kDisturbanceParameters{{
    {{"start", "s", ranges::at_least(0.0), "time the disturbance begins"}, &StiffnessDisturbance::start},
    {{"delta", "N/m", {}, "stiffness change of a step", "step"}, &StiffnessDisturbance::delta},
    {{"amplitude", "N/m", {}, "stiffness amplitude of a sinusoid", "sinusoid"}, &StiffnessDisturbance::amplitude},
    {{"frequency_hz", "Hz", ranges::within(ranges::kFrequency), "frequency of a sinusoid", "sinusoid"},
     &StiffnessDisturbance::frequency_hz},
}};

//! The schema of `plant.environment.patch.*`.
inline constexpr std::array<ranges::Field<StiffnessPatch>, 4> kPatchParameters{{
    {{"start", "m", ranges::closed(-ranges::kLength.hi, ranges::kLength.hi), "path length where the patch begins"},
     &StiffnessPatch::start},
    {{"length", "m", ranges::above_up_to(0.0, ranges::kLength.hi), "the patch's extent along the path"},
     &StiffnessPatch::length},
    {{"stiffness", "N/m", ranges::within(ranges::kStiffness), "contact stiffness on the patch"},
     &StiffnessPatch::stiffness},
    {{"edge", "m", {.lo = 0.0, .hi_ref = "length"}, "width of the smooth blend at each end (0: a sharp edge)"},
     &StiffnessPatch::edge},
}};

//! The schema of `plant.environment.thin_wall.*`.
inline constexpr std::array<ranges::Field<ThinWallParams>, 3> kThinWallParameters{{
    {{"stiffness", "N/m", ranges::within(ranges::kStiffness), "modal stiffness k_w at the tool"},
     &ThinWallParams::stiffness},
    {{"frequency_hz", "Hz", ranges::closed(1.0, 10000.0), "undamped resonance f_w of the mode"},
     &ThinWallParams::frequency_hz},
    {{"damping_ratio", "", ranges::closed(0.0, 1.0), "modal damping ratio zeta"}, &ThinWallParams::damping_ratio},
}};

//! The environment's contact state; contact_force() is real-time safe. The tool's path length is
//! feed_speed * t (the 1-D plant follows its reference path exactly), so the patch is met at
//! t = start / feed_speed. With a thin wall, each sample's force comes from the mode's state at
//! the sample, then the mode is advanced over the sample with the tool's penetration moving at its
//! last rate (thin_wall.hpp).
class Environment {
 public:
  //! Validates and stores the parameters; throws on bad params.
  void configure(const EnvironmentParams& params, double ts);
  //! Starts with the tool at x0 [m] at t = 0 (no damping kick on the first sample).
  void reset(double x0) noexcept;
  //! Contact force f_e >= 0 [N] with the tool at x [m] at time t [s]; advances the damping state.
  double contact_force(double x, double t) noexcept;
  //! The surface position x_e(t) [m].
  double surface_position(double t) const noexcept;
  //! The configured parameters.
  const EnvironmentParams& params() const noexcept { return params_; }

 private:
  EnvironmentParams params_{};
  double ts_{0.001};
  double penetration_prev_{0.0};
  ThinWall wall_{};
};

}  // namespace grindforce::sim
