#pragma once
//! \file scenario_names.hpp
//! \brief The names a scenario gives the simulator's choice lists (`plant.robot.model`, the surface's
//! profile, the disturbance's kind, the sensor's model, the gravity correction), read and written
//! through one table each.

#include "grindforce/io/key_reader.hpp"
#include "grindforce/sim/environment.hpp"
#include "grindforce/sim/force_sensor.hpp"
#include "grindforce/sim/position_loop.hpp"
#include "grindforce/sim/sensor_gravity.hpp"

namespace grindforce::sim {

//! `plant.robot.model`: the robot's position loop.
inline constexpr io::NameTable<PositionLoopKind, 2> kPositionLoopNames{{
    {"ideal", PositionLoopKind::ideal},
    {"second_order", PositionLoopKind::second_order},
}};

//! `plant.environment.surface.profile`: the workpiece's surface.
inline constexpr io::NameTable<SurfaceProfile, 4> kSurfaceProfileNames{{
    {"flat", SurfaceProfile::flat},
    {"slope", SurfaceProfile::slope},
    {"arc", SurfaceProfile::arc},
    {"sinusoid", SurfaceProfile::sinusoid},
}};

//! `plant.environment.disturbance.kind`: the change of the contact stiffness over time.
inline constexpr io::NameTable<DisturbanceKind, 3> kDisturbanceNames{{
    {"none", DisturbanceKind::none},
    {"step", DisturbanceKind::step},
    {"sinusoid", DisturbanceKind::sinusoid},
}};

//! `sensor.model`: the simulated force sensor.
inline constexpr io::NameTable<SensorModelKind, 2> kSensorModelNames{{
    {"ideal", SensorModelKind::ideal},
    {"realistic", SensorModelKind::realistic},
}};

//! `sensor.gravity.compensation`: what the sensor chain corrects of the tool's weight and drift.
inline constexpr io::NameTable<GravityCorrection, 3> kGravityCorrectionNames{{
    {"none", GravityCorrection::none},
    {"tare", GravityCorrection::tare},
    {"identified", GravityCorrection::identified},
}};

}  // namespace grindforce::sim
