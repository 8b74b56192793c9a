#include "grindforce/runtime/link.hpp"

namespace grindforce::runtime {

bool Link::accept(std::uint32_t sequence, std::uint32_t& gap) noexcept {
  // newer ones are used, older or repeated ones are late; wrap-around by signed difference
  const auto ahead = static_cast<std::int32_t>(sequence - last_sequence_);
  if (have_sequence_ && ahead <= 0) {
    ++counters_.late;
    return false;
  }
  // a jump no healthy peer makes (a corrupted sequence field) is malformed, so one bad byte cannot
  // push the sequence far ahead and make every good record after it late
  if (have_sequence_ && static_cast<std::uint32_t>(ahead) > kMaxSequenceJump) {
    ++counters_.malformed;
    return false;
  }
  const std::uint32_t skipped = have_sequence_ ? static_cast<std::uint32_t>(ahead) - 1 : 0;
  counters_.lost += skipped;
  if (skipped > gap) gap = skipped;
  have_sequence_ = true;
  last_sequence_ = sequence;
  ++counters_.received;
  return true;
}

void Link::count(const DropCounters& drops) noexcept {
  counters_.foreign += drops.foreign;
  counters_.malformed += drops.oversize;
}

}  // namespace grindforce::runtime
