// A latest-value mailbox (triple buffer) between one producer thread and one consumer thread:
// wait-free, no locks, no allocation. The consumer always reads the newest complete value.
// T must be copy-assignable without allocating (fixed-size Eigen and plain structs are; Eigen's
// assignment is not declared noexcept, so only copy-assignability is asserted).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace flotilla::rt {

template <typename T>
class LatestValue {
  static_assert(std::is_copy_assignable_v<T>, "LatestValue copies values");  // and must not allocate (tested)

 public:
  void write(const T& value) noexcept {  // producer only
    slots_[back_] = value;
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }

  // Consumer only: copies the newest value into out; true if it is newer than the last read.
  // Before the first write, out receives a default-constructed T and false is returned.
  bool read(T& out) noexcept {
    const bool fresh = (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
    if (fresh) front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    out = slots_[front_];
    return fresh;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x03, kFresh = 0x04;
  std::array<T, 3> slots_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_{0}, front_{2};
};

// A bounded single-producer single-consumer ring for events: push fails (and counts) when full.
template <typename T, std::size_t Capacity>
class EventRing {
  static_assert((Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");

 public:
  bool push(const T& value) noexcept {  // producer only
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= Capacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[head & (Capacity - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Producer only, for a large T written in place: the free slot, or nullptr (counted as dropped)
  // when the ring is full; publish() makes it visible to the consumer.
  T* claim() noexcept {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= Capacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    return &items_[head & (Capacity - 1)];
  }
  void publish() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  bool pop(T& out) noexcept {  // consumer only
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = items_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  // Consumer only: a reference to the oldest item, valid until pop_front() (no copy of a large T).
  const T* front() const noexcept {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    return tail == head_.load(std::memory_order_acquire) ? nullptr : &items_[tail & (Capacity - 1)];
  }
  void pop_front() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

 private:
  std::array<T, Capacity> items_{};
  // 32-bit indices (lock-free on a Cortex-M7 too); unsigned differences survive their wrap-around.
  std::atomic<std::uint32_t> head_{0}, tail_{0}, dropped_{0};
};

}  // namespace flotilla::rt
