#pragma once
//! \file sensor_link.hpp
//! \brief The force sensor as the runtime sees it: a small interface and its two UDP adapters.
//!
//! A SensorLink owns its socket, connected to the configured sensor (the kernel drops datagrams
//! from anywhere else). poll() takes every waiting datagram and keeps the newest sample by sequence
//! number: a record older than (or equal to) one already used is late (reordered or duplicated)
//! and not used, a jump forward counts the records skipped as lost. Every record a poll decoded,
//! late ones included, is kept for the poll (polled()), so the supervisor can check each one, not
//! only the newest. Adapters:
//! - GrindforceSensorLink: the grindforce wrench stream (protocol.hpp), pushed by the sensor;
//! - AtiRdtSensorLink: ATI Net F/T RDT (ati_rdt.hpp): start() sends the "start high-speed real-time
//!   streaming" request (sample count 0: forever), records arrive in counts and are divided by the
//!   configured counts per force and per torque; `rdt_sequence` is the sequence; a nonzero
//!   status word is a sensor error. stop() sends the stop request.
//! poll() is real-time safe: no allocation, no lock, no blocking call.

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! One wrench sample from the sensor.
struct WrenchSample {
  std::uint32_t sequence{0};       //!< the sensor's record counter
  bool error{false};               //!< the sensor reported an error (a nonzero status word)
  std::array<double, 6> wrench{};  //!< fx fy fz [N], tx ty tz [N*m], in the sensor's frame {S}
};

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

//! The sensor side of the loop.
class SensorLink : public Link {
 public:
  //! Closes the socket.
  virtual ~SensorLink() = default;
  //! Asks the sensor to stream (setup, not real-time; start-up repeats it every 100 ms until the
  //! first sample, as a request can be lost); a no-op for a sensor that pushes.
  virtual void start() noexcept {}
  //! Asks the sensor to stop streaming; a no-op for a sensor that pushes.
  virtual void stop() noexcept {}
  //! Takes every waiting datagram. True when a newer sample arrived, then in `out`; `gap` is the
  //! largest run of records skipped before one of this poll's samples (0 when none).
  virtual bool poll(WrenchSample& out, std::uint32_t& gap) noexcept = 0;
  //! Every record the last poll decoded from the sensor, in arrival order (late ones included).
  std::span<const WrenchSample> polled() const noexcept { return {batch_.data(), batch_size_}; }

 protected:
  //! Starts a poll's batch.
  void begin_batch() noexcept { batch_size_ = 0; }
  //! Keeps a decoded record for the poll's checks.
  void keep(const WrenchSample& s) noexcept {
    if (batch_size_ < batch_.size()) batch_[batch_size_++] = s;
  }

 private:
  std::array<WrenchSample, kMaxRecordsPerPoll> batch_{};
  std::size_t batch_size_{0};
};

//! The grindforce wrench stream (72-byte records, protocol.hpp).
class GrindforceSensorLink final : public SensorLink {
 public:
  //! Takes the bound socket and the sensor's address.
  GrindforceSensorLink(UdpSocket socket, const sockaddr_in& sensor);
  bool poll(WrenchSample& out, std::uint32_t& gap) noexcept override;

 private:
  UdpSocket socket_;
  sockaddr_in sensor_{};
};

//! ATI Net F/T over RDT (8-byte requests, 36-byte big-endian records in counts, ati_rdt.hpp).
class AtiRdtSensorLink final : public SensorLink {
 public:
  //! Takes the bound socket, the sensor's address and its counts per N and per N*m (both > 0).
  AtiRdtSensorLink(UdpSocket socket, const sockaddr_in& sensor, double counts_per_force, double counts_per_torque);
  //! Sends the start-streaming request (RDT command 2, sample count 0).
  void start() noexcept override;
  //! Sends the stop request (RDT command 0).
  void stop() noexcept override;
  bool poll(WrenchSample& out, std::uint32_t& gap) noexcept override;

 private:
  UdpSocket socket_;
  sockaddr_in sensor_{};
  double counts_per_force_{1e6};
  double counts_per_torque_{1e6};
};

//! The adapter `config.protocol` names, on a socket bound to `config.local`; throws on a bind failure.
std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config);
//! The adapter `config.protocol` names, on `socket` (already bound), talking to `config.remote`.
std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config, UdpSocket socket);

}  // namespace grindforce::runtime
