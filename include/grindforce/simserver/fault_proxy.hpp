#pragma once
//! \file fault_proxy.hpp
//! \brief A seeded UDP fault proxy between `run` and the hardware (`grindforce fault-proxy`).
//!
//! The proxy sits on both links (sensor and robot) and forwards every datagram verbatim in both
//! directions, except for the faults it injects at the rates its config sets: random loss, loss
//! bursts (random, or one every so many seconds), delay with jitter (a held datagram, released
//! after a delay drawn uniformly from a range), duplicates, reordering (a datagram held back and
//! sent after the next one of its direction), truncation and corrupted bytes. It speaks no
//! protocol: it knows the four endpoints of each link, the controller's (`run`'s `local`), its own
//! controller-facing one (`run`'s `remote`), its own hardware-facing one (the sim-server's
//! `local`) and the hardware's (the sim-server's `remote`; port 0 takes the source of the
//! hardware's datagrams, as a KUKA RSI robot sends from a port of its own). A controller whose port
//! is 0 likewise gets answers at the source of its last datagram (an ATI RDT client asks from an
//! ephemeral port). Datagrams from anyone else are dropped and counted.
//!
//! Every fault is drawn from one std::mt19937_64 per direction with the distributions of
//! grindforce/core/random.hpp, a fixed number of draws per datagram, so a seed gives the same fault
//! for the same datagram index of a direction on every platform (the periodic bursts follow the
//! clock). Each fault kind is counted per direction; the counters are atomics that another thread
//! may read while the proxy runs. The forwarding loop allocates nothing: delayed and held datagrams
//! wait in a ring preallocated at construction, and events (each injected fault, each silence of a
//! direction and each stall of the proxy's own loop) go to a preallocated log.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "grindforce/core/random.hpp"
#include "grindforce/runtime/udp.hpp"

namespace grindforce::simserver {

//! The faults injected on one direction of a link; every probability is per datagram, in [0, 1].
struct FaultRates {
  double loss{0.0};                   //!< probability a datagram is dropped
  double burst_probability{0.0};      //!< probability a burst of loss starts at a datagram
  double burst_every{0.0};            //!< a burst starts this often [s]; 0: no periodic bursts
  std::uint32_t burst_length{10};     //!< datagrams each burst drops in a row, 1..1000000
  double delay{0.0};                  //!< probability a datagram is held
  double delay_ms{2.0};               //!< mean hold [ms], 0..1000
  double jitter_ms{0.0};              //!< the hold is uniform in delay_ms +- jitter_ms, at least 0 [ms], 0..1000
  double duplicate{0.0};              //!< probability a datagram is sent twice
  double reorder{0.0};                //!< probability a datagram is held back and sent after the next one
  double reorder_hold_ms{20.0};       //!< longest a held-back datagram waits for the next [ms], 0.01..1000
  double truncate{0.0};               //!< probability a datagram is cut to a length in 0..its length-1
  double corrupt{0.0};                //!< probability one byte of a datagram is changed (xor a nonzero value)
  std::uint32_t corrupt_first{0};     //!< the first byte offset corruption may hit
  std::uint32_t corrupt_last{65535};  //!< the last byte offset it may hit (clipped to the datagram)

  //! Throws std::invalid_argument naming `prefix` + the field, the value and its range.
  void validate(const std::string& prefix) const;
  //! True when no fault is configured (the direction forwards everything as it comes).
  bool none() const noexcept;
};

//! What happens to one datagram.
struct FaultAction {
  bool lost{false};             //!< dropped by the random loss
  bool burst{false};            //!< dropped by a burst
  bool burst_started{false};    //!< this datagram started the burst
  std::int64_t delay_ns{0};     //!< held this long before it is sent; 0: at once
  bool duplicate{false};        //!< sent twice
  bool reorder{false};          //!< held back until the next datagram of its direction is sent
  std::size_t size{0};          //!< the length sent (less than the received one when truncated)
  bool truncated{false};        //!< cut to `size`
  std::size_t corrupt_at{0};    //!< the byte changed, when `corrupted`
  std::uint8_t corrupt_xor{0};  //!< what it is xored with (nonzero)
  bool corrupted{false};        //!< one byte changed
};

//! The seeded fault decisions of one direction: pure, no sockets (testable on its own).
class FaultInjector {
 public:
  //! Draws faults at `rates` (validated) from an engine seeded with `seed`.
  FaultInjector(const FaultRates& rates, std::uint64_t seed);
  //! The fault for the next datagram of `size` bytes arriving at `now_ns`; eleven draws whatever
  //! the outcome; real-time safe. A dropped datagram is neither delayed, duplicated, reordered,
  //! truncated nor corrupted; a delayed one is not reordered.
  FaultAction next(std::size_t size, std::int64_t now_ns) noexcept;
  //! The rates.
  const FaultRates& rates() const noexcept { return rates_; }

 private:
  FaultRates rates_;
  RandomEngine rng_;
  std::uint32_t burst_left_{0};
  std::int64_t next_periodic_ns_{-1};
};

//! What one direction of a link saw and did.
struct FaultCounts {
  std::uint64_t received{0};           //!< datagrams taken from the peer
  std::uint64_t forwarded{0};          //!< datagrams sent on (duplicates included)
  std::uint64_t lost{0};               //!< dropped by the random loss
  std::uint64_t bursts{0};             //!< bursts started
  std::uint64_t burst_lost{0};         //!< dropped by bursts
  std::uint64_t delayed{0};            //!< held for a delay
  std::uint64_t duplicated{0};         //!< sent twice
  std::uint64_t reordered{0};          //!< sent after the next datagram (swapped)
  std::uint64_t reorder_expired{0};    //!< held back, but no next one came within reorder_hold_ms
  std::uint64_t truncated{0};          //!< cut short
  std::uint64_t corrupted{0};          //!< one byte changed
  std::uint64_t foreign{0};            //!< from a source other than the peer, dropped
  std::uint64_t unroutable{0};         //!< dropped: the far peer's port was not learned yet
  std::uint64_t ring_full{0};          //!< to be held but the ring was full: sent at once, unfaulted
  std::uint64_t send_failed{0};        //!< the kernel refused a send
  std::int64_t longest_silence_ns{0};  //!< the longest time between two datagrams received [ns]
};

//! The four directions.
enum class Direction : std::uint8_t {
  sensor_to_controller,  //!< the sensor's records (and RDT answers) to `run`
  sensor_to_hardware,    //!< `run`'s requests to the sensor (ATI RDT)
  robot_to_controller,   //!< the robot's state (or RSI message) to `run`
  robot_to_hardware,     //!< `run`'s commands (or RSI answers) to the robot
};
//! "sensor.to_controller" and so on.
const char* to_string(Direction d) noexcept;
//! The number of directions.
inline constexpr std::size_t kDirections = 4;

//! One link's four endpoints and the faults of its two directions.
struct ProxyLinkConfig {
  runtime::Endpoint controller{"127.0.0.1", 0};       //!< `run`'s `local`; port 0: the source of its datagrams
  runtime::Endpoint controller_side{"127.0.0.1", 0};  //!< the proxy binds it: `run`'s `remote`
  runtime::Endpoint hardware_side{"127.0.0.1", 0};    //!< the proxy binds it: the sim-server's `local`
  runtime::Endpoint hardware{"127.0.0.1", 0};         //!< the sim-server's `remote`; port 0: learned from its datagrams
  FaultRates to_controller{};                         //!< faults on what the hardware sends
  FaultRates to_hardware{};                           //!< faults on what the controller sends
};

//! Everything the proxy reads (`grindforce fault-proxy CONFIG`, docs/runtime.md "Network faults").
struct FaultProxyConfig {
  std::uint64_t seed{1};         //!< seeds the four directions' engines
  double duration{0.0};          //!< stop after this long [s]; 0: until stopped
  int priority{0};               //!< SCHED_FIFO priority of the forwarding thread, 1..99; 0: not real-time
  double silence_ms{10.0};       //!< a direction silent this long is logged as a silence [ms], 0.1..10000
  double stall_ms{5.0};          //!< a loop iteration this long is logged as a stall of the proxy [ms], 0.1..10000
  std::size_t ring_slots{1024};  //!< delayed or held datagrams waiting at once, 1..65536
  std::size_t event_capacity{1u << 20};  //!< events logged before the log is full (then counted), 0..2^24
  ProxyLinkConfig sensor{};              //!< the force sensor's link
  ProxyLinkConfig robot{};               //!< the robot's link
};

//! Reads the proxy's config from YAML text (`source` names it in errors): unknown keys, keys given
//! twice and values out of range throw std::invalid_argument naming the key, the value and the range.
//! A top-level `faults:` map is the default of all four directions; `sensor.to_controller` and the
//! other three override it key by key.
FaultProxyConfig parse_fault_proxy_config(const std::string& yaml, const std::string& source);
//! Loads it from a file (a regular file of at most 1 MiB).
FaultProxyConfig load_fault_proxy_config(const std::string& path);

//! One logged event.
struct ProxyEvent {
  //! What happened.
  enum class Kind : std::uint8_t {
    lost,            //!< a datagram dropped by the random loss
    burst,           //!< a burst started (value: its length in datagrams)
    delayed,         //!< a datagram held (value: the delay [ns])
    duplicated,      //!< a datagram sent twice
    reordered,       //!< a datagram held back for the next
    truncated,       //!< a datagram cut (value: the length sent)
    corrupted,       //!< a byte changed (value: its offset)
    silence,         //!< a direction received nothing for a while (value: how long [ns]; logged at its end)
    stall,           //!< the proxy's loop did not run for a while (value: how long [ns])
    first_datagram,  //!< the direction's first datagram
  };
  std::int64_t time_ns{0};                               //!< CLOCK_MONOTONIC [ns]
  Kind kind{Kind::lost};                                 //!< what
  Direction direction{Direction::sensor_to_controller};  //!< where (stall: none in particular, the first)
  std::int64_t value{0};                                 //!< see Kind
};
//! "lost", "burst", ...
const char* to_string(ProxyEvent::Kind k) noexcept;

//! The proxy: four bound sockets and the forwarding loop.
class FaultProxy {
 public:
  //! Binds the four sockets (`controller_side` and `hardware_side` of both links; a port 0 gets an
  //! ephemeral one, see port()) and preallocates the ring and the log; throws on a bind failure or a
  //! bad config.
  explicit FaultProxy(const FaultProxyConfig& config);
  //! Closes the sockets.
  ~FaultProxy();
  //! Not copyable.
  FaultProxy(const FaultProxy&) = delete;
  //! Not assignable.
  FaultProxy& operator=(const FaultProxy&) = delete;
  //! Forwards until `stop` is set or the config's duration has passed (SCHED_FIFO when
  //! `priority` is set: a warning is returned when refused, empty otherwise).
  std::string run(const std::atomic<bool>* stop = nullptr);
  //! One pass: takes every waiting datagram, sends what is due; waits at most `wait_ns` for a
  //! datagram or the next release when nothing is due. Real-time safe (no allocation).
  void poll(std::int64_t wait_ns) noexcept;
  //! The bound port of the controller-facing socket of the sensor link (false) or the robot link (true).
  std::uint16_t controller_port(bool robot) const noexcept;
  //! The bound port of the hardware-facing socket of the sensor link (false) or the robot link (true).
  std::uint16_t hardware_port(bool robot) const noexcept;
  //! A snapshot of one direction's counts (safe from another thread while run() runs).
  FaultCounts counts(Direction d) const noexcept;
  //! The events logged so far (call when run() has returned).
  std::span<const ProxyEvent> events() const noexcept { return {events_.data(), events_size_}; }
  //! Events that did not fit the log.
  std::uint64_t events_dropped() const noexcept { return events_dropped_; }
  //! The counts of every direction as a JSON object (after run()).
  std::string counts_json() const;
  //! The events as CSV: `time_ns,direction,kind,value` (after run()).
  std::string events_csv() const;
  //! The config.
  const FaultProxyConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  FaultProxyConfig config_;
  std::unique_ptr<Impl> impl_;
  std::vector<ProxyEvent> events_;
  std::size_t events_size_{0};
  std::uint64_t events_dropped_{0};
};

}  // namespace grindforce::simserver
