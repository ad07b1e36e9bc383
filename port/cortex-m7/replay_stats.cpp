#include "port/cortex-m7/replay_stats.hpp"

#include <cstring>

#include "port/cortex-m7/semihosting.hpp"

namespace flotilla::port {

namespace {

// A fixed text buffer with integer formatting: no printf.
class Text {
 public:
  void put(const char* s) noexcept {
    while (*s != '\0' && size_ + 1 < sizeof(data_)) data_[size_++] = *s++;
    data_[size_] = '\0';
  }
  __attribute__((noinline)) void put_u64(std::uint64_t v) noexcept {
    char digits[21];
    std::size_t at = sizeof(digits) - 1;
    digits[at] = '\0';
    do {
      digits[--at] = static_cast<char>('0' + v % 10u);
      v /= 10u;
    } while (v != 0);
    put(&digits[at]);
  }
  __attribute__((noinline)) void field(const char* name, std::uint64_t v, bool last = false) noexcept {
    put("  \"");
    put(name);
    put("\": ");
    put_u64(v);
    put(last ? "\n" : ",\n");
  }
  const char* c_str() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }

 private:
  char data_[1024]{};
  std::size_t size_ = 0;
};

std::uint64_t mean(const ReplayStats& s) noexcept { return s.ticks == 0 ? 0 : (s.instructions_total + s.ticks / 2) / s.ticks; }

}  // namespace

void ReplayStats::add_step(std::uint64_t instructions, std::uint64_t tick_index, bool equal) noexcept {
  ++ticks;
  instructions_total += instructions;
  if (instructions > instructions_max) {
    instructions_max = instructions;
    instructions_max_tick = tick_index;
  }
  if (instructions < instructions_min) instructions_min = instructions;
  if (!equal) {
    if (mismatched_ticks == 0) first_mismatch_tick = tick_index;
    ++mismatched_ticks;
  }
}

void ReplayStats::print_summary() const noexcept {
  print("ticks replayed: ");
  print_u64(ticks);
  print(" (record ");
  print(record::read_status_name(end_status));
  print(")\nticks whose outputs differ from the record's (bitwise): ");
  print_u64(mismatched_ticks);
  if (mismatched_ticks > 0) {
    print(", first at tick ");
    print_u64(first_mismatch_tick);
  }
  print("\ninstructions per step (QEMU -icount, not cycles): mean ");
  print_u64(mean(*this));
  print(", min ");
  print_u64(ticks == 0 ? 0 : instructions_min);
  print(", max ");
  print_u64(instructions_max);
  print(icount ? "\n" : " (NOT under -icount shift=0: meaningless)\n");
  print("step stack, measured high-water mark: ");
  print_u64(step_stack_bytes);
  print(" bytes\nlast Theta_hat digest: ");
  print_hex64(theta_hat_digest);
  print(mismatched_ticks == 0 && ticks > 0 ? "\nBIT-EQUAL\n" : "\nDIFFERENT\n");
}

bool write_stats_file(const char* path, const ReplayStats& s) noexcept {
  Text t;
  t.put("{\n");
  t.field("ticks", s.ticks);
  t.field("mismatched_ticks", s.mismatched_ticks);
  t.field("first_mismatch_tick", s.first_mismatch_tick);
  t.field("icount", s.icount ? 1 : 0);
  t.field("instructions_per_systick_x1000", static_cast<std::uint64_t>(s.instructions_per_tick * 1000.0 + 0.5));
  t.field("instructions_per_step_mean", mean(s));
  t.field("instructions_per_step_min", s.ticks == 0 ? 0 : s.instructions_min);
  t.field("instructions_per_step_max", s.instructions_max);
  t.field("instructions_per_step_max_tick", s.instructions_max_tick);
  t.field("instructions_total", s.instructions_total);
  t.field("lost_ticks", s.lost_ticks);
  t.field("step_stack_high_water_bytes", s.step_stack_bytes);
  t.field("theta_hat_digest", s.theta_hat_digest, true);
  t.put("}\n");
  const std::int32_t handle = semihosting::open(path, semihosting::kWriteBinary);
  if (handle < 0) return false;
  const bool ok = semihosting::write(handle, t.c_str(), t.size());
  return semihosting::close(handle) && ok;
}

}  // namespace flotilla::port
