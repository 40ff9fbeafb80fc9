#pragma once
//! A bounded single-producer single-consumer queue: wait-free on both sides, storage allocated once at
//! construction. push() and pop() never block, allocate or throw; one thread may push and one other
//! pop. Indices grow without wrapping (64 bits: centuries at any loop rate) and the slot is index mod
//! capacity (a power of two).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>

namespace sharc::io {

template <class T>
class SpscQueue {
 public:
  //! `capacity` is rounded up to a power of two (at least 2).
  explicit SpscQueue(std::size_t capacity) {
    std::size_t n = 2;
    while (n < capacity) n *= 2;
    if (n > (std::size_t{1} << 30)) throw std::invalid_argument("SpscQueue: capacity above 2^30");
    slots_ = std::make_unique<T[]>(n);
    mask_ = n - 1;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return mask_ + 1; }

  //! Producer: free slots now (at least this many; the consumer may free more meanwhile).
  [[nodiscard]] std::size_t free_slots() const noexcept {
    return capacity() - static_cast<std::size_t>(head_.load(std::memory_order_relaxed) -
                                                 tail_.load(std::memory_order_acquire));
  }
  //! Producer: false (nothing written) when full.
  bool push(const T& item) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    slots_[head & mask_] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  //! Producer: fills the next slot in place (`fill(T&)`), for items too large to copy twice; false when full.
  template <class Fill>
  bool push_with(Fill&& fill) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    fill(slots_[head & mask_]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  //! Consumer: false when empty.
  bool pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

 private:
  static constexpr std::size_t kLine = 64;
  std::unique_ptr<T[]> slots_;
  std::size_t mask_ = 1;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};  //!< written by the producer
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};  //!< written by the consumer
};

}  // namespace sharc::io
