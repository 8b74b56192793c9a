#pragma once
//! \file realtime.hpp
//! \brief Real-time setup of the loop's thread: SCHED_FIFO and locked memory.

#include <string>

namespace grindforce::runtime {

//! Result of asking for real-time scheduling.
struct RealtimeResult {
  bool scheduling{false};     //!< SCHED_FIFO granted
  bool memory_locked{false};  //!< mlockall succeeded
  std::string warning;        //!< what was not permitted, empty when all was
};

//! Tries SCHED_FIFO at `priority` for the calling thread and mlockall(MCL_CURRENT | MCL_FUTURE).
RealtimeResult enable_realtime(int priority) noexcept;

}  // namespace grindforce::runtime
