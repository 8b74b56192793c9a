#pragma once
//! \file sensor_link.hpp
//! \brief The force sensor as the runtime sees it: the interface each protocol's sensor link
//! (protocols/<name>/link.hpp) implements. poll() keeps the newest sample by sequence number and
//! every record it decoded (polled()); it is real-time safe: no allocation, no lock, no blocking call.

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/link.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::runtime {

//! One wrench sample from the sensor.
struct WrenchSample {
  std::uint32_t sequence{0};       //!< the sensor's record counter
  bool error{false};               //!< the sensor reported an error (a nonzero status word)
  std::array<double, 6> wrench{};  //!< fx fy fz [N], tx ty tz [N*m], in the sensor's frame {S}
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

//! The adapter `config.protocol` names, on a socket bound to `config.local`; throws on a bind failure.
std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config);
//! The adapter `config.protocol` names, on `socket` (already bound), talking to `config.remote`.
std::unique_ptr<SensorLink> make_sensor_link(const SensorLinkConfig& config, UdpSocket socket);

}  // namespace grindforce::runtime
