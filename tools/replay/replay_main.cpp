// flotilla-replay: re-runs a vessel's executive on its recorded inputs and compares every output
// bit for bit with the record (tools/README.md, "replay").
//   flotilla-replay --vessel I --out replay.json [--target host|cortex-m7] RECORD... [--outputs OUTPUTS...]
// RECORD: the vessel's tick records in order (one per process life: a restarted vessel has
// several). host: the executive is stepped here. cortex-m7: OUTPUTS are the outputs streams the
// Cortex-M7 build wrote in QEMU for those records (port/cortex-m7), compared instead.
// Exit 0 only when every recorded tick matched.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "tools/replay/replay_compare.hpp"

namespace {

using namespace flotilla;

struct FileSource final : record::ByteSource {
  explicit FileSource(std::FILE* f) : file(f) {}
  bool read(void* data, std::size_t size) noexcept override { return std::fread(data, 1, size, file) == size; }
  std::FILE* file;
};

struct SegmentResult {
  std::string path;
  std::uint64_t ticks = 0;
  std::string end;  // how the record ended (record::read_status_name)
  bool complete = true;  // no gap, no corruption (a truncated last block is a killed process: complete)
};

using nlohmann::ordered_json;

ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

// Replays one record; the outputs stream (cortex-m7) replaces the host's stepping when given.
SegmentResult replay_segment(const std::string& path, const std::string& outputs_path, std::size_t segment,
                             std::int32_t vessel_id, ReplayTally& tally, std::string& error) {
  SegmentResult result{path, 0, "", true};
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) {
    error = "cannot open " + path;
    return result;
  }
  FileSource source(file.get());
  record::RecordReader reader(source);
  record::StreamKind kind{};
  auto config = std::make_unique<ExecutiveConfig>();
  if (reader.begin(kind, *config) != record::ReadStatus::kOk || kind != record::StreamKind::kTicks) {
    error = path + ": not a tick record of format version " + std::to_string(record::kFormatVersion);
    return result;
  }
  if (config->vessel_id != vessel_id) {
    error = path + " is vessel " + std::to_string(config->vessel_id) + "'s record, not vessel " + std::to_string(vessel_id) + "'s";
    return result;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> outputs_file(
      outputs_path.empty() ? nullptr : std::fopen(outputs_path.c_str(), "rb"), std::fclose);
  if (!outputs_path.empty() && !outputs_file) {
    error = "cannot open " + outputs_path;
    return result;
  }
  FileSource outputs_source(outputs_file.get());
  record::RecordReader outputs_reader(outputs_source);
  auto outputs_config = std::make_unique<ExecutiveConfig>();
  if (outputs_file && (outputs_reader.begin(kind, *outputs_config) != record::ReadStatus::kOk || kind != record::StreamKind::kOutputs)) {
    error = outputs_path + ": not an outputs stream of format version " + std::to_string(record::kFormatVersion);
    return result;
  }
  auto executive = std::make_unique<VesselExecutive>(*config);
  auto entry = std::make_unique<record::TickEntry>();
  record::ReadStatus status;
  while ((status = reader.next_tick(*entry)) == record::ReadStatus::kOk) {
    record::TickOutputs replayed;
    if (outputs_file) {
      std::uint64_t index = 0;
      if (outputs_reader.next_outputs(index, replayed) != record::ReadStatus::kOk || index != entry->tick_index) {
        error = outputs_path + ": no outputs for tick " + std::to_string(entry->tick_index);
        break;
      }
    } else {
      const record::TickInputs& in = entry->inputs;
      replayed = record::tick_outputs(executive->step(in.sensor, in.neighbours, in.mission, in.now_ns));
    }
    tally.compare(segment, entry->tick_index, entry->outputs, replayed);
    ++result.ticks;
  }
  result.end = record::read_status_name(status);
  result.complete = status == record::ReadStatus::kEnd || status == record::ReadStatus::kTruncated;
  return result;
}

void write_json(const std::string& out, std::int32_t vessel, const std::string& target, const ReplayTally& t,
                const std::vector<SegmentResult>& segments, bool complete) {
  ordered_json doc = {{"vessel", vessel}, {"target", target}, {"ticks", t.ticks}, {"ticks_matched", t.ticks_matched},
                      {"complete", complete}, {"first_difference", nullptr}};
  if (t.first_difference) {
    const ReplayDifference& d = *t.first_difference;
    doc["first_difference"] = {{"segment", d.segment}, {"tick", d.tick_index}, {"field", d.field},
                               {"recorded", number(d.recorded)}, {"replayed", number(d.replayed)}};
  }
  doc["max_relative_difference"] = {{"tau_n", number(t.max_rel_tau)}, {"theta_hat", number(t.max_rel_theta_hat)},
                                    {"mode", number(t.max_rel_mode)}, {"mode_reasons", number(t.max_rel_mode_reasons)},
                                    {"publish_command", number(t.max_rel_publish_command)}};
  ordered_json list = ordered_json::array();
  for (const SegmentResult& segment : segments) {
    list.push_back({{"file", segment.path}, {"ticks", segment.ticks}, {"end", segment.end}});
  }
  doc["segments"] = list;
  std::ofstream file(out);
  file << doc.dump() << '\n';
}

int usage() {
  std::fprintf(stderr, "usage: flotilla-replay --vessel I --out replay.json [--target host|cortex-m7] RECORD... [--outputs OUTPUTS...]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::int32_t vessel = 0;
  std::string out, target = "host";
  std::vector<std::string> records, outputs;
  bool in_outputs = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--vessel" && k + 1 < argc) vessel = std::atoi(argv[++k]);
    else if (a == "--out" && k + 1 < argc) out = argv[++k];
    else if (a == "--target" && k + 1 < argc) target = argv[++k];
    else if (a == "--outputs") in_outputs = true;
    else if (a.rfind("--", 0) == 0) return usage();
    else (in_outputs ? outputs : records).push_back(a);
  }
  if (vessel < 1 || out.empty() || records.empty() || (target != "host" && target != "cortex-m7")) return usage();
  if (target == "cortex-m7" && outputs.size() != records.size()) {
    std::fprintf(stderr, "flotilla-replay: --target cortex-m7 needs one outputs stream per record (%zu records, %zu outputs)\n",
                 records.size(), outputs.size());
    return 2;
  }
  ReplayTally tally;
  std::vector<SegmentResult> segments;
  bool complete = true;
  for (std::size_t k = 0; k < records.size(); ++k) {
    std::string error;
    segments.push_back(replay_segment(records[k], target == "host" ? "" : outputs[k], k, vessel, tally, error));
    complete = complete && segments.back().complete && error.empty();
    if (!error.empty()) std::fprintf(stderr, "flotilla-replay: %s\n", error.c_str());
  }
  write_json(out, vessel, target, tally, segments, complete);
  if (tally.first_difference) {
    const ReplayDifference& d = *tally.first_difference;
    std::printf("vessel %d on %s: first difference at tick %llu of record %zu, %s: recorded %.17g, replayed %.17g "
                "(%llu of %llu ticks matched)\n", vessel, target.c_str(), static_cast<unsigned long long>(d.tick_index),
                d.segment + 1, d.field.c_str(), d.recorded, d.replayed,
                static_cast<unsigned long long>(tally.ticks_matched), static_cast<unsigned long long>(tally.ticks));
  } else {
    std::printf("vessel %d on %s: %llu of %llu ticks matched bit for bit, in %zu record(s)%s\n", vessel, target.c_str(),
                static_cast<unsigned long long>(tally.ticks_matched), static_cast<unsigned long long>(tally.ticks),
                records.size(), complete ? "" : "; a record is incomplete (gap or corruption): see replay.json");
  }
  return tally.first_difference || !complete || tally.ticks == 0 ? 1 : 0;
}
