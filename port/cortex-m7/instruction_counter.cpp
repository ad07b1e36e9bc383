#include "port/cortex-m7/instruction_counter.hpp"

namespace flotilla::port {

namespace {

volatile std::uint32_t& reg(std::uintptr_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kSysTickCsr = 0xE000E010u, kSysTickRvr = 0xE000E014u, kSysTickCvr = 0xE000E018u;
constexpr std::uint32_t kMask = 0x00FFFFFFu;
constexpr std::uint32_t kLoopIterations = 200000u;  // 2 instructions each, + 2

// Exactly 2 * iterations + 2 instructions between the two reads' completion and start.
void known_loop(std::uint32_t iterations) noexcept {
  asm volatile(
      "mov r0, %0   \n"
      "1: subs r0, r0, #1 \n"
      "bne 1b       \n"
      :
      : "r"(iterations)
      : "r0", "cc");
}

}  // namespace

void InstructionCounter::start_timer() noexcept {
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kMask;
  reg(kSysTickCvr) = 0;         // any write clears it; it reloads on the next count
  reg(kSysTickCsr) = 0x5u;      // CLKSOURCE = processor clock, ENABLE, no interrupt
}

std::uint32_t InstructionCounter::now() const noexcept { return reg(kSysTickCvr) & kMask; }

double InstructionCounter::calibrate() noexcept {
  std::uint32_t a = now();
  std::uint32_t b = now();
  overhead_ticks_ = (a - b) & kMask;
  a = now();
  known_loop(kLoopIterations);
  b = now();
  const std::uint32_t ticks = ((a - b) & kMask) - overhead_ticks_;
  const double expected = 2.0 * kLoopIterations + 2.0;
  per_tick_ = ticks > 0 ? expected / static_cast<double>(ticks) : 0.0;
  icount_ = per_tick_ > 39.0 && per_tick_ < 41.0;
  return per_tick_;
}

std::uint64_t InstructionCounter::instructions(std::uint32_t before, std::uint32_t after) const noexcept {
  std::uint32_t ticks = (before - after) & kMask;
  ticks = ticks > overhead_ticks_ ? ticks - overhead_ticks_ : 0;
  return static_cast<std::uint64_t>(static_cast<double>(ticks) * per_tick_ + 0.5);
}

}  // namespace flotilla::port
