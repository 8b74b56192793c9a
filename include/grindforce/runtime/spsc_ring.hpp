#pragma once
//! \file spsc_ring.hpp
//! \brief A lock-free single-producer / single-consumer ring buffer of fixed capacity.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace grindforce::runtime {

//! A bounded SPSC queue: one thread calls push(), one other thread calls pop(). Neither blocks,
//! locks or allocates; a push onto a full ring drops the value and counts it as an overflow.
template <class T>
class SpscRing {
 public:
  //! Allocates room for `capacity` values (rounded up to a power of two, at least 2); throws
  //! std::invalid_argument when capacity is 0.
  explicit SpscRing(std::size_t capacity) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity must be positive");
    std::size_t n = 2;
    while (n < capacity) n *= 2;
    mask_ = n - 1;
    slots_ = std::make_unique<T[]>(n);
  }
  //! Producer: appends `value`, or counts an overflow and returns false when full.
  bool push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) {
      overflows_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  //! Consumer: takes the oldest value into `out`, or returns false when empty.
  bool pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  //! Number of values the ring holds at most.
  std::size_t capacity() const noexcept { return mask_ + 1; }
  //! Number of values dropped because the ring was full.
  std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<T[]> slots_;
  std::size_t mask_{0};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace grindforce::runtime
