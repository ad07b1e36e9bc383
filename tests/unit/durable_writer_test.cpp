// The vessel's writer thread (firmware/storage/durable_writer.hpp): the control thread's steps and
// the missions they ran on, handed over in two rings, come out of the record file as whole ticks
// with the right mission each; a step whose mission was lost (a full mission ring) is left out as
// a gap, and the ticks after it carry the next mission.
#include "firmware/storage/durable_writer.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace flotilla {
namespace {

struct BytesSource final : record::ByteSource {
  explicit BytesSource(std::vector<char> b) : bytes(std::move(b)) {}
  bool read(void* data, std::size_t size) noexcept override {
    if (position + size > bytes.size()) return false;
    std::memcpy(data, bytes.data() + position, size);
    position += size;
    return true;
  }
  std::vector<char> bytes;
  std::size_t position = 0;
};

MissionSnapshot mission_of_epoch(std::uint32_t epoch) {
  MissionSnapshot m;
  m.valid = true;
  m.epoch = epoch;
  m.state = 1;
  m.vessel_count = 2;
  m.formation.vessel_count = 2;
  m.formation.phase_count = 1;
  m.formation.phases[0].offsets_m[1] = Vector2(1.0 * epoch, -2.0);
  return m;
}

void push_step(TickRecordRing& ring, std::uint64_t tick, std::uint32_t mission_version) {
  RecordedStep* step = ring.steps.claim();
  ASSERT_NE(step, nullptr);
  step->tick_index = tick;
  step->now_ns = static_cast<std::int64_t>(tick) * 10'000'000;
  step->sensor.seq = tick;
  step->neighbours.count = 1;
  step->neighbours.entries[0].vessel_id = 2;
  step->outputs.tau_n = Vector3(0.5 * static_cast<double>(tick), 0.0, 0.0);
  step->mission_version = mission_version;
  ring.steps.publish();
}

void push_mission(TickRecordRing& ring, std::uint32_t version, std::uint32_t epoch) {
  MissionChange* change = ring.missions.claim();
  ASSERT_NE(change, nullptr);
  change->version = version;
  change->mission = mission_of_epoch(epoch);
  ring.missions.publish();
}

constexpr std::uint64_t kGapMark = ~std::uint64_t{0};

// The record of `path` read back: (tick index, mission epoch) per tick, (kGapMark, 0) for a gap,
// and how the stream ended.
std::vector<std::pair<std::uint64_t, std::uint32_t>> read_ticks(const std::string& path, record::ReadStatus& end) {
  std::ifstream in(path, std::ios::binary);
  BytesSource source(std::vector<char>(std::istreambuf_iterator<char>(in), {}));
  record::RecordReader reader(source);
  record::StreamKind kind{};
  auto config = std::make_unique<ExecutiveConfig>();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> ticks;
  if (reader.begin(kind, *config) != record::ReadStatus::kOk) return ticks;
  auto entry = std::make_unique<record::TickEntry>();
  while ((end = reader.next_tick(*entry)) == record::ReadStatus::kOk || end == record::ReadStatus::kGap) {
    if (end == record::ReadStatus::kGap) {
      ticks.emplace_back(kGapMark, 0);
    } else {
      ticks.emplace_back(entry->tick_index, entry->inputs.mission.valid ? entry->inputs.mission.epoch : 0);
    }
  }
  return ticks;
}

// What a DurableWriter made of a ring: the record's ticks, how it ended, the writer's counts.
struct Drained {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> ticks;
  record::ReadStatus end{};
  DurableWriterStats stats;
  std::string error;
};

Drained drain_to_file(TickRecordRing& ring, const char* name) {
  const std::string path = testing::TempDir() + "/" + name + "-" + std::to_string(::getpid()) + ".flrc";
  Drained out;
  DurableWriter writer(ring, path, "");
  if (!writer.start(ExecutiveConfig{}, out.error)) return out;
  writer.stop();
  out.stats = writer.stats();
  out.ticks = read_ticks(path, out.end);
  std::remove(path.c_str());
  return out;
}

TEST(DurableWriter, EachTickIsRecordedWithTheMissionItRanOn) {
  // GIVEN two steps before any mission, three on mission 1 (epoch 5), two on mission 2 (epoch 6)
  auto ring = std::make_unique<TickRecordRing>();
  push_step(*ring, 1, 0);
  push_step(*ring, 2, 0);
  push_mission(*ring, 1, 5);
  for (std::uint64_t t = 3; t <= 5; ++t) push_step(*ring, t, 1);
  push_mission(*ring, 2, 6);
  push_step(*ring, 6, 2);
  push_step(*ring, 7, 2);
  // WHEN the writer drains them into a file
  const Drained d = drain_to_file(*ring, "missions");
  ASSERT_TRUE(d.error.empty()) << d.error;
  // THEN every tick is there, in order, each with its mission, and nothing is counted lost
  const std::vector<std::pair<std::uint64_t, std::uint32_t>> expected = {{1, 0}, {2, 0}, {3, 5}, {4, 5}, {5, 5}, {6, 6}, {7, 6}};
  EXPECT_EQ(d.ticks, expected);
  EXPECT_EQ(d.end, record::ReadStatus::kEnd);
  EXPECT_EQ(d.stats.ticks_recorded, 7u);
  EXPECT_EQ(d.stats.ticks_lost, 0u);
  EXPECT_TRUE(d.stats.first_error.empty()) << d.stats.first_error;
}

TEST(DurableWriter, AStepWhoseMissionWasLostIsAGapAndTheNextMissionIsTaken) {
  // GIVEN mission 1 lost (never pushed: its ring was full), then mission 2
  auto ring = std::make_unique<TickRecordRing>();
  push_step(*ring, 1, 0);
  push_step(*ring, 2, 1);
  push_step(*ring, 3, 1);
  push_mission(*ring, 2, 9);
  push_step(*ring, 4, 2);
  // WHEN drained
  const Drained d = drain_to_file(*ring, "lost-mission");
  ASSERT_TRUE(d.error.empty()) << d.error;
  // THEN ticks 2 and 3 are a gap (a replay stops there), tick 4 runs on mission 2
  EXPECT_EQ(d.ticks, (std::vector<std::pair<std::uint64_t, std::uint32_t>>{{1, 0}, {kGapMark, 0}, {4, 9}}));
  EXPECT_EQ(d.end, record::ReadStatus::kEnd);
  EXPECT_EQ(d.stats.ticks_lost, 2u);
}

}  // namespace
}  // namespace flotilla
