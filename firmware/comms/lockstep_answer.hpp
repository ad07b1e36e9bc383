// Lockstep: the vessel's side of the plant asking again for a tick (plant/app/plant_loop.hpp,
// await_commands). The transmit thread keeps which tick its last command answered and when it
// was sent; when the plant sends that tick's SensorState again, the command goes again, unless
// the question came within kGraceNs of the answer (they crossed on the way: that answer counts,
// and a second one would be refused by the plant as a repeat). Pure, no heap.
#pragma once

#include <cstdint>

namespace flotilla {

class LockstepAnswer {
 public:
  static constexpr std::int64_t kGraceNs = 500'000'000;

  // A command answering `tick` was sent at `now_ns`.
  void on_sent(std::uint64_t tick, std::int64_t now_ns) noexcept {
    answered_ = true;
    tick_ = tick;
    sent_ns_ = now_ns;
  }
  // A command that answers no tick (the waiting vessel's) was sent.
  void forget() noexcept { answered_ = false; }
  // The plant asks again for `asked_tick` at `now_ns`: true if the command goes again now (and
  // the grace restarts from now).
  bool send_again(std::uint64_t asked_tick, std::int64_t now_ns) noexcept {
    if (!answered_ || asked_tick != tick_ || now_ns - sent_ns_ < kGraceNs) return false;
    sent_ns_ = now_ns;
    return true;
  }

 private:
  bool answered_ = false;
  std::uint64_t tick_ = 0;
  std::int64_t sent_ns_ = 0;
};

}  // namespace flotilla
