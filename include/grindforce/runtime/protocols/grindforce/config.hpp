#pragma once
//! \file config.hpp
//! \brief The grindforce protocols' rows of the protocol table (protocols.hpp); they have no
//! config block of their own.

#include "grindforce/runtime/protocols.hpp"

namespace grindforce::runtime {

//! The grindforce wrench stream's row: `grindforce`.
const SensorProtocolInfo& grindforce_sensor_row() noexcept;
//! The grindforce robot protocol's row: `grindforce`, axis or pose commands.
const RobotProtocolInfo& grindforce_robot_row() noexcept;

}  // namespace grindforce::runtime
