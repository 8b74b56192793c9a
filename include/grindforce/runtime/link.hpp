#pragma once
//! \file link.hpp
//! \brief What every link shares: the packet counts and the sequence bookkeeping of the records it uses.

#include <cstddef>
#include <cstdint>

#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! Packet counts of one link.
struct LinkCounters {
  std::uint64_t received{0};   //!< records accepted
  std::uint64_t lost{0};       //!< records skipped by the sequence
  std::uint64_t late{0};       //!< records older than one already used (reordered, duplicated)
  std::uint64_t malformed{0};  //!< datagrams the decoder rejected (or too long for any record)
  std::uint64_t foreign{0};    //!< datagrams from a source other than the peer
};

//! Most records one poll keeps for the checks (as many as a poll takes).
//! The largest jump ahead of a record's sequence that is taken as records lost (65536: a minute of a
//! 1 kHz stream); a larger one is a corrupted sequence field, counted malformed.
inline constexpr std::uint32_t kMaxSequenceJump = 65536;
inline constexpr std::size_t kMaxRecordsPerPoll = static_cast<std::size_t>(kMaxDatagramsPerPoll);

//! What every link shares: the packet counts and the sequence bookkeeping of the records it uses.
class Link {
 public:
  //! The packet counts so far.
  const LinkCounters& counters() const noexcept { return counters_; }
  //! Forgets the counts (after start-up: what arrived before the run is not the run's); the
  //! sequence is kept, so the run's first record is judged against start-up's last.
  void clear_counters() noexcept {
    counters_ = LinkCounters{};
    sources_ = SourceTally{};
  }
  //! Every datagram so far by source, as the socket delivered it (what a connected socket's kernel
  //! dropped is not seen).
  const SourceTally& sources() const noexcept { return sources_; }

 protected:
  //! Sequence bookkeeping: true when `sequence` is newer than the last one used (then it is); counts
  //! late and lost records, and raises `gap` to the run skipped. A jump ahead of more than
  //! kMaxSequenceJump (no healthy peer's, a corrupted field's) is counted malformed and not used.
  bool accept(std::uint32_t sequence, std::uint32_t& gap) noexcept;
  //! Adds what the socket dropped to the counts (foreign, and too long as malformed).
  void count(const DropCounters& drops) noexcept;

  //! A DropCounters that tallies the sources into sources().
  DropCounters drops() noexcept {
    DropCounters d;
    d.sources = &sources_;
    return d;
  }

  LinkCounters counters_{};  //!< the packet counts
  SourceTally sources_{};    //!< every datagram by source

 private:
  bool have_sequence_{false};
  std::uint32_t last_sequence_{0};
};

}  // namespace grindforce::runtime
