#pragma once
//! \file pad_plant.hpp
//! \brief The tool-pad plant's parameters (`plant.model: pad`): the 1-D robot pressing a compliant
//! tool pad (stiffness, damping, a small mass at its face) in series with the Kelvin–Voigt workpiece;
//! the sensor, between the tool and the pad, reads the force in the pad. Physics in
//! docs/control-law.md ("The tool-pad plant"); the plant is built through the table (plant.hpp).

#include <array>
#include <string_view>

#include "grindforce/core/physical_ranges.hpp"

namespace grindforce::sim {

//! Parameters of the tool pad (`plant.pad.*`).
struct PadPlantParams {
  double stiffness{300.0};  //!< the pad's stiffness k_pad [N/m]; 1..1e9
  double damping{3.5};      //!< the pad's damping c_pad [N*s/m]; 0..1e5
  double mass{0.01};        //!< the mass of the pad's face, m_pad [kg]; 1e-6..10
  int substeps{10};         //!< integration steps of the pad per control sample; 1..1000

  //! Throws std::invalid_argument naming `prefix.field`, the value and the allowed range.
  void validate(std::string_view prefix = "plant.pad") const;
};

//! The schema of `plant.pad.*`: what validate() checks and docs/parameters.md lists.
inline constexpr std::array<ranges::Field<PadPlantParams>, 4> kPadParameters{{
    {{"stiffness", "N/m", ranges::within(ranges::kStiffness), "the pad's stiffness k_pad", "pad"},
     &PadPlantParams::stiffness},
    {{"damping", "N*s/m", ranges::within(ranges::kContactDamping), "the pad's damping c_pad", "pad"},
     &PadPlantParams::damping},
    {{"mass", "kg", ranges::closed(1e-6, 10.0), "the mass of the pad's face m_pad", "pad"}, &PadPlantParams::mass},
    {{"substeps", "", ranges::closed(1.0, 1000.0), "integration steps of the pad per control sample", "pad"},
     nullptr,
     &PadPlantParams::substeps},
}};

}  // namespace grindforce::sim
