// The Cortex-M7 replay: reads a vessel's tick record (StreamKind::kTicks) through semihosting,
// builds the VesselExecutive from the record's ExecutiveConfig (placement new into static
// storage: no heap), steps it on every tick's recorded inputs, writes a StreamKind::kOutputs
// stream and compares each tick's outputs bit for bit with those the record carries.
//
// Command line (semihosting SYS_GET_CMDLINE; QEMU: -semihosting-config enable=on,target=native,
// arg=replay,arg=RECORD,arg=OUTPUTS): RECORD and OUTPUTS are host paths without spaces; the
// defaults are record.flrc and outputs.flrc in QEMU's working directory. A statistics file
// OUTPUTS.stats.json is written beside the outputs. Exit status: 0 bit-equal, 1 outputs differ,
// 2 the record could not be read or the outputs written, 3 a fault.
#include <cstring>
#include <new>

#include "firmware/executive/tick_record.hpp"
#include "firmware/executive/vessel_executive.hpp"
#include "port/cortex-m7/instruction_counter.hpp"
#include "port/cortex-m7/replay_stats.hpp"
#include "port/cortex-m7/semihosting.hpp"
#include "port/cortex-m7/startup.hpp"

namespace flotilla::port {
namespace {

using record::ReadStatus;

constexpr std::size_t kPathCapacity = 240;
struct Paths {
  char record[kPathCapacity] = "record.flrc";
  char outputs[kPathCapacity] = "outputs.flrc";
  char stats[kPathCapacity + 16] = "outputs.flrc.stats.json";
};

// Static storage for everything large: nothing on the heap, little on main's stack.
alignas(VesselExecutive) unsigned char g_executive_storage[sizeof(VesselExecutive)];
alignas(record::RecordReader) unsigned char g_reader_storage[sizeof(record::RecordReader)];
alignas(record::RecordWriter) unsigned char g_writer_storage[sizeof(record::RecordWriter)];
alignas(SemihostingSource) unsigned char g_source_storage[sizeof(SemihostingSource)];
alignas(SemihostingSink) unsigned char g_sink_storage[sizeof(SemihostingSink)];
ExecutiveConfig g_config;
record::TickEntry g_entry;
char g_cmdline[2 * kPathCapacity + 64];

void copy_token(const char*& at, char* out, std::size_t capacity) noexcept {
  while (*at == ' ') ++at;
  std::size_t n = 0;
  while (*at != '\0' && *at != ' ') {
    if (n + 1 < capacity) out[n++] = *at;
    ++at;
  }
  if (n > 0) out[n] = '\0';
}

void parse_command_line(Paths& paths) noexcept {
  if (semihosting::command_line(g_cmdline, sizeof(g_cmdline))) {
    const char* at = g_cmdline;
    char program[kPathCapacity] = "";
    copy_token(at, program, sizeof(program));
    copy_token(at, paths.record, sizeof(paths.record));
    copy_token(at, paths.outputs, sizeof(paths.outputs));
  }
  std::strcpy(paths.stats, paths.outputs);
  std::strcat(paths.stats, ".stats.json");
}

template <typename T>
bool same_bits(const T& a, const T& b) noexcept {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Bitwise equality of the compared outputs (fields, not the struct: no padding compared).
bool outputs_equal(const record::TickOutputs& a, const record::TickOutputs& b) noexcept {
  if (a.publish_command != b.publish_command || a.mode != b.mode || a.mode_reasons != b.mode_reasons) return false;
  for (int k = 0; k < 3; ++k) {
    if (!same_bits(a.tau_n(k), b.tau_n(k))) return false;
  }
  for (int k = 0; k < kParameterCount; ++k) {
    if (!same_bits(a.theta_hat(k), b.theta_hat(k))) return false;
  }
  return true;
}

void print_line(const char* label, std::uint64_t value) noexcept {
  print(label);
  print_u64(value);
  print("\n");
}

// Steps the executive on every tick; false when the outputs could not be written.
bool replay_ticks(record::RecordReader& reader, VesselExecutive& executive, record::RecordWriter& writer,
                  InstructionCounter& counter, ReplayStats& stats) noexcept {
  std::uint32_t sp_at_call = 0;
  asm volatile("mov %0, sp" : "=r"(sp_at_call));
  for (;;) {
    const ReadStatus status = reader.next_tick(g_entry);
    if (status != ReadStatus::kOk) {
      stats.end_status = status;
      stats.lost_ticks = reader.lost_ticks();
      break;
    }
    const record::TickInputs& in = g_entry.inputs;
    const std::uint32_t before = counter.now();
    const StepReport report = executive.step(in.sensor, in.neighbours, in.mission, in.now_ns);
    const std::uint32_t after = counter.now();
    const record::TickOutputs out = record::tick_outputs(report);
    stats.add_step(counter.instructions(before, after), g_entry.tick_index, outputs_equal(out, g_entry.outputs));
    stats.theta_hat_digest = record::theta_hat_digest(out.theta_hat);
    if (!writer.write_outputs(g_entry.tick_index, out)) return false;
    if (stats.ticks % 500 == 0) print_line("  ticks replayed: ", stats.ticks);
  }
  stats.main_stack_at_call_bytes = stack_top_address() - sp_at_call;
  return true;
}

int run() noexcept {
  print("flotilla replay on Cortex-M7 (QEMU mps2-an500)\n");
  Paths paths;
  parse_command_line(paths);
  InstructionCounter counter;
  counter.start_timer();
  const double per_tick = counter.calibrate();
  print_line("instructions per SysTick count (40 under -icount shift=0): x1000 = ", static_cast<std::uint64_t>(per_tick * 1000.0));
  const std::int32_t in_handle = semihosting::open(paths.record, semihosting::kReadBinary);
  if (in_handle < 0) {
    print("cannot open the record: ");
    print(paths.record);
    print("\n");
    return 2;
  }
  print_line("record bytes: ", static_cast<std::uint64_t>(semihosting::file_length(in_handle)));
  auto* source = new (g_source_storage) SemihostingSource(in_handle);
  auto* reader = new (g_reader_storage) record::RecordReader(*source);
  record::StreamKind kind{};
  const ReadStatus header = reader->begin(kind, g_config);
  if (header != ReadStatus::kOk || kind != record::StreamKind::kTicks) {
    print("not a tick record: ");
    print(header != ReadStatus::kOk ? record::read_status_name(header) : "not a kTicks stream");
    print("\n");
    return 2;
  }
  const std::int32_t out_handle = semihosting::open(paths.outputs, semihosting::kWriteBinary);
  if (out_handle < 0) {
    print("cannot create the outputs file\n");
    return 2;
  }
  auto* sink = new (g_sink_storage) SemihostingSink(out_handle);
  auto* writer = new (g_writer_storage) record::RecordWriter(*sink);
  auto* executive = new (g_executive_storage) VesselExecutive(g_config);
  print_line("vessel id: ", static_cast<std::uint64_t>(g_config.vessel_id));
  ReplayStats stats;
  stats.instructions_per_tick = per_tick;
  stats.icount = counter.icount_detected();
  bool ok = writer->begin(record::StreamKind::kOutputs, g_config) && replay_ticks(*reader, *executive, *writer, counter, stats);
  ok = sink->flush() && ok;
  semihosting::close(out_handle);
  semihosting::close(in_handle);
  stats.step_stack_bytes = stack_high_water_bytes() - stats.main_stack_at_call_bytes;
  stats.print_summary();
  write_stats_file(paths.stats, stats);
  if (!ok) return 2;
  if (stats.end_status != ReadStatus::kEnd && stats.end_status != ReadStatus::kGap) return 2;
  return stats.mismatched_ticks == 0 ? 0 : 1;
}

}  // namespace
}  // namespace flotilla::port

int main() { return flotilla::port::run(); }
