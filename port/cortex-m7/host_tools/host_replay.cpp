// Replays a tick record on the host, as replay_main.cpp does on the Cortex-M7: the executive
// from the record's config, stepped on every tick's inputs, its outputs written as kOutputs.
//   host_replay RECORD.flrc OUT.flrc
#include <cstdio>

#include "file_stream.hpp"

int main(int argc, char** argv) {
  using namespace flotilla;
  if (argc != 3) {
    std::fprintf(stderr, "usage: host_replay RECORD.flrc OUT.flrc\n");
    return 2;
  }
  std::FILE* in = std::fopen(argv[1], "rb");
  std::FILE* out = std::fopen(argv[2], "wb");
  if (in == nullptr || out == nullptr) {
    std::perror(in == nullptr ? argv[1] : argv[2]);
    return 2;
  }
  port_tools::FileSource source(in);
  port_tools::FileSink sink(out);
  record::RecordReader reader(source);
  record::RecordWriter writer(sink);
  record::StreamKind kind{};
  ExecutiveConfig config;
  if (reader.begin(kind, config) != record::ReadStatus::kOk || kind != record::StreamKind::kTicks) {
    std::fprintf(stderr, "host_replay: %s is not a tick record\n", argv[1]);
    return 2;
  }
  VesselExecutive executive(config);
  bool ok = writer.begin(record::StreamKind::kOutputs, config);
  record::TickEntry entry;
  record::ReadStatus status = record::ReadStatus::kOk;
  std::uint64_t ticks = 0;
  while (ok && (status = reader.next_tick(entry)) == record::ReadStatus::kOk) {
    const record::TickInputs& i = entry.inputs;
    ok = writer.write_outputs(entry.tick_index, record::tick_outputs(executive.step(i.sensor, i.neighbours, i.mission, i.now_ns)));
    ++ticks;
  }
  ok = std::fclose(out) == 0 && ok;
  std::fclose(in);
  std::printf("host_replay: %llu ticks (%s)\n", static_cast<unsigned long long>(ticks), record::read_status_name(status));
  return ok ? 0 : 2;
}
