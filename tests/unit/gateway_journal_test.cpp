// Tests of the gateway's journal (gateway/recording/mission_journal): what is written is read back
// bit for bit; a journal torn or damaged by the gateway's death keeps every record before the
// damage and is appended to after it; another mission's journal, a foreign file and a missing one
// are told apart; and a recorder rebuilt from the journal continues into the same record as one
// that was never interrupted (what a rejoining gateway relies on).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "gateway/recording/mission_journal.hpp"
#include "gateway/recording/mission_recorder.hpp"

namespace flotilla::gateway {
namespace {

const JournalMission kMission{4, 12000, 100.0};

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gateway_journal_test." + std::to_string(::getpid()) + "." + name))
      .string();
}

VesselTruth truth(std::int32_t vessel, std::uint64_t seq) {
  VesselTruth t;
  t.vessel_id = vessel;
  t.seq = seq;
  t.stamp_s = static_cast<double>(seq) / 100.0;
  t.eta = Pose(0.1 * static_cast<double>(seq), 1.0 / 3.0 * vessel, -0.25);
  t.nu = BodyVelocity(0.5, -1e-9, 2.0);
  t.tau_applied_n = Vector3(3.0, 4.0, std::nextafter(1.0, 2.0));
  t.watchdog_tripped = vessel == 3;
  t.commands_saturated = 1000 * seq + 7;
  t.lost_cause = vessel == 2 ? 1 : 0;
  t.lost_stamp_s = vessel == 2 ? 12.34 : 0.0;
  return t;
}

TelemetryRecord telemetry(std::int32_t vessel, std::uint64_t seq) {
  TelemetryRecord r;
  r.vessel_id = vessel;
  r.seq = seq;
  r.stamp_s = 0.2 * static_cast<double>(seq);
  r.mode = 2;
  r.transition_count = 3;
  r.recent_transition_count = 3;
  r.recent_transitions[2] = ModeTransitionRecord{1.25, 1, 2, 4};
  r.cycles = 1000 + seq;
  r.neighbour_count = 2;
  r.obstacle_count = 1;
  r.rejected_bad_stamp = 7;
  return r;
}

void expect_same(const VesselTruth& a, const VesselTruth& b) {
  EXPECT_EQ(a.vessel_id, b.vessel_id);
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.stamp_s, b.stamp_s);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_EQ(a.nu, b.nu);
  EXPECT_EQ(a.tau_applied_n, b.tau_applied_n);
  EXPECT_EQ(a.watchdog_tripped, b.watchdog_tripped);
  EXPECT_EQ(a.commands_saturated, b.commands_saturated);
  EXPECT_EQ(a.lost_cause, b.lost_cause);
  EXPECT_EQ(a.lost_stamp_s, b.lost_stamp_s);
}

// A journal with the start, 3 truth samples, 1 telemetry sample and 1 rejoin; returns its size.
std::uintmax_t write_sample_journal(const std::string& path) {
  JournalWriter writer;
  std::string error;
  EXPECT_TRUE(writer.create(path, kMission, error)) << error;
  writer.add(truth(1, 0));
  writer.add_start(JournalStart{2, 111, 222});
  writer.add(truth(2, 0));
  writer.add(telemetry(2, 5));
  writer.add(truth(3, 1));
  writer.add_rejoin(333);
  EXPECT_TRUE(writer.flush(error)) << error;
  writer.close();
  return std::filesystem::file_size(path);
}

TEST(GatewayJournal, WhatIsWrittenIsReadBackBitForBit) {
  const std::string path = temp_path("roundtrip");
  const std::uintmax_t size = write_sample_journal(path);
  JournalContent content;
  std::string why;
  ASSERT_EQ(read_journal(path, kMission, content, why), JournalRead::kOk) << why;
  ASSERT_EQ(content.truth.size(), 3u);
  expect_same(content.truth[0], truth(1, 0));
  expect_same(content.truth[1], truth(2, 0));
  expect_same(content.truth[2], truth(3, 1));
  ASSERT_EQ(content.telemetry.size(), 1u);
  const TelemetryRecord& r = content.telemetry[0];
  EXPECT_EQ(r.seq, 5u);
  EXPECT_EQ(r.stamp_s, 1.0);
  EXPECT_EQ(r.cycles, 1005u);
  EXPECT_EQ(r.recent_transitions[2].to_mode, 2);
  EXPECT_EQ(r.recent_transitions[2].reason, 4u);
  EXPECT_EQ(r.rejected_bad_stamp, 7u);
  EXPECT_EQ(r.obstacle_count, 1);
  ASSERT_TRUE(content.start.has_value());
  EXPECT_EQ(content.start->epoch, 2u);
  EXPECT_EQ(content.start->gateway_start_ns, 111);
  EXPECT_EQ(content.start->mission_start_ns, 222);
  EXPECT_EQ(content.rejoins_ns, std::vector<std::int64_t>{333});
  EXPECT_EQ(content.valid_bytes, size);
  EXPECT_EQ(content.damaged_bytes, 0u);
  std::filesystem::remove(path);
}

TEST(GatewayJournal, ATornTailIsDroppedAndAppendedAfter) {
  // GIVEN a journal whose last record (the rejoin) was cut in the middle by the writer's death
  const std::string path = temp_path("torn");
  const std::uintmax_t size = write_sample_journal(path);
  std::filesystem::resize_file(path, size - 5);
  JournalContent content;
  std::string why;
  ASSERT_EQ(read_journal(path, kMission, content, why), JournalRead::kOk) << why;
  // THEN everything before it is kept and the torn bytes are counted
  EXPECT_EQ(content.truth.size(), 3u);
  EXPECT_EQ(content.telemetry.size(), 1u);
  EXPECT_TRUE(content.rejoins_ns.empty());
  EXPECT_GT(content.damaged_bytes, 0u);
  EXPECT_EQ(content.valid_bytes + content.damaged_bytes, size - 5);
  // WHEN a writer reopens it there and appends
  JournalWriter writer;
  std::string error;
  ASSERT_TRUE(writer.reopen(path, content.valid_bytes, error)) << error;
  writer.add(truth(4, 1));
  ASSERT_TRUE(writer.flush(error)) << error;
  writer.close();
  // THEN the journal reads whole again, the new record after the old ones
  ASSERT_EQ(read_journal(path, kMission, content, why), JournalRead::kOk) << why;
  ASSERT_EQ(content.truth.size(), 4u);
  expect_same(content.truth[3], truth(4, 1));
  EXPECT_EQ(content.damaged_bytes, 0u);
  std::filesystem::remove(path);
}

TEST(GatewayJournal, ReadingStopsAtADamagedRecord) {
  // GIVEN one flipped bit in the second truth record (header 32 bytes, a truth record 117)
  const std::string path = temp_path("flip");
  write_sample_journal(path);
  {
    std::fstream file(path, std::ios::binary | std::ios::in | std::ios::out);
    file.seekp(32 + 117 + 27 + 50);  // after the first truth and the start record, inside the second truth
    char byte = 0;
    file.seekg(file.tellp());
    file.get(byte);
    file.seekp(32 + 117 + 27 + 50);
    file.put(static_cast<char>(byte ^ 0x10));
  }
  JournalContent content;
  std::string why;
  ASSERT_EQ(read_journal(path, kMission, content, why), JournalRead::kOk) << why;
  // THEN the records before it are kept, nothing from it on
  ASSERT_EQ(content.truth.size(), 1u);
  expect_same(content.truth[0], truth(1, 0));
  EXPECT_TRUE(content.start.has_value());
  EXPECT_TRUE(content.telemetry.empty());
  EXPECT_EQ(content.valid_bytes, 32u + 117u + 27u);
  std::filesystem::remove(path);
}

TEST(GatewayJournal, MissingForeignAndOtherMissionsJournalsAreToldApart) {
  JournalContent content;
  std::string why;
  EXPECT_EQ(read_journal(temp_path("absent"), kMission, content, why), JournalRead::kMissing);

  const std::string foreign = temp_path("foreign");
  std::ofstream(foreign) << "t_s,vessel,mode\n0,1,nominal\n";
  EXPECT_EQ(read_journal(foreign, kMission, content, why), JournalRead::kBad);
  EXPECT_NE(why.find("not a gateway journal"), std::string::npos) << why;
  std::filesystem::remove(foreign);

  const std::string other = temp_path("other");
  write_sample_journal(other);
  EXPECT_EQ(read_journal(other, JournalMission{16, 12000, 100.0}, content, why), JournalRead::kBad);
  EXPECT_NE(why.find("another mission"), std::string::npos) << why;
  EXPECT_NE(why.find(other), std::string::npos) << "names the file: " << why;

  // A damaged header is refused, not read as an empty journal
  {
    std::fstream file(other, std::ios::binary | std::ios::in | std::ios::out);
    file.seekp(10);
    file.put('\x7f');
  }
  EXPECT_EQ(read_journal(other, kMission, content, why), JournalRead::kBad);
  EXPECT_NE(why.find("header"), std::string::npos) << why;
  std::filesystem::remove(other);
}

TEST(GatewayJournal, ARecorderRebuiltFromTheJournalContinuesIntoTheSameRecord) {
  // GIVEN the paper's fleet for 3 s; one recorder sees every tick, another (the gateway that
  // was lost at t = 1.2 s) journals until then and is rebuilt from the journal
  auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml",
                              {"duration_s=3", "output.sample_period_s=0.5"});
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
  const GatewayConfig config = gateway_config(std::get<Scenario>(loaded), ClockMode::kLockstep);
  const std::string path = temp_path("replay");
  const JournalMission mission{4, 300, 100.0};
  MissionRecorder whole(config);
  JournalWriter writer;
  std::string error;
  ASSERT_TRUE(writer.create(path, mission, error)) << error;
  const auto sample = [](std::int32_t v, std::uint64_t k) {
    VesselTruth t = truth(v, k);
    t.eta = Pose(std::sin(0.01 * static_cast<double>(k)) + 5.0 * v, 0.02 * static_cast<double>(k), 0.0);
    return t;
  };
  for (std::uint64_t k = 0; k <= 120; ++k) {
    for (std::int32_t v = 1; v <= 4; ++v) {
      whole.add_truth(sample(v, k));
      writer.add(sample(v, k));
    }
    whole.process();
  }
  ASSERT_TRUE(writer.flush(error)) << error;
  writer.close();

  // WHEN the rebuilt recorder replays the journal and then gets the plant's history of the last
  // 50 ticks before the loss (already journaled) and every tick after it
  JournalContent content;
  ASSERT_EQ(read_journal(path, mission, content, error), JournalRead::kOk) << error;
  MissionRecorder rebuilt(config);
  for (const VesselTruth& t : content.truth) rebuilt.add_truth(t);
  rebuilt.process();
  for (std::uint64_t k = 71; k <= 300; ++k) {
    for (std::int32_t v = 1; v <= 4; ++v) {
      if (k > 120) whole.add_truth(sample(v, k));
      rebuilt.add_truth(sample(v, k));
    }
    whole.process();
    rebuilt.process();
  }
  // THEN both are complete with the same rows and no missing sample
  EXPECT_TRUE(whole.complete());
  EXPECT_TRUE(rebuilt.complete());
  EXPECT_EQ(rebuilt.assembler().samples_missing(), 0u);
  EXPECT_EQ(rebuilt.ticks_recorded(), whole.ticks_recorded());
  const auto& a = whole.run().rows();
  const auto& b = rebuilt.run().rows();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), 7u * 4u);
  for (std::size_t r = 0; r < a.size(); ++r) {
    EXPECT_EQ(a[r].t_s, b[r].t_s);
    EXPECT_EQ(a[r].vessel, b[r].vessel);
    EXPECT_EQ(a[r].eta, b[r].eta);
  }
  EXPECT_EQ(rebuilt.latest().min_distance_m, whole.latest().min_distance_m);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace flotilla::gateway
