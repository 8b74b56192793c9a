#include "grindforce/simserver/fault_proxy.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "grindforce/io/key_reader.hpp"
#include "grindforce/runtime/clock.hpp"
#include "grindforce/runtime/config.hpp"
#include "grindforce/runtime/realtime.hpp"

namespace grindforce::simserver {

using runtime::Endpoint;
using runtime::monotonic_ns;

namespace {

// the longest datagram a slot holds (KUKA RSI's limit); a longer one is forwarded at once
constexpr std::size_t kSlotBytes = 2048;
// the longest datagram taken from a socket (UDP's own limit)
constexpr std::size_t kReceiveBytes = 65536;
// the longest the loop waits when nothing is due, so a stop is seen [ns]
constexpr std::int64_t kMaxWaitNs = 2'000'000;
// the largest config file read [bytes]
constexpr std::uintmax_t kMaxConfigBytes = 1u << 20;

// a probability in [0, 1], or throws naming the field
void check_probability(const std::string& name, double p) {
  if (!std::isfinite(p) || p < 0.0 || p > 1.0)
    throw std::invalid_argument(fmt::format("{}: {} is outside [0, 1] (a probability per datagram)", name, p));
}

// a finite number in [lo, hi], or throws naming the field and the unit
void check_range(const std::string& name, double v, double lo, double hi, const char* unit) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument(fmt::format("{}: {} is outside [{}, {}] {}", name, v, lo, hi, unit));
}

// a uniform index in 0..n-1 from a uniform in (0, 1)
std::size_t index_of(double u, std::size_t n) noexcept {
  const auto i = static_cast<std::size_t>(u * static_cast<double>(n));
  return std::min(i, n - 1);
}

// a bound, non-blocking, unconnected UDP socket that sends to any address (the proxy answers on
// both sides, so it filters in user space)
class ProxySocket {
 public:
  // binds `local`; throws naming it on failure
  explicit ProxySocket(const Endpoint& local) {
    const sockaddr_in address = local.to_sockaddr();
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error(fmt::format("fault-proxy: cannot bind {}:{}: {}", local.address, local.port, why));
    }
    sockaddr_in bound{};
    socklen_t size = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &size);
    port_ = ntohs(bound.sin_port);
  }
  ~ProxySocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  ProxySocket(const ProxySocket&) = delete;
  ProxySocket& operator=(const ProxySocket&) = delete;
  // one waiting datagram (its true length, maybe longer than the buffer) or -1
  long receive(std::span<std::uint8_t> buffer, sockaddr_in& from) noexcept {
    socklen_t size = sizeof from;
    const auto n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                              reinterpret_cast<sockaddr*>(&from), &size);
    return n < 0 ? -1 : static_cast<long>(n);
  }
  // sends one datagram; false when the kernel did not take it
  bool send(std::span<const std::uint8_t> bytes, const sockaddr_in& to) noexcept {
    const auto n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to),
                            sizeof to);
    return n == static_cast<long>(bytes.size());
  }
  int fd() const noexcept { return fd_; }
  std::uint16_t port() const noexcept { return port_; }

 private:
  int fd_{-1};
  std::uint16_t port_{0};
};

// the counters of one direction, written by the forwarding thread only, read by any
struct AtomicCounts {
  std::atomic<std::uint64_t> received{0}, forwarded{0}, lost{0}, bursts{0}, burst_lost{0}, delayed{0}, duplicated{0},
      reordered{0}, reorder_expired{0}, truncated{0}, corrupted{0}, foreign{0}, unroutable{0}, ring_full{0},
      send_failed{0};
  std::atomic<std::int64_t> longest_silence_ns{0};
};

// one more on a counter only this thread writes
void bump(std::atomic<std::uint64_t>& c) noexcept {
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

// where a peer is: its address, its port (0 until learned when the config leaves it 0)
struct Peer {
  sockaddr_in address{};
  bool learn{false};
  bool known{false};
};

// a peer from its configured endpoint
Peer peer_of(const Endpoint& e) {
  Peer p;
  p.address = e.to_sockaddr();
  p.learn = e.port == 0;
  p.known = !p.learn;
  return p;
}

// one delayed or held datagram
struct Slot {
  std::int64_t release_ns{0};
  std::uint32_t size{0};
  std::uint8_t copies{1};
  std::uint8_t direction{0};
  bool used{false};
  bool held_for_next{false};
  std::array<std::uint8_t, kSlotBytes> bytes{};
};

// a fault map at `prefix` ("faults.", "sensor.to_controller.") over `r` (the defaults it starts from)
void read_faults(io::KeyReader& in, const std::string& prefix, FaultRates& r) {
  constexpr std::string_view per_datagram = "(a probability per datagram)";
  r.loss = in.number(prefix + "loss", r.loss, 0.0, 1.0, per_datagram);
  r.burst_probability = in.number(prefix + "burst_probability", r.burst_probability, 0.0, 1.0, per_datagram);
  r.burst_every = in.number(prefix + "burst_every", r.burst_every, 0.0, 86400.0, "[s] (0: no periodic bursts)");
  const long long burst_length = in.integer(prefix + "burst_length", r.burst_length, 1, 1000000);
  r.burst_length = static_cast<decltype(r.burst_length)>(burst_length);
  r.delay = in.number(prefix + "delay", r.delay, 0.0, 1.0, per_datagram);
  r.delay_ms = in.number(prefix + "delay_ms", r.delay_ms, 0.0, 1000.0, "[ms]");
  r.jitter_ms = in.number(prefix + "jitter_ms", r.jitter_ms, 0.0, 1000.0, "[ms]");
  r.duplicate = in.number(prefix + "duplicate", r.duplicate, 0.0, 1.0, per_datagram);
  r.reorder = in.number(prefix + "reorder", r.reorder, 0.0, 1.0, per_datagram);
  r.reorder_hold_ms = in.number(prefix + "reorder_hold_ms", r.reorder_hold_ms, 0.01, 1000.0, "[ms]");
  r.truncate = in.number(prefix + "truncate", r.truncate, 0.0, 1.0, per_datagram);
  r.corrupt = in.number(prefix + "corrupt", r.corrupt, 0.0, 1.0, per_datagram);
  r.corrupt_first = static_cast<decltype(r.corrupt_first)>(
      in.integer(prefix + "corrupt_first", r.corrupt_first, 0, 65535));
  r.corrupt_last = static_cast<decltype(r.corrupt_last)>(in.integer(prefix + "corrupt_last", r.corrupt_last, 0, 65535));
  if (r.corrupt_last < r.corrupt_first)
    in.fail(prefix + "corrupt_last", fmt::format("{} is before corrupt_first ({})", r.corrupt_last, r.corrupt_first));
}

// one link's endpoints and its two directions' faults, each starting from `defaults`
void read_link(io::KeyReader& in, const std::string& name, const FaultRates& defaults, ProxyLinkConfig& link) {
  if (!in.has_section(name)) in.fail(name, "missing (the link's four endpoints)");
  link.controller = runtime::read_endpoint(in, name + ".controller", link.controller);
  link.controller_side = runtime::read_endpoint(in, name + ".controller_side", link.controller_side);
  link.hardware_side = runtime::read_endpoint(in, name + ".hardware_side", link.hardware_side);
  link.hardware = runtime::read_endpoint(in, name + ".hardware", link.hardware);
  link.to_controller = defaults;
  link.to_hardware = defaults;
  read_faults(in, name + ".to_controller.", link.to_controller);
  read_faults(in, name + ".to_hardware.", link.to_hardware);
}

// a value of a JSON object's member
void json_member(std::string& out, const char* key, std::uint64_t value, bool last = false) {
  out += fmt::format("\"{}\": {}{}", key, value, last ? "" : ", ");
}

}  // namespace

void FaultRates::validate(const std::string& prefix) const {
  check_probability(prefix + "loss", loss);
  check_probability(prefix + "burst_probability", burst_probability);
  check_range(prefix + "burst_every", burst_every, 0.0, 86400.0, "s");
  if (burst_length < 1 || burst_length > 1000000)
    throw std::invalid_argument(fmt::format("{}burst_length: {} is outside [1, 1000000]", prefix, burst_length));
  check_probability(prefix + "delay", delay);
  check_range(prefix + "delay_ms", delay_ms, 0.0, 1000.0, "ms");
  check_range(prefix + "jitter_ms", jitter_ms, 0.0, 1000.0, "ms");
  check_probability(prefix + "duplicate", duplicate);
  check_probability(prefix + "reorder", reorder);
  check_range(prefix + "reorder_hold_ms", reorder_hold_ms, 0.01, 1000.0, "ms");
  check_probability(prefix + "truncate", truncate);
  check_probability(prefix + "corrupt", corrupt);
  if (corrupt_last < corrupt_first || corrupt_last > 65535)
    throw std::invalid_argument(
        fmt::format("{}corrupt_last: {} is outside [corrupt_first = {}, 65535]", prefix, corrupt_last, corrupt_first));
}

bool FaultRates::none() const noexcept {
  return loss == 0.0 && burst_probability == 0.0 && burst_every == 0.0 && delay == 0.0 && duplicate == 0.0 &&
         reorder == 0.0 && truncate == 0.0 && corrupt == 0.0;
}

FaultInjector::FaultInjector(const FaultRates& rates, std::uint64_t seed) : rates_(rates), rng_(seed) {
  rates_.validate("");
}

FaultAction FaultInjector::next(std::size_t size, std::int64_t now_ns) noexcept {
  // the same eleven draws for every datagram, so the i-th datagram's fault depends on the seed alone
  std::array<double, 11> u{};
  for (double& x : u) x = uniform_open01(rng_);
  FaultAction a;
  a.size = size;
  // bursts: one under way, a periodic one due, or a random one starting here
  if (rates_.burst_every > 0.0) {
    const auto every = static_cast<std::int64_t>(std::llround(rates_.burst_every * 1e9));
    if (next_periodic_ns_ < 0) next_periodic_ns_ = now_ns + every;
    if (now_ns >= next_periodic_ns_ && burst_left_ == 0) {
      burst_left_ = rates_.burst_length;
      a.burst_started = true;
      while (next_periodic_ns_ <= now_ns) next_periodic_ns_ += every;
    }
  }
  if (burst_left_ == 0 && u[1] < rates_.burst_probability) {
    burst_left_ = rates_.burst_length;
    a.burst_started = true;
  }
  if (burst_left_ > 0) {
    --burst_left_;
    a.burst = true;
    return a;
  }
  // random loss
  if (u[0] < rates_.loss) {
    a.lost = true;
    return a;
  }
  // truncation, then a corrupted byte within the range the config allows
  if (u[6] < rates_.truncate && size > 0) {
    a.size = index_of(u[7], size);
    a.truncated = true;
  }
  if (u[8] < rates_.corrupt && a.size > rates_.corrupt_first) {
    const std::size_t last = std::min<std::size_t>(rates_.corrupt_last, a.size - 1);
    a.corrupt_at = rates_.corrupt_first + index_of(u[9], last - rates_.corrupt_first + 1);
    a.corrupt_xor = static_cast<std::uint8_t>(1 + index_of(u[10], 255));
    a.corrupted = true;
  }
  // a duplicate; a hold for a delay drawn uniformly in delay_ms +- jitter_ms, or a hold for the next
  a.duplicate = u[4] < rates_.duplicate;
  if (u[2] < rates_.delay) {
    const double ms = std::max(0.0, rates_.delay_ms + rates_.jitter_ms * (2.0 * u[3] - 1.0));
    a.delay_ns = std::max<std::int64_t>(1, std::llround(ms * 1e6));
  } else {
    a.reorder = u[5] < rates_.reorder;
  }
  return a;
}

const char* to_string(Direction d) noexcept {
  switch (d) {
    case Direction::sensor_to_controller: return "sensor.to_controller";
    case Direction::sensor_to_hardware: return "sensor.to_hardware";
    case Direction::robot_to_controller: return "robot.to_controller";
    case Direction::robot_to_hardware: return "robot.to_hardware";
  }
  return "?";
}

const char* to_string(ProxyEvent::Kind k) noexcept {
  switch (k) {
    case ProxyEvent::Kind::lost: return "lost";
    case ProxyEvent::Kind::burst: return "burst";
    case ProxyEvent::Kind::delayed: return "delayed";
    case ProxyEvent::Kind::duplicated: return "duplicated";
    case ProxyEvent::Kind::reordered: return "reordered";
    case ProxyEvent::Kind::truncated: return "truncated";
    case ProxyEvent::Kind::corrupted: return "corrupted";
    case ProxyEvent::Kind::silence: return "silence";
    case ProxyEvent::Kind::stall: return "stall";
    case ProxyEvent::Kind::first_datagram: return "first_datagram";
  }
  return "?";
}

FaultProxyConfig parse_fault_proxy_config(const std::string& yaml, const std::string& source) {
  io::KeyReader in(source, yaml, {.document = "proxy config", .empty_is_mapping = true});
  if (in.empty()) throw std::invalid_argument(source + ": empty (the proxy needs its sensor: and robot: links)");
  FaultProxyConfig c;
  // the top level
  c.seed = static_cast<std::uint64_t>(
      in.integer("seed", static_cast<long long>(c.seed), 0, std::numeric_limits<long long>::max()));
  c.duration = in.number("duration", c.duration, 0.0, 86400.0 * 7, "[s] (0: until SIGINT or SIGTERM)");
  c.priority = static_cast<decltype(c.priority)>(in.integer("priority", c.priority, 0, 99));
  c.silence_ms = in.number("silence_ms", c.silence_ms, 0.1, 10000.0, "[ms]");
  c.stall_ms = in.number("stall_ms", c.stall_ms, 0.1, 10000.0, "[ms]");
  c.ring_slots = static_cast<decltype(c.ring_slots)>(in.integer("ring_slots", c.ring_slots, 1, 65536));
  const long long event_capacity = in.integer("event_capacity", c.event_capacity, 0, 1 << 24);
  c.event_capacity = static_cast<decltype(c.event_capacity)>(event_capacity);
  // the default faults, then each link's directions over them
  FaultRates defaults;
  read_faults(in, "faults.", defaults);
  read_link(in, "sensor", defaults, c.sensor);
  read_link(in, "robot", defaults, c.robot);
  in.finish();
  return c;
}

FaultProxyConfig load_fault_proxy_config(const std::string& path) {
  // a regular file of bounded size, read whole
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::invalid_argument(path + ": cannot read: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::invalid_argument(path + ": not a regular file");
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxConfigBytes)
    throw std::invalid_argument(
        fmt::format("{}: {} bytes is larger than a config may be ({} bytes)", path, st.st_size, kMaxConfigBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_fault_proxy_config(text, path);
}

// the sockets, the peers, the engines, the ring and the counters
struct FaultProxy::Impl {
  // one link's two sockets and two peers
  struct LinkState {
    std::unique_ptr<ProxySocket> controller_side;
    std::unique_ptr<ProxySocket> hardware_side;
    Peer controller;
    Peer hardware;
  };
  // one direction: where it reads, where it sends, its faults and counts
  struct DirectionState {
    ProxySocket* from{nullptr};
    ProxySocket* to{nullptr};
    Peer* source{nullptr};
    Peer* destination{nullptr};
    std::unique_ptr<FaultInjector> injector;
    bool faulty{false};
    AtomicCounts counts;
    std::int64_t last_rx_ns{-1};
    std::int64_t held_slot{-1};
  };

  std::array<LinkState, 2> links;
  std::array<DirectionState, kDirections> directions;
  std::vector<Slot> ring;
  std::vector<std::uint8_t> buffer;
  std::size_t ring_used{0};
  std::int64_t last_poll_end_ns{-1};
};

FaultProxy::FaultProxy(const FaultProxyConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  // the faults checked, the four sockets bound, the peers known or to be learned
  config_.sensor.to_controller.validate("sensor.to_controller.");
  config_.sensor.to_hardware.validate("sensor.to_hardware.");
  config_.robot.to_controller.validate("robot.to_controller.");
  config_.robot.to_hardware.validate("robot.to_hardware.");
  if (config_.ring_slots < 1 || config_.ring_slots > 65536)
    throw std::invalid_argument(fmt::format("ring_slots: {} is outside [1, 65536]", config_.ring_slots));
  const std::array<const ProxyLinkConfig*, 2> link_configs{&config_.sensor, &config_.robot};
  for (std::size_t i = 0; i < 2; ++i) {
    Impl::LinkState& l = impl_->links[i];
    l.controller_side = std::make_unique<ProxySocket>(link_configs[i]->controller_side);
    l.hardware_side = std::make_unique<ProxySocket>(link_configs[i]->hardware_side);
    l.controller = peer_of(link_configs[i]->controller);
    l.hardware = peer_of(link_configs[i]->hardware);
  }
  // each direction: its sockets, peers and engine (seeds told apart by direction)
  for (std::size_t d = 0; d < kDirections; ++d) {
    Impl::LinkState& l = impl_->links[d / 2];
    Impl::DirectionState& s = impl_->directions[d];
    const bool to_controller = d % 2 == 0;
    const ProxyLinkConfig& lc = *link_configs[d / 2];
    const FaultRates& rates = to_controller ? lc.to_controller : lc.to_hardware;
    s.from = to_controller ? l.hardware_side.get() : l.controller_side.get();
    s.to = to_controller ? l.controller_side.get() : l.hardware_side.get();
    s.source = to_controller ? &l.hardware : &l.controller;
    s.destination = to_controller ? &l.controller : &l.hardware;
    s.injector = std::make_unique<FaultInjector>(rates, config_.seed * 4 + d);
    s.faulty = !rates.none();
  }
  // everything the loop needs, allocated now
  impl_->ring.resize(config_.ring_slots);
  impl_->buffer.resize(kReceiveBytes);
  events_.resize(config_.event_capacity);
}

FaultProxy::~FaultProxy() = default;

std::uint16_t FaultProxy::controller_port(bool robot) const noexcept {
  return impl_->links[robot ? 1 : 0].controller_side->port();
}

std::uint16_t FaultProxy::hardware_port(bool robot) const noexcept {
  return impl_->links[robot ? 1 : 0].hardware_side->port();
}

FaultCounts FaultProxy::counts(Direction d) const noexcept {
  const AtomicCounts& a = impl_->directions[static_cast<std::size_t>(d)].counts;
  const auto r = [](const std::atomic<std::uint64_t>& c) { return c.load(std::memory_order_relaxed); };
  FaultCounts c;
  c.received = r(a.received);
  c.forwarded = r(a.forwarded);
  c.lost = r(a.lost);
  c.bursts = r(a.bursts);
  c.burst_lost = r(a.burst_lost);
  c.delayed = r(a.delayed);
  c.duplicated = r(a.duplicated);
  c.reordered = r(a.reordered);
  c.reorder_expired = r(a.reorder_expired);
  c.truncated = r(a.truncated);
  c.corrupted = r(a.corrupted);
  c.foreign = r(a.foreign);
  c.unroutable = r(a.unroutable);
  c.ring_full = r(a.ring_full);
  c.send_failed = r(a.send_failed);
  c.longest_silence_ns = a.longest_silence_ns.load(std::memory_order_relaxed);
  return c;
}

void FaultProxy::poll(std::int64_t wait_ns) noexcept {
  Impl& m = *impl_;
  // logs one event while the log has room
  const auto log = [&](std::int64_t t, ProxyEvent::Kind kind, std::size_t d, std::int64_t value) {
    if (events_size_ < events_.size()) {
      events_[events_size_++] = ProxyEvent{t, kind, static_cast<Direction>(d), value};
    } else {
      ++events_dropped_;
    }
  };
  // sends `bytes` on direction d, `copies` times; a held-back datagram of d follows the first send
  const auto send = [&](std::size_t d, std::span<const std::uint8_t> bytes, int copies, bool releases_held) {
    Impl::DirectionState& s = m.directions[d];
    for (int i = 0; i < copies; ++i) {
      if (s.to->send(bytes, s.destination->address)) bump(s.counts.forwarded);
      else
        bump(s.counts.send_failed);
    }
    if (!releases_held || s.held_slot < 0) return;
    Slot& held = m.ring[static_cast<std::size_t>(s.held_slot)];
    s.held_slot = -1;
    for (int i = 0; i < held.copies; ++i) {
      if (s.to->send({held.bytes.data(), held.size}, s.destination->address)) bump(s.counts.forwarded);
      else
        bump(s.counts.send_failed);
    }
    held.used = false;
    --m.ring_used;
    bump(s.counts.reordered);
  };
  // a free slot of the ring, or -1
  const auto free_slot = [&]() -> std::int64_t {
    if (m.ring_used == m.ring.size()) return -1;
    for (std::size_t i = 0; i < m.ring.size(); ++i)
      if (!m.ring[i].used) return static_cast<std::int64_t>(i);
    return -1;
  };
  // the datagrams due in the ring: delays over, held-back ones whose wait expired
  const auto release_due = [&](std::int64_t now) {
    if (m.ring_used == 0) return;
    for (std::size_t i = 0; i < m.ring.size(); ++i) {
      Slot& slot = m.ring[i];
      if (!slot.used || slot.release_ns > now) continue;
      Impl::DirectionState& s = m.directions[slot.direction];
      if (slot.held_for_next) {
        s.held_slot = -1;
        bump(s.counts.reorder_expired);
        slot.used = false;
        --m.ring_used;
        for (int c = 0; c < slot.copies; ++c) {
          if (s.to->send({slot.bytes.data(), slot.size}, s.destination->address)) bump(s.counts.forwarded);
          else
            bump(s.counts.send_failed);
        }
        continue;
      }
      slot.used = false;
      --m.ring_used;
      send(slot.direction, {slot.bytes.data(), slot.size}, slot.copies, true);
    }
  };
  // the time to wait: to the next release, at most wait_ns
  std::int64_t now = monotonic_ns();
  if (m.last_poll_end_ns >= 0 && now - m.last_poll_end_ns > static_cast<std::int64_t>(config_.stall_ms * 1e6))
    log(now, ProxyEvent::Kind::stall, 0, now - m.last_poll_end_ns);
  release_due(now);
  std::int64_t wait = std::min(wait_ns, kMaxWaitNs);
  for (const Slot& slot : m.ring)
    if (slot.used) wait = std::min(wait, slot.release_ns - now);
  // wait for any of the four sockets, or the next release
  std::array<pollfd, 4> fds{};
  for (std::size_t i = 0; i < 2; ++i) {
    fds[2 * i] = pollfd{m.links[i].hardware_side->fd(), POLLIN, 0};
    fds[2 * i + 1] = pollfd{m.links[i].controller_side->fd(), POLLIN, 0};
  }
  if (wait > 0) {
    const timespec timeout{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    ::ppoll(fds.data(), fds.size(), &timeout, nullptr);
    // a wait that overran its timeout by more than stall_ms: the proxy itself did not run
    const std::int64_t woke = monotonic_ns();
    if (woke - now - wait > static_cast<std::int64_t>(config_.stall_ms * 1e6))
      log(woke, ProxyEvent::Kind::stall, 0, woke - now);
  }
  // every waiting datagram of each direction, faulted and forwarded or held
  const std::span<std::uint8_t> buffer(m.buffer.data(), m.buffer.size());
  for (std::size_t d = 0; d < kDirections; ++d) {
    Impl::DirectionState& s = m.directions[d];
    sockaddr_in from{};
    for (int taken = 0; taken < 256; ++taken) {
      const long n = s.from->receive(buffer, from);
      if (n < 0) break;
      now = monotonic_ns();
      // only the peer; a peer whose port is learned takes the port of its last datagram
      if (from.sin_addr.s_addr != s.source->address.sin_addr.s_addr ||
          (!s.source->learn && from.sin_port != s.source->address.sin_port)) {
        bump(s.counts.foreign);
        continue;
      }
      if (s.source->learn) {
        s.source->address.sin_port = from.sin_port;
        s.source->known = true;
      }
      bump(s.counts.received);
      // silences of the direction, logged at their end
      if (s.last_rx_ns < 0) log(now, ProxyEvent::Kind::first_datagram, d, 0);
      else if (const std::int64_t gap = now - s.last_rx_ns; gap > static_cast<std::int64_t>(config_.silence_ms * 1e6)) {
        log(now, ProxyEvent::Kind::silence, d, gap);
        if (gap > s.counts.longest_silence_ns.load(std::memory_order_relaxed))
          s.counts.longest_silence_ns.store(gap, std::memory_order_relaxed);
      }
      s.last_rx_ns = now;
      if (!s.destination->known) {
        bump(s.counts.unroutable);
        continue;
      }
      const std::size_t size = std::min(static_cast<std::size_t>(n), buffer.size());
      if (!s.faulty) {
        send(d, {buffer.data(), size}, 1, true);
        continue;
      }
      // the fault drawn for it
      const FaultAction a = s.injector->next(size, now);
      if (a.burst_started) {
        bump(s.counts.bursts);
        log(now, ProxyEvent::Kind::burst, d, s.injector->rates().burst_length);
      }
      if (a.burst) {
        bump(s.counts.burst_lost);
        continue;
      }
      if (a.lost) {
        bump(s.counts.lost);
        log(now, ProxyEvent::Kind::lost, d, 0);
        continue;
      }
      if (a.truncated) {
        bump(s.counts.truncated);
        log(now, ProxyEvent::Kind::truncated, d, static_cast<std::int64_t>(a.size));
      }
      if (a.corrupted) {
        buffer[a.corrupt_at] ^= a.corrupt_xor;
        bump(s.counts.corrupted);
        log(now, ProxyEvent::Kind::corrupted, d, static_cast<std::int64_t>(a.corrupt_at));
      }
      if (a.duplicate) {
        bump(s.counts.duplicated);
        log(now, ProxyEvent::Kind::duplicated, d, 0);
      }
      const int copies = a.duplicate ? 2 : 1;
      // held: for its delay, or until the next datagram (one held back at a time per direction)
      const bool hold_back = a.reorder && s.held_slot < 0;
      if ((a.delay_ns > 0 || hold_back) && a.size <= kSlotBytes) {
        const std::int64_t i = free_slot();
        if (i < 0) {
          bump(s.counts.ring_full);
          send(d, {buffer.data(), a.size}, copies, true);
          continue;
        }
        Slot& slot = m.ring[static_cast<std::size_t>(i)];
        slot.used = true;
        ++m.ring_used;
        slot.size = static_cast<std::uint32_t>(a.size);
        slot.copies = static_cast<std::uint8_t>(copies);
        slot.direction = static_cast<std::uint8_t>(d);
        slot.held_for_next = a.delay_ns == 0;
        slot.release_ns = now + (a.delay_ns > 0 ? a.delay_ns
                                                : static_cast<std::int64_t>(s.injector->rates().reorder_hold_ms * 1e6));
        std::memcpy(slot.bytes.data(), buffer.data(), a.size);
        if (slot.held_for_next) {
          s.held_slot = i;
          log(now, ProxyEvent::Kind::reordered, d, 0);
        } else {
          bump(s.counts.delayed);
          log(now, ProxyEvent::Kind::delayed, d, a.delay_ns);
        }
        continue;
      }
      send(d, {buffer.data(), a.size}, copies, true);
    }
  }
  // what fell due while receiving
  now = monotonic_ns();
  release_due(now);
  m.last_poll_end_ns = now;
}

std::string FaultProxy::run(const std::atomic<bool>* stop) {
  // real-time when asked, then pass after pass until stopped or out of time
  std::string warning;
  if (config_.priority > 0) warning = runtime::enable_realtime(config_.priority).warning;
  const std::int64_t start = monotonic_ns();
  const auto limit = static_cast<std::int64_t>(config_.duration * 1e9);
  for (;;) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    if (limit > 0 && monotonic_ns() - start > limit) break;
    poll(kMaxWaitNs);
  }
  return warning;
}

std::string FaultProxy::counts_json() const {
  // one object per direction, then the log's overflow
  std::string out = "{\n";
  for (std::size_t d = 0; d < kDirections; ++d) {
    const FaultCounts c = counts(static_cast<Direction>(d));
    out += fmt::format("  \"{}\": {{", to_string(static_cast<Direction>(d)));
    json_member(out, "received", c.received);
    json_member(out, "forwarded", c.forwarded);
    json_member(out, "lost", c.lost);
    json_member(out, "bursts", c.bursts);
    json_member(out, "burst_lost", c.burst_lost);
    json_member(out, "delayed", c.delayed);
    json_member(out, "duplicated", c.duplicated);
    json_member(out, "reordered", c.reordered);
    json_member(out, "reorder_expired", c.reorder_expired);
    json_member(out, "truncated", c.truncated);
    json_member(out, "corrupted", c.corrupted);
    json_member(out, "foreign", c.foreign);
    json_member(out, "unroutable", c.unroutable);
    json_member(out, "ring_full", c.ring_full);
    json_member(out, "send_failed", c.send_failed);
    out += fmt::format("\"longest_silence_ms\": {:.3f}}},\n", static_cast<double>(c.longest_silence_ns) / 1e6);
  }
  out += fmt::format("  \"seed\": {},\n  \"events\": {},\n  \"events_dropped\": {}\n}}\n", config_.seed, events_size_,
                     events_dropped_);
  return out;
}

std::string FaultProxy::events_csv() const {
  std::string out = "time_ns,direction,kind,value\n";
  for (const ProxyEvent& e : events())
    out += fmt::format("{},{},{},{}\n", e.time_ns, to_string(e.direction), to_string(e.kind), e.value);
  return out;
}

}  // namespace grindforce::simserver
