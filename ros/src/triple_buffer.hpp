#pragma once
//! A wait-free single-producer / single-consumer "latest value" channel: the producer never waits for
//! the consumer and the consumer never waits for the producer, and the consumer always reads the most
//! recent complete value. This is how ROS callbacks hand data to the control loop (and the loop hands
//! its output to the publishing thread) without a mutex the real-time side could block on.
//!
//! Three slots: the producer owns `back`, the consumer owns `front`, and `middle_` holds the index of
//! the third slot plus a "fresh" bit. write(): fill back, then swap it into the middle (marking it
//! fresh). read(): if the middle is fresh, swap it with front. The atomic exchange is the only
//! synchronisation; its acquire/release ordering publishes the slot's contents.
//!
//! T must be copy-assignable without allocating for the real-time guarantee to hold (fixed-size
//! structs; no std::vector or std::string members).

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace sharc::ros1 {

template <typename T>
class TripleBuffer {
 public:
  static_assert(std::is_copy_assignable_v<T>, "slots are copied on both sides");

  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) { slots_.fill(initial); }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  //! Producer side: publishes `value` as the latest. Wait-free.
  void write(const T& value) noexcept {
    slots_[back_] = value;
    commit();
  }
  //! Producer side, in place: fill the slot, then commit(). Avoids a second copy of large values.
  [[nodiscard]] T& back() noexcept { return slots_[back_]; }
  void commit() noexcept {
    const std::uint8_t previous = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh),
                                                   std::memory_order_acq_rel);
    back_ = previous & kIndex;
  }

  //! Consumer side: takes the latest value if one arrived since the last call. Returns true if so;
  //! either way `front()` is the newest value seen. Wait-free.
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndex;
    return true;
  }
  //! Consumer side: the newest value taken by update() (the initial value before any).
  [[nodiscard]] const T& front() const noexcept { return slots_[front_]; }

  //! Either side: whether a value is waiting for the consumer (a hint; may change at once).
  [[nodiscard]] bool fresh() const noexcept {
    return (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  std::array<T, 3> slots_{};
  // Separate cache lines: the producer's and the consumer's indices are written by different threads.
  alignas(64) std::uint8_t back_ = 0;
  alignas(64) std::uint8_t front_ = 1;
  alignas(64) std::atomic<std::uint8_t> middle_{2};
};

}  // namespace sharc::ros1
