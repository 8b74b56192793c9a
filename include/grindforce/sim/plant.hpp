#pragma once
//! \file plant.hpp
//! \brief The plant interface and the plant table: every simulated plant behind one interface, and
//! one row per plant that its consumers (scenario reader, simulation, sim-server, tune, Python,
//! stability) read instead of comparing against a particular plant.
//!
//! Adding a plant: its files (a Plant, its parameters, its maker), one enumerator and one row here,
//! one reader section in scenario.cpp, its sources in CMake (docs/control-law.md, "Adding a plant").

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "grindforce/core/gravity_compensation.hpp"
#include "grindforce/core/gravity_identification.hpp"
#include "grindforce/core/stability.hpp"

namespace grindforce::sim {

struct Scenario;
struct PlantParams;
struct Trace;

//! Which plant a scenario runs on (`plant.model`).
enum class PlantKind : std::uint8_t {
  one_d,  //!< the 1-D plant: position-loop model, spring contact (`plant.model: 1d`, the default)
  panda,  //!< the Panda arm in MuJoCo (`plant.model: panda`), see panda_plant.hpp
  pad,    //!< the 1-D robot pressing a compliant tool pad onto the workpiece (`plant.model: pad`), see pad_plant.hpp
};

//! What a controller last commanded the plant.
struct PlantCommand {
  double x_command{0.0};                                           //!< position along the pressing axis [m]
  bool pose{false};                                                //!< the pose below was commanded
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};               //!< TCP position, base frame [m]
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  //!< TCP orientation, base frame
};

//! What a plant's hardware shows at one sample: what the sensor chain reads and the trace records.
struct PlantReading {
  double f_contact{0.0};  //!< the true contact force on the workpiece [N] (what the metrics measure)
  //! the pressing-positive force the transducer feels along its axis [N]: the force through the
  //! sensor, plus the tool's weight and drift when `sensor.gravity.enabled`
  double f_sensed{0.0};
  //! the transducer's raw 6 axes in {S} [N, N*m] (weight, drift and, on the arm, noise); the sensor
  //! chain streams its x, y and torques when `sensor.gravity.enabled`, its own z always
  Wrench wrench{};
  Eigen::Quaterniond sensor_orientation{Eigen::Quaterniond::Identity()};  //!< {S} in the base frame
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};                      //!< TCP position, base frame [m]
  double x_measured{0.0};  //!< the tool along the pressing axis, pressing-positive, 0 on the surface path [m]
};

//! A simulated plant stepped one control sample at a time. Configure-time code (the makers, the
//! constructors, calibrate()) allocates and may throw; the per-sample members are real-time safe.
class Plant {
 public:
  //! Releases the plant.
  virtual ~Plant() = default;
  //! At rest at the start, time 0; `out` is the reading of sample 0.
  virtual void reset(PlantReading& out) noexcept = 0;
  //! One sample with `command`; `out` is the reading of the next sample, and the return value its
  //! f_sensed (so that a loop keeps it in a register) [N]. A pose command to a plant without poses
  //! moves it along the pressing axis (`command.x_command`).
  virtual double step(const PlantCommand& command, PlantReading& out) noexcept = 0;
  //! The noise-free pressing-axis reading at rest after reset(), before contact (what a tare
  //! averages to) [N].
  virtual double tare() const noexcept = 0;
  //! True when f_sensed carries the transducer's noise already (the sensor chain adds none then).
  virtual bool noisy_reading() const noexcept { return false; }
  //! The sensor's calibration on this hardware (`sensor.gravity.calibration_*`), then reset().
  //! Allocates; throws what identify_gravity() throws.
  virtual GravityIdentification calibrate() = 0;
  //! The TCP pose that x_command [m] along the pressing axis commands at time t [s]; false for a
  //! plant without poses.
  virtual bool command_pose(double t, double x_command, Eigen::Vector3d& p, Eigen::Quaterniond& q) const noexcept;
  //! Sizes what the plant adds to a trace of n samples (the arm's samples); may allocate.
  virtual void begin_trace(Trace& trace, std::size_t n) const;
  //! True when the plant records columns of its own (record() is called only then).
  virtual bool records() const noexcept { return false; }
  //! Records the plant's own columns of sample k after its step.
  virtual void record(Trace& trace, std::size_t k) const noexcept;
  //! Records what the plant adds once a run is over (the arm's torque saturations).
  virtual void end_trace(Trace& trace) const noexcept;
};

//! What a plant is, as its consumers need to know it.
struct PlantTraits {
  PlantKind kind{PlantKind::one_d};  //!< the plant
  std::string_view name;             //!< the scenario's `plant.model:` value
  std::string_view title;            //!< a few words for messages ("the 1-D plant has no pose")
  //! a robot arm: joints in the trace (joints.csv), TCP poses (`robot.command: pose`), the sensor's
  //! calibration on the simulated hardware (`sim_server.calibration_out`)
  bool arm{false};
  //! its robot is `plant.robot`'s position loop, so tune varies that loop's delay
  bool position_loop{false};
  int tune_evaluations{1500};  //!< tune's default budget of evaluations on this plant
  //! builds the plant of a scenario (already validated); throws std::invalid_argument
  std::unique_ptr<Plant> (*make)(const Scenario& scenario){nullptr};
  //! the loop the stability analysis sees, from `loop` built of the 1-D contact and the sensor
  //! (nullptr: that loop as it is)
  void (*loop)(const PlantParams& plant, LoopPlant& loop){nullptr};
};

//! Builds the 1-D plant (one_d_plant.cpp).
std::unique_ptr<Plant> make_one_d_plant(const Scenario& scenario);
//! Builds the Panda plant (panda_plant.cpp; without MuJoCo, throws std::invalid_argument).
std::unique_ptr<Plant> make_panda_plant(const Scenario& scenario);
//! Builds the tool-pad plant (pad_plant.cpp).
std::unique_ptr<Plant> make_pad_plant(const Scenario& scenario);
//! The tool-pad plant's loop for the stability analysis: the pad in series with the contact (pad_plant.cpp).
void pad_loop(const PlantParams& plant, LoopPlant& loop);

//! Every plant, in enumerator order.
inline constexpr std::array<PlantTraits, 3> kPlants{{
    {PlantKind::one_d, "1d", "1-D plant", false, true, 1500, &make_one_d_plant, nullptr},
    {PlantKind::panda, "panda", "Panda arm", true, false, 200, &make_panda_plant, nullptr},
    {PlantKind::pad, "pad", "tool-pad plant", false, true, 1500, &make_pad_plant, &pad_loop},
}};

//! The table's entry of `kind`.
constexpr const PlantTraits& plant_traits(PlantKind kind) noexcept {
  switch (kind) {
    case PlantKind::one_d: return kPlants[0];
    case PlantKind::panda: return kPlants[1];
    case PlantKind::pad: return kPlants[2];
  }
  return kPlants[0];  // unreachable for a valid enumerator
}

//! The plant called `name`, or std::nullopt.
constexpr std::optional<PlantKind> plant_from_name(std::string_view name) noexcept {
  for (const PlantTraits& t : kPlants)
    if (t.name == name) return t.kind;
  return std::nullopt;
}

//! The plant of a scenario, built by its row's maker.
std::unique_ptr<Plant> make_plant(const Scenario& scenario);

}  // namespace grindforce::sim
