// The tick record (firmware/executive/tick_record.hpp): a round trip keeps every field's bits,
// an unchanged mission is carried over, and a flipped bit, a cut stream, a gap or another
// version is reported as such. A recorded run of the executive replays bit for bit.
#include "firmware/executive/tick_record.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

namespace flotilla::record {
namespace {

struct MemorySink final : ByteSink {
  bool write(const void* data, std::size_t size) noexcept override {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + size);
    return true;
  }
  std::vector<std::uint8_t> bytes;
};

struct MemorySource final : ByteSource {
  explicit MemorySource(const std::vector<std::uint8_t>& b) : bytes(b) {}
  bool read(void* data, std::size_t size) noexcept override {
    if (position + size > bytes.size()) return false;
    std::memcpy(data, bytes.data() + position, size);
    position += size;
    return true;
  }
  const std::vector<std::uint8_t>& bytes;
  std::size_t position = 0;
};

ExecutiveConfig test_config() {
  ExecutiveConfig c;
  c.vessel_id = 3;
  c.controller.virtual_control = VirtualControl::kBounded;
  c.controller.potential.kind = PotentialKind::kLocal;
  c.controller.potential.sensing_radius_m = 7.25;
  c.controller.output_limits.enabled = true;
  c.controller.reentry.enabled = true;
  c.controller.adaptation.theta_hat_max_norm = 120.0;
  c.theta_hat_initial = ParameterVector::LinSpaced(0.1, 1.9);
  c.checkpoint_valid = true;
  c.checkpoint_stamp_s = 12.5;
  c.sensor_recovery_ns = 200'000'000;
  return c;
}

MissionSnapshot test_mission(int vessels) {
  MissionSnapshot m;
  m.valid = true;
  m.epoch = 2;
  m.state = 1;
  m.vessel_count = vessels;
  m.duration_s = 120.0;
  m.formation.vessel_count = vessels;
  m.formation.phase_count = 2;
  m.formation.phases[1].effective_from_s = 60.0;
  for (int i = 0; i < vessels; ++i) {
    m.formation.phases[0].offsets_m[static_cast<std::size_t>(i)] = Vector2(2.0 * i, -1.0 * i);
    m.formation.phases[1].offsets_m[static_cast<std::size_t>(i)] = Vector2(-3.0 * i, 0.5);
  }
  return m;
}

// Tick k's inputs: the own vessel moving on a line, two neighbours one tick late.
TickEntry test_tick(std::uint64_t k, const MissionSnapshot& mission) {
  TickEntry e;
  e.tick_index = k + 1;
  e.inputs.now_ns = static_cast<std::int64_t>(k) * 10'000'000;
  const double t = 0.01 * static_cast<double>(k);
  e.inputs.sensor = SensorSample{true, true, k, t, 123456789 + static_cast<std::int64_t>(k), e.inputs.now_ns,
                                 Pose(0.1 * t, 0.2 + 0.01 * t, 0.05), BodyVelocity(0.1, 0.01, 0.0), k};
  e.inputs.neighbours.count = 2;
  for (int j = 0; j < 2; ++j) {
    e.inputs.neighbours.entries[static_cast<std::size_t>(j)] =
        NeighbourSample{1 + j, k > 0 ? k - 1 : 0, t - 0.01, e.inputs.now_ns - 10'000'000,
                        Pose(1.0 + j + 0.1 * t, -2.0 * j, 0.1 * j), BodyVelocity(0.1, 0.0, 0.0)};
  }
  e.inputs.mission = mission;
  return e;
}

TEST(TickRecord, HeaderRoundTripKeepsTheExecutiveConfiguration) {
  MemorySink sink;
  RecordWriter writer(sink);
  ASSERT_TRUE(writer.begin(StreamKind::kTicks, test_config()));
  MemorySource source(sink.bytes);
  RecordReader reader(source);
  StreamKind kind{};
  ExecutiveConfig back;
  ASSERT_EQ(reader.begin(kind, back), ReadStatus::kOk);
  EXPECT_EQ(kind, StreamKind::kTicks);
  const ExecutiveConfig c = test_config();
  EXPECT_EQ(back.vessel_id, 3);
  EXPECT_EQ(back.controller.virtual_control, VirtualControl::kBounded);
  EXPECT_EQ(back.controller.potential.kind, PotentialKind::kLocal);
  EXPECT_EQ(back.controller.potential.sensing_radius_m, 7.25);
  EXPECT_TRUE(back.controller.output_limits.enabled);
  EXPECT_TRUE(back.controller.reentry.enabled);
  EXPECT_EQ(back.theta_hat_initial, c.theta_hat_initial);
  EXPECT_TRUE(back.checkpoint_valid);
  EXPECT_EQ(back.checkpoint_stamp_s, 12.5);
  EXPECT_EQ(back.sensor_recovery_ns, 200'000'000);
  // Re-encoding what was read gives the same bytes: no field is lost or reordered.
  MemorySink again;
  RecordWriter rewriter(again);
  ASSERT_TRUE(rewriter.begin(StreamKind::kTicks, back));
  EXPECT_EQ(again.bytes, sink.bytes);
}

TEST(TickRecord, TicksRoundTripBitForBitAndAnUnchangedMissionIsWrittenOnce) {
  const MissionSnapshot mission = test_mission(3);
  MemorySink sink;
  RecordWriter writer(sink);
  ASSERT_TRUE(writer.begin(StreamKind::kTicks, test_config()));
  const std::size_t header_bytes = sink.bytes.size();
  ASSERT_TRUE(writer.write_tick(test_tick(0, mission)));
  const std::size_t first_tick_bytes = sink.bytes.size() - header_bytes;
  ASSERT_TRUE(writer.write_tick(test_tick(1, mission)));
  EXPECT_LT(sink.bytes.size() - header_bytes - first_tick_bytes, first_tick_bytes - 150);  // no mission (~200 bytes) the second time
  MissionSnapshot stopped = mission;
  stopped.state = 2;
  ASSERT_TRUE(writer.write_tick(test_tick(2, stopped)));

  MemorySource source(sink.bytes);
  RecordReader reader(source);
  StreamKind kind{};
  auto config = std::make_unique<ExecutiveConfig>();
  ASSERT_EQ(reader.begin(kind, *config), ReadStatus::kOk);
  TickEntry entry;
  for (std::uint64_t k = 0; k < 3; ++k) {
    ASSERT_EQ(reader.next_tick(entry), ReadStatus::kOk) << k;
    const TickEntry expected = test_tick(k, k == 2 ? stopped : mission);
    EXPECT_EQ(entry.tick_index, expected.tick_index);
    EXPECT_EQ(entry.inputs.now_ns, expected.inputs.now_ns);
    EXPECT_EQ(entry.inputs.sensor.eta, expected.inputs.sensor.eta);
    EXPECT_EQ(entry.inputs.sensor.plant_send_ns, expected.inputs.sensor.plant_send_ns);
    ASSERT_EQ(entry.inputs.neighbours.count, 2);
    EXPECT_EQ(entry.inputs.neighbours.entries[1].eta, expected.inputs.neighbours.entries[1].eta);
    EXPECT_EQ(entry.inputs.mission.state, expected.inputs.mission.state);
    EXPECT_EQ(entry.inputs.mission.formation.phases[1].offsets_m[2], expected.inputs.mission.formation.phases[1].offsets_m[2]);
    EXPECT_EQ(entry.inputs.mission.formation.phases[1].effective_from_s, 60.0);
  }
  EXPECT_EQ(reader.next_tick(entry), ReadStatus::kEnd);
}

// The largest tick the capacities allow: every neighbour listed and a changed mission of
// kMaxVessels offsets in kMaxFormationPhases phases (4096-byte blocks refused it).
TEST(TickRecord, TheLargestFleetsFullTickRoundTrips) {
  MissionSnapshot mission = test_mission(kMaxVessels);
  mission.formation.phase_count = kMaxFormationPhases;
  TickEntry tick = test_tick(0, mission);
  tick.inputs.neighbours.count = kMaxNeighbours;
  for (int j = 0; j < kMaxNeighbours; ++j) {
    tick.inputs.neighbours.entries[static_cast<std::size_t>(j)] =
        NeighbourSample{2 + j, 7, 0.07, 5, Pose(1.0 * j, -0.5 * j, 0.01 * j), BodyVelocity(0.1, 0.2, 0.3)};
  }
  MemorySink sink;
  RecordWriter writer(sink);
  ASSERT_TRUE(writer.begin(StreamKind::kTicks, test_config()));
  ASSERT_TRUE(writer.write_tick(tick));
  MemorySource source(sink.bytes);
  RecordReader reader(source);
  StreamKind kind{};
  auto config = std::make_unique<ExecutiveConfig>();
  ASSERT_EQ(reader.begin(kind, *config), ReadStatus::kOk);
  auto back = std::make_unique<TickEntry>();
  ASSERT_EQ(reader.next_tick(*back), ReadStatus::kOk);
  ASSERT_EQ(back->inputs.neighbours.count, kMaxNeighbours);
  EXPECT_EQ(back->inputs.neighbours.entries[kMaxNeighbours - 1].eta, tick.inputs.neighbours.entries[kMaxNeighbours - 1].eta);
  EXPECT_EQ(back->inputs.mission.formation.phase_count, kMaxFormationPhases);
  EXPECT_EQ(back->inputs.mission.formation.phases[kMaxFormationPhases - 1].offsets_m[kMaxVessels - 1],
            mission.formation.phases[kMaxFormationPhases - 1].offsets_m[kMaxVessels - 1]);
}

TEST(TickRecord, AFlippedBitACutStreamAGapAndAnotherVersionAreReported) {
  const MissionSnapshot mission = test_mission(2);
  MemorySink sink;
  RecordWriter writer(sink);
  ASSERT_TRUE(writer.begin(StreamKind::kTicks, test_config()));
  ASSERT_TRUE(writer.write_tick(test_tick(0, mission)));
  ASSERT_TRUE(writer.write_gap(7));
  auto read_all = [](const std::vector<std::uint8_t>& bytes, ReadStatus& begin) {
    MemorySource source(bytes);
    RecordReader reader(source);
    StreamKind kind{};
    auto config = std::make_unique<ExecutiveConfig>();
    begin = reader.begin(kind, *config);
    std::vector<ReadStatus> statuses;
    TickEntry entry;
    for (int k = 0; k < 3; ++k) statuses.push_back(reader.next_tick(entry));
    return statuses;
  };
  ReadStatus begin{};
  EXPECT_EQ(read_all(sink.bytes, begin), (std::vector<ReadStatus>{ReadStatus::kOk, ReadStatus::kGap, ReadStatus::kEnd}));
  std::vector<std::uint8_t> flipped = sink.bytes;
  flipped[flipped.size() - 40] ^= 0x10;  // inside the tick block
  EXPECT_EQ(read_all(flipped, begin)[0], ReadStatus::kCorrupt);
  std::vector<std::uint8_t> cut(sink.bytes.begin(), sink.bytes.end() - 30);
  EXPECT_EQ(read_all(cut, begin)[0], ReadStatus::kTruncated);
  std::vector<std::uint8_t> other = sink.bytes;
  other[5 + 4] = 99;  // the version, after the tag, the size and the magic
  read_all(other, begin);
  EXPECT_EQ(begin, ReadStatus::kCorrupt);  // the header's CRC no longer matches
}

TEST(TickRecord, ARecordedExecutiveRunReplaysBitForBit) {
  const MissionSnapshot mission = test_mission(3);
  auto live = std::make_unique<VesselExecutive>(test_config());
  MemorySink sink;
  RecordWriter writer(sink);
  ASSERT_TRUE(writer.begin(StreamKind::kTicks, test_config()));
  for (std::uint64_t k = 0; k < 500; ++k) {
    TickEntry e = test_tick(k, mission);
    if (k >= 200 && k < 260) e.inputs.sensor.received_ns -= 400'000'000;  // a stale sensor: failsafe and re-entry
    e.outputs = tick_outputs(live->step(e.inputs.sensor, e.inputs.neighbours, e.inputs.mission, e.inputs.now_ns));
    ASSERT_TRUE(writer.write_tick(e));
  }
  MemorySource source(sink.bytes);
  RecordReader reader(source);
  StreamKind kind{};
  auto config = std::make_unique<ExecutiveConfig>();
  ASSERT_EQ(reader.begin(kind, *config), ReadStatus::kOk);
  auto replay = std::make_unique<VesselExecutive>(*config);
  TickEntry entry;
  int ticks = 0, failsafe = 0;
  while (reader.next_tick(entry) == ReadStatus::kOk) {
    const TickOutputs out = tick_outputs(replay->step(entry.inputs.sensor, entry.inputs.neighbours, entry.inputs.mission,
                                                      entry.inputs.now_ns));
    ASSERT_EQ(std::memcmp(out.tau_n.data(), entry.outputs.tau_n.data(), sizeof(double) * 3), 0) << ticks;
    ASSERT_EQ(std::memcmp(out.theta_hat.data(), entry.outputs.theta_hat.data(), sizeof(double) * kParameterCount), 0) << ticks;
    ASSERT_EQ(out.mode, entry.outputs.mode) << ticks;
    ASSERT_EQ(out.mode_reasons, entry.outputs.mode_reasons) << ticks;
    failsafe += out.mode == VesselMode::kFailsafe;
    ++ticks;
  }
  EXPECT_EQ(ticks, 500);
  EXPECT_GT(failsafe, 50);  // the run went through failsafe and back
  EXPECT_NE(theta_hat_digest(entry.outputs.theta_hat), theta_hat_digest(test_config().theta_hat_initial));
}

}  // namespace
}  // namespace flotilla::record
