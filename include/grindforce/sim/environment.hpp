#pragma once
//! \file environment.hpp
//! \brief The 1-D contact environment: a unilateral spring-damper under a moving surface.
//!
//! All positions are along the pressing axis n, pressing-positive: the surface position x_e(t)
//! grows when the surface recedes from the tool (the tool must advance to keep contact). The tool
//! feeds along the surface at a constant speed, so a surface profile over the path length s
//! becomes x_e(t) = profile(feed_speed * t).

#include <cstdint>
#include <string_view>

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
  double feed_speed{0.03};  //!< tool speed along the surface [m/s]; >= 0
  double angle_deg{0.0};    //!< slope angle [deg]; -80 <= angle <= 80 (slope)
  double radius{0.5};       //!< arc radius [m]; > 0 and larger than the path's distance to center (arc)
  double center{0.15};      //!< path position of the arc's apex [m] (arc)
  bool convex{true};        //!< arc bulges towards the tool (true) or away from it (arc)
  double amplitude{0.0};    //!< sinusoid amplitude [m] (sinusoid)
  double wavelength{0.1};   //!< sinusoid wavelength [m]; > 0 (sinusoid)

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
  double start{0.0};      //!< time the disturbance begins [s]; >= 0
  double delta{0.0};      //!< stiffness change of a step [N/m]
  double amplitude{0.0};  //!< stiffness amplitude of a sinusoid [N/m]
  double frequency_hz{1.0};  //!< frequency of a sinusoid [Hz]; > 0
};

//! Contact environment parameters (`plant.environment.*`).
struct EnvironmentParams {
  double stiffness{2000.0};  //!< contact stiffness k_e [N/m]; > 0
  double damping{0.0};       //!< contact damping c_e [N*s/m]; >= 0
  SurfaceParams surface{};   //!< the surface along the feed
  StiffnessDisturbance disturbance{};  //!< the stiffness over time

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range; checks
  //! that the disturbed stiffness stays positive.
  void validate(std::string_view prefix = "plant.environment") const;
  //! Contact stiffness at time t [N/m].
  double stiffness_at(double t) const noexcept;
};

//! The environment's contact state; contact_force() is real-time safe.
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
};

}  // namespace grindforce::sim
