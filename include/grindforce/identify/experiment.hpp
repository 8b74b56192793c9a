#pragma once
//! \file experiment.hpp
//! \brief The identification experiment: the command of each phase (rest, free-space PRBS, guarded
//! approach, pressing and PRBS in contact, retract), sample by sample from the measured force, and
//! the same experiment run on the simulator's own 1-D plant.
//!
//! Free space: a pseudo-random binary sequence (PRBS) of `amplitude` away from the surface (the
//! command steps between x0 and x0 - amplitude, never towards the part), each level held for a
//! random 15..120 ms, then x0 held for `free_settle_time` (a tool's inertial force from the last
//! step rings out). Approach: a ramp at `approach_speed` until the force stands
//! `contact_threshold` above the rest level. Contact: the ramp goes on until `contact_force`, the
//! stiffness is estimated from the ramp, then a PRBS of +-min(amplitude, 0.4 contact_force / k)
//! around that position, each move between the levels a ramp at `excitation_speed`. Retract:
//! back to x0 at `retract_speed`. Every command stays within `travel_limit` of x0; a force above
//! `force_limit` over the rest level, a contact not found within the travel or a press that the
//! travel cannot reach ends the experiment by a retract, and the outcome says why.

#include <cstdint>
#include <string_view>

#include "grindforce/core/random.hpp"
#include "grindforce/identify/identification_data.hpp"
#include "grindforce/sim/scenario.hpp"

namespace grindforce::identify {

//! The experiment's parameters.
struct ExperimentParams {
  double amplitude{5e-4};        //!< free-space step and largest contact excitation [m]; 1e-6..5e-3
  double travel_limit{0.025};    //!< farthest any command goes from the start, either way [m]; > amplitude, <= 0.5
  double approach_speed{0.005};  //!< speed of the guarded approach and the press [m/s]; 1e-5..0.1
  double retract_speed{0.01};    //!< speed of the retract [m/s]; 1e-4..0.5
  //! speed of the contact excitation's moves between its levels [m/s]; 1e-4..0.1: the contact's
  //! damping pushes c_e times it (1.2 N at 30 N*s/m), which a step would make unbounded
  double excitation_speed{0.04};
  double contact_threshold{0.2};  //!< force over the rest level that is contact [N]; > 0
  double contact_force{1.0};      //!< force over the rest level the press holds in contact [N]; > threshold
  double force_limit{3.0};        //!< force over the rest level that aborts [N]; > contact_force
  double rest_time{0.5};          //!< the sensor at rest [s]; 0.05..60
  double free_time{2.0};          //!< free-space excitation [s]; 0.1..600
  double contact_time{3.0};       //!< excitation in contact [s]; 0.1..600
  double settle_time{0.2};        //!< held after each move ends (press, retract) [s]; 0..10
  //! x0 held after the free-space PRBS, before the approach [s]; 0..10: on an arm the tool's mass
  //! pushes the sensor at each step, a force the approach would take for contact (identify CONFIG
  //! holds settle_time)
  double free_settle_time{0.0};
  //! the approach reaches its speed over this long [s]; 0..10 (0: at once): a tool's mass beyond the
  //! sensor, accelerated at once behind a slow loop, pushes the sensor past the contact threshold
  //! (0.87 kg to 5 mm/s behind a 10 Hz loop: about 0.3 N; over 0.1 s, 0.04 N) (identify CONFIG: 0.1 s)
  double approach_ramp_time{0.0};
  std::uint64_t seed{1};  //!< seed of the PRBS levels' hold times

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "identify") const;
};

//! How an experiment ended.
enum class ExperimentOutcome : std::uint8_t {
  running,       //!< not finished
  completed,     //!< every phase ran
  no_contact,    //!< the approach reached the travel limit without contact; retracted
  travel_limit,  //!< the press reached the travel limit below contact_force; retracted
  force_limit,   //!< the force went above force_limit; retracted
};

//! What the outcome means, in a sentence for a log.
std::string_view outcome_text(ExperimentOutcome outcome) noexcept;

//! One sample's command.
struct ExperimentCommand {
  double x_command{0.0};     //!< the position to command [m]
  Phase phase{Phase::rest};  //!< the phase the sample belongs to
  bool done{false};          //!< the experiment has ended (retracted and settled): stop commanding
};

//! The experiment as a state machine: step() once per sample with the robot's reported position
//! and the sensor's force, command what it returns. Real-time safe after configure(): step()
//! allocates nothing, takes no lock and does no I/O.
class IdentificationExperiment {
 public:
  //! Validates the parameters and starts at the rest phase, x0 = `x_start` [m]; throws on bad ones.
  void configure(const ExperimentParams& params, double sample_time, double x_start);
  //! The command for this sample from the force measured at it [N] (the rest level is learnt in
  //! the rest phase).
  ExperimentCommand step(double f_measured) noexcept;
  //! How it stands or ended.
  ExperimentOutcome outcome() const noexcept { return outcome_; }
  //! The force's mean over the rest phase [N] (0 before it ends).
  double rest_level() const noexcept { return rest_mean_; }
  //! The command's largest distance from x0 so far [m].
  double max_travel() const noexcept { return max_travel_; }

 private:
  double next_prbs(double level_a, double level_b) noexcept;
  ExperimentCommand retract(ExperimentOutcome why) noexcept;

  ExperimentParams p_{};
  double ts_{0.001};
  double x0_{0.0};
  double x_{0.0};  // the last command [m]
  Phase phase_{Phase::rest};
  ExperimentOutcome outcome_{ExperimentOutcome::running};
  std::uint64_t k_{0};  // samples in the current phase
  // the rest level: running mean and sum of squares (Welford)
  std::uint64_t rest_n_{0};
  double rest_mean_{0.0};
  double rest_m2_{0.0};
  // the PRBS: the level, samples left at it
  RandomEngine rng_{};
  bool prbs_high_{false};
  std::uint64_t prbs_left_{0};
  // the contact: where it was touched and where the press holds
  bool pressing_{true};
  double x_touch_{0.0};
  double x_press_{0.0};
  double contact_amplitude_{0.0};
  bool settling_{false};
  double max_travel_{0.0};
};

//! A configured experiment (IdentificationExperiment::configure): the command sequence of each
//! phase from `params`, for a loop of period `sample_time` [s] starting at `x_start` [m].
IdentificationExperiment identification_experiment(const ExperimentParams& params, double sample_time, double x_start);

//! The experiment on the simulator's own 1-D plant of `scenario` (the plant table's, with its
//! tool mass, and sim::ForceSensor, in sim::Simulation's order: contact at x(k), its measurement,
//! the command, the robot's step), recorded with its phases; at most `max_duration` [s]. Throws
//! std::invalid_argument for a scenario that is not a 1-D plant.
IdentificationData simulate_experiment(const sim::Scenario& scenario, const ExperimentParams& params,
                                       double max_duration = 120.0, ExperimentOutcome* outcome = nullptr);

}  // namespace grindforce::identify
