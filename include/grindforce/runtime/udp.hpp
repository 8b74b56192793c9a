#pragma once
//! \file udp.hpp
//! \brief A non-blocking IPv4 UDP socket: the runtime's only network I/O.

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace grindforce::runtime {

//! An IPv4 address and port.
struct Endpoint {
  std::string address{"127.0.0.1"};  //!< dotted IPv4 address
  std::uint16_t port{0};             //!< port; 0 lets bind choose one

  //! Parses "A.B.C.D:PORT"; throws std::invalid_argument on anything else.
  static Endpoint parse(const std::string& text);
  //! The socket address; throws std::invalid_argument when the address is not IPv4.
  sockaddr_in to_sockaddr() const;
};

//! True when two socket addresses are the same address and port.
bool same_peer(const sockaddr_in& a, const sockaddr_in& b) noexcept;

//! A bound, non-blocking UDP socket. send_to() and receive() never block, allocate or throw.
class UdpSocket {
 public:
  //! Opens and binds to `local`; throws std::runtime_error naming the endpoint on failure.
  explicit UdpSocket(const Endpoint& local);
  //! Closes the socket.
  ~UdpSocket();
  //! Moves the socket.
  UdpSocket(UdpSocket&& other) noexcept;
  //! Not copyable.
  UdpSocket(const UdpSocket&) = delete;
  //! Not assignable.
  UdpSocket& operator=(const UdpSocket&) = delete;
  //! Sends one datagram; false when the kernel did not take it.
  bool send_to(std::span<const std::uint8_t> bytes, const sockaddr_in& to) noexcept;
  //! Receives one waiting datagram into `buffer`; returns its true length (which may exceed the
  //! buffer: the rest is cut off), or -1 when none is waiting. `from` is its source.
  long receive(std::span<std::uint8_t> buffer, sockaddr_in& from) noexcept;
  //! The bound port.
  std::uint16_t local_port() const noexcept { return port_; }

 private:
  int fd_{-1};
  std::uint16_t port_{0};
};

//! What receive_from() dropped.
struct DropCounters {
  std::uint64_t foreign{0};   //!< datagrams from a source other than the peer
  std::uint64_t oversize{0};  //!< datagrams longer than the buffer (no record of ours)
};

//! Most datagrams one receive_from() call takes: a flood cannot stretch a cycle without bound (the
//! rest wait in the socket for the next cycle, or overflow the kernel's buffer).
inline constexpr int kMaxDatagramsPerPoll = 64;

//! Receives the waiting datagrams on `socket`, at most kMaxDatagramsPerPoll: those from `peer`
//! that fit `buffer` are handed to `on_datagram(std::span<const std::uint8_t>)`, the others are
//! counted in `drops`. Never blocks; allocates nothing itself.
template <class OnDatagram>
void receive_from(UdpSocket& socket, const sockaddr_in& peer, std::span<std::uint8_t> buffer, DropCounters& drops,
                  OnDatagram&& on_datagram) noexcept {
  sockaddr_in from{};
  for (int taken = 0; taken < kMaxDatagramsPerPoll; ++taken) {
    const long n = socket.receive(buffer, from);
    if (n < 0) return;
    // only the configured peer may talk to us
    if (!same_peer(from, peer)) {
      ++drops.foreign;
      continue;
    }
    // a datagram longer than the buffer was cut off by the kernel
    if (n > static_cast<long>(buffer.size())) {
      ++drops.oversize;
      continue;
    }
    on_datagram(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
  }
}

}  // namespace grindforce::runtime
