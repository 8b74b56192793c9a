#pragma once
//! \file panda_compiled_model.hpp
//! \brief The arm's MJCF for the built-in scenarios' physics step, compiled by MuJoCo at build time.
//!
//! MuJoCo parses and compiles the arm's MJCF in 1.3 to 1.8 ms at a process's start (0.3 ms once its
//! code is warm), and loads the same model from its binary format (MJB) in about 0.3 ms. The build
//! compiles the MJCF of the default tool at kCompiledPandaTimestep once, with the MuJoCo it links,
//! and keeps the text and the MJB in the library. PandaArm loads the MJB where the MJCF it would
//! compile is that very text and MuJoCo is the version that compiled it, and compiles its MJCF
//! otherwise: the model is the same, byte for byte, either way (tests/sim/test_panda.cpp compares).

#include <cstddef>
#include <span>
#include <string_view>

namespace grindforce::sim {

//! The physics step the compiled model is for: the built-in arm scenarios' 1 ms sample in two
//! substeps [s].
inline constexpr double kCompiledPandaTimestep = 0.0005;

//! The MJCF text the build compiled, its MJB and the MuJoCo version that compiled it.
struct CompiledPandaModel {
  std::string_view mjcf;               //!< panda_mjcf(PandaToolParams{}, kCompiledPandaTimestep, panda_joint_damping())
  std::span<const unsigned char> mjb;  //!< the compiled model as mj_saveModel wrote it
  int mujoco_version{0};               //!< mj_version() of the MuJoCo that compiled it
};

//! The model the build compiled (in builds with MuJoCo).
const CompiledPandaModel& compiled_panda_model() noexcept;

}  // namespace grindforce::sim
