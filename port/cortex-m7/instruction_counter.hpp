// Instructions counted around a piece of code on QEMU, from SysTick under -icount.
//
// Under `-icount shift=0` QEMU's virtual clock advances exactly 1 ns per guest instruction, and
// SysTick (CLKSOURCE = processor clock, 25 MHz on mps2-an500) counts that virtual clock: one
// count per 40 instructions. calibrate() measures the ratio on a loop of known length, so a run
// without -icount (wall-clock time) is detected rather than reported as instructions.
// QEMU is not cycle-exact: these are instructions, not cycles (no pipeline, cache or wait states).
#pragma once

#include <cstdint>

namespace flotilla::port {

class InstructionCounter {
 public:
  void start_timer() noexcept;
  // The instructions per SysTick count measured on a loop of known length (40 under -icount shift=0).
  double calibrate() noexcept;
  std::uint32_t now() const noexcept;  // SysTick's current value (it counts down, 24 bits)
  // Instructions between two now() readings, less the measurement's own overhead.
  std::uint64_t instructions(std::uint32_t before, std::uint32_t after) const noexcept;
  bool icount_detected() const noexcept { return icount_; }
  double instructions_per_tick() const noexcept { return per_tick_; }
  std::uint32_t resolution_instructions() const noexcept { return static_cast<std::uint32_t>(per_tick_ + 0.5); }

 private:
  double per_tick_ = 40.0;
  std::uint32_t overhead_ticks_ = 0;
  bool icount_ = false;
};

}  // namespace flotilla::port
