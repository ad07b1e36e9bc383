// What a Cortex-M7 replay measured: ticks, bit equality with the record, instructions per step
// (QEMU -icount: instructions, not cycles), the stack; printed and written as JSON.
#pragma once

#include <cstdint>

#include "firmware/executive/tick_record.hpp"

namespace flotilla::port {

struct ReplayStats {
  std::uint64_t ticks = 0;
  std::uint64_t mismatched_ticks = 0;
  std::uint64_t first_mismatch_tick = 0;  // tick_index, 0: none
  std::uint64_t instructions_total = 0;
  std::uint64_t instructions_max = 0;
  std::uint64_t instructions_min = UINT64_MAX;
  std::uint64_t instructions_max_tick = 0;
  double instructions_per_tick = 0.0;  // per SysTick count, calibrated
  bool icount = false;
  record::ReadStatus end_status = record::ReadStatus::kEnd;
  std::uint64_t lost_ticks = 0;
  std::uint64_t theta_hat_digest = 0;  // of the last tick's Theta_hat
  std::uint32_t main_stack_at_call_bytes = 0;
  std::uint32_t step_stack_bytes = 0;  // measured high-water mark below the replay loop's frame

  void add_step(std::uint64_t instructions, std::uint64_t tick_index, bool equal) noexcept;
  void print_summary() const noexcept;
};

// A small JSON object with the same fields; false if the file could not be written.
bool write_stats_file(const char* path, const ReplayStats& stats) noexcept;

}  // namespace flotilla::port
