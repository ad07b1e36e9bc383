// Tests of the gateway's recording layer (gateway/recording, no DDS): assembling the plant's
// truth into complete ticks and turning ticks into trajectory rows. The telemetry log and the
// start-up tracker: gateway_telemetry_log_test.cpp.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "common/results/run_recorder.hpp"
#include "firmware/control/reference.hpp"
#include "gateway/recording/mission_recorder.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {
namespace {

constexpr double kExact = 1e-12;

VesselTruth truth(std::int32_t vessel, std::uint64_t seq, double x_m = 0.0) {
  VesselTruth t;
  t.vessel_id = vessel;
  t.seq = seq;
  t.stamp_s = static_cast<double>(seq) / 100.0;
  t.eta = Pose(x_m, 10.0 * vessel, 0.0);
  return t;
}

std::vector<std::uint64_t> drain_seqs(TruthAssembler& assembler) {
  std::vector<std::uint64_t> seqs;
  CompleteTick tick;
  while (assembler.pop_complete(tick)) {
    seqs.push_back(tick.seq);
    for (std::size_t i = 0; i < tick.vessels.size(); ++i) {
      EXPECT_EQ(tick.vessels[i].vessel_id, static_cast<std::int32_t>(i + 1)) << "vessel 1 first, in id order";
      EXPECT_EQ(tick.vessels[i].seq, tick.seq);
    }
  }
  return seqs;
}

TEST(TruthAssembler, TickCompletesWhenEveryVesselDeliveredItAndMovedOn) {
  // GIVEN three vessels; WHEN each delivers tick 0 in a different order
  TruthAssembler assembler(3, 10);
  EXPECT_EQ(assembler.add(truth(2, 0)), TruthOutcome::kAccepted);
  EXPECT_EQ(assembler.add(truth(3, 0)), TruthOutcome::kAccepted);
  EXPECT_EQ(assembler.add(truth(1, 0)), TruthOutcome::kAccepted);
  // THEN tick 0 waits: a repeat of it may still come
  EXPECT_TRUE(drain_seqs(assembler).empty());
  // WHEN every vessel delivers tick 1, THEN tick 0 is complete (tick 1 now waits)
  for (int v = 1; v <= 3; ++v) assembler.add(truth(v, 1));
  EXPECT_EQ(drain_seqs(assembler), (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(assembler.last_complete_seq(), 0u);
  EXPECT_EQ(assembler.samples_missing(), 0u);
}

TEST(TruthAssembler, RepeatedWaitingSamplesAreReplacedByTheMissionsTickZero) {
  // GIVEN the plant repeating tick 0 while the mission waits (zero thrust)
  TruthAssembler assembler(2, 5);
  for (int repeat = 0; repeat < 3; ++repeat) {
    for (int v = 1; v <= 2; ++v) assembler.add(truth(v, 0, 0.0));
  }
  // WHEN the mission's tick 0 arrives (with thrust) and then tick 1
  for (int v = 1; v <= 2; ++v) {
    VesselTruth t = truth(v, 0, 0.0);
    t.tau_applied_n = Vector3(1.0, 2.0, 3.0);
    EXPECT_EQ(assembler.add(t), TruthOutcome::kReplaced);
  }
  for (int v = 1; v <= 2; ++v) assembler.add(truth(v, 1));
  // THEN tick 0 holds the mission's samples
  CompleteTick tick;
  ASSERT_TRUE(assembler.pop_complete(tick));
  EXPECT_EQ(tick.seq, 0u);
  EXPECT_NEAR(tick.vessels[0].tau_applied_n(0), 1.0, kExact);
  EXPECT_NEAR(tick.vessels[1].tau_applied_n(2), 3.0, kExact);
  // AND a late repeat of tick 0 is refused as too old
  EXPECT_EQ(assembler.add(truth(1, 0)), TruthOutcome::kTooOld);
}

TEST(TruthAssembler, BatchesPerVesselCompleteInSeqOrder) {
  // GIVEN samples taken vessel by vessel (a reader's take returns one instance after another)
  TruthAssembler assembler(3, 20);
  for (int v = 1; v <= 3; ++v) {
    for (std::uint64_t k = 0; k <= 20; ++k) assembler.add(truth(v, k));
  }
  // THEN every tick, the final one too, completes once, in order
  std::vector<std::uint64_t> expected;
  for (std::uint64_t k = 0; k <= 20; ++k) expected.push_back(k);
  EXPECT_EQ(drain_seqs(assembler), expected);
  EXPECT_TRUE(assembler.final_complete());
  EXPECT_EQ(assembler.pending_ticks(), 0u);
}

TEST(TruthAssembler, IncompleteTicksAreGivenUpAndCountedWhenNewerOnesComplete) {
  // GIVEN 2 vessels; tick 1 lacks vessel 2, tick 2 was never seen at all
  TruthAssembler assembler(2, 10);
  for (int v = 1; v <= 2; ++v) assembler.add(truth(v, 0));
  assembler.add(truth(1, 1));
  for (std::uint64_t k = 3; k <= 4; ++k) {
    for (int v = 1; v <= 2; ++v) assembler.add(truth(v, k));
  }
  // THEN ticks 0 and 3 complete; 1 (one sample) and 2 (two samples) are given up
  EXPECT_EQ(drain_seqs(assembler), (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(assembler.samples_missing(), 3u);
  EXPECT_EQ(assembler.ticks_incomplete(), 2u);
  // AND a straggler of a given-up tick is refused
  EXPECT_EQ(assembler.add(truth(2, 1)), TruthOutcome::kTooOld);
}

TEST(TruthAssembler, RefusesBadIdsAndSeqsBeyondTheFinalTick) {
  TruthAssembler assembler(2, 10);
  EXPECT_EQ(assembler.add(truth(0, 1)), TruthOutcome::kBadVessel);
  EXPECT_EQ(assembler.add(truth(3, 1)), TruthOutcome::kBadVessel);
  EXPECT_EQ(assembler.add(truth(1, 11)), TruthOutcome::kBeyondFinal);
  EXPECT_EQ(assembler.pending_ticks(), 0u);
}

TEST(TruthAssembler, MemoryIsBoundedWhenAVesselIsSilent) {
  // GIVEN vessel 2 silent: no tick can complete; WHEN vessel 1 delivers 100 ticks with room for 8
  TruthAssembler assembler(2, 1000, 8);
  for (std::uint64_t k = 0; k < 100; ++k) assembler.add(truth(1, k));
  // THEN at most 8 are held and the given-up ones are counted
  EXPECT_LE(assembler.pending_ticks(), 8u);
  EXPECT_EQ(assembler.samples_missing(), 92u);
}

TEST(SampleSchedule, RecordsEveryPeriodAndTheFinalTick) {
  // GIVEN 120 s at 100 Hz sampled every 0.5 s; THEN 241 sample times
  const SampleSchedule schedule = SampleSchedule::make(120.0, 0.5, 100.0);
  EXPECT_EQ(schedule.stride, 50u);
  EXPECT_EQ(schedule.final_seq, 12000u);
  int count = 0;
  for (std::uint64_t k = 0; k <= schedule.final_seq; ++k) count += schedule.records(k) ? 1 : 0;
  EXPECT_EQ(count, 241);
  // AND a final tick off the period grid is recorded too
  const SampleSchedule odd = SampleSchedule::make(1.23, 0.5, 100.0);
  EXPECT_TRUE(odd.records(123));
  EXPECT_FALSE(odd.records(122));
  EXPECT_NEAR(odd.time_s(123), 1.23, kExact);
}

class MissionRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml",
                                {"duration_s=2", "output.sample_period_s=0.5"});
    ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
    scenario_ = std::get<Scenario>(loaded);
  }
  // Every vessel exactly on its reference at every tick 0..final.
  void feed_ideal_fleet(MissionRecorder& recorder) {
    const double rate_hz = scenario_.firmware.control_rate_hz;
    const auto final_seq = static_cast<std::uint64_t>(std::llround(scenario_.duration_s * rate_hz));
    for (std::uint64_t k = 0; k <= final_seq; ++k) {
      const double t_s = static_cast<double>(k) / rate_hz;
      const ReferenceState origin = evaluate_reference(scenario_.reference, t_s);
      for (const VesselSpec& v : scenario_.vessels) {
        VesselTruth t;
        t.vessel_id = v.id;
        t.seq = k;
        t.stamp_s = t_s;
        t.eta = reference_for_offset(origin, scenario_.formation.offset(v.id, t_s)).eta_d;
        t.tau_applied_n = Vector3(1.0, 0.0, 0.0);
        recorder.add_truth(t);
      }
      recorder.process();
    }
  }
  Scenario scenario_;
};

TEST_F(MissionRecorderTest, RowsAtSampleTimesVesselOneFirstWithTheReference) {
  // GIVEN a 2 s mission of 4 vessels that fly exactly on their references
  MissionRecorder recorder(gateway_config(scenario_, ClockMode::kLockstep));
  feed_ideal_fleet(recorder);
  // THEN it is complete with 5 sample times (0, 0.5, 1, 1.5, 2) of 4 rows each
  EXPECT_TRUE(recorder.complete());
  EXPECT_EQ(recorder.ticks_recorded(), 201u);
  EXPECT_EQ(recorder.sample_times_recorded(), 5u);
  const auto& rows = recorder.run().rows();
  ASSERT_EQ(rows.size(), 20u);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    EXPECT_NEAR(rows[r].t_s, 0.5 * static_cast<double>(r / 4), kExact);
    EXPECT_EQ(rows[r].vessel, static_cast<std::int32_t>(r % 4 + 1));
    EXPECT_NEAR((rows[r].eta - rows[r].eta_d).norm(), 0.0, kExact);
    EXPECT_NEAR(rows[r].tau_n(0), 1.0, kExact);
  }
  // AND the status snapshot and metrics say: on the reference, separated as the formation
  EXPECT_NEAR(recorder.latest().max_pos_error_m, 0.0, kExact);
  EXPECT_NEAR(recorder.latest().t_s, 2.0, kExact);
  double min_offset_distance_m = 1e9;
  for (std::size_t i = 0; i < scenario_.vessels.size(); ++i) {
    for (std::size_t j = i + 1; j < scenario_.vessels.size(); ++j) {
      min_offset_distance_m =
          std::min(min_offset_distance_m, (scenario_.vessels[i].offset_m - scenario_.vessels[j].offset_m).norm());
    }
  }
  EXPECT_NEAR(recorder.latest().min_distance_m, min_offset_distance_m, 1e-9);
  for (const Metric& m : recorder.run().metrics()) {
    if (m.name == "final_pos_error_m") {
      EXPECT_NEAR(m.values.at(0), 0.0, 1e-9);
    }
    if (m.name == "min_pairwise_distance_m") {
      EXPECT_NEAR(m.values.at(0), min_offset_distance_m, 1e-9);
    }
  }
}

TEST_F(MissionRecorderTest, TrajectoryCsvHasTheCommonHeader) {
  MissionRecorder recorder(gateway_config(scenario_, ClockMode::kLockstep));
  feed_ideal_fleet(recorder);
  const std::string path = (std::filesystem::temp_directory_path() / ("gateway_recording_test_trajectory." + std::to_string(::getpid()) + ".csv")).string();
  std::string error;
  ASSERT_TRUE(recorder.run().write_trajectory_csv(path, error)) << error;
  std::ifstream file(path);
  std::string header;
  std::getline(file, header);
  EXPECT_EQ(header, "t_s,vessel,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,x_d_m,y_d_m,psi_d_rad,tau_x_n,tau_y_n,tau_n_nm");
  int lines = 0;
  for (std::string line; std::getline(file, line);) ++lines;
  EXPECT_EQ(lines, 20);
  std::filesystem::remove(path);
}

TEST_F(MissionRecorderTest, ADivergedVesselShowsAsNaNInTheSnapshot) {
  // GIVEN vessels 10 m apart, where vessel 3's state is NaN at tick 1 (a diverged plant)
  MissionRecorder recorder(gateway_config(scenario_, ClockMode::kLockstep));
  const auto feed_tick = [&](std::uint64_t k) {
    for (const VesselSpec& v : scenario_.vessels) {
      VesselTruth t;
      t.vessel_id = v.id;
      t.seq = k;
      t.eta = Pose(10.0 * v.id, 0.0, 0.0);
      if (v.id == 3 && k == 1) t.eta(0) = std::nan("");
      recorder.add_truth(t);
    }
  };
  feed_tick(0);
  feed_tick(1);
  recorder.process();
  // THEN tick 0 (complete once tick 1 began) is finite
  EXPECT_EQ(recorder.ticks_recorded(), 1u);
  EXPECT_NEAR(recorder.latest().min_distance_m, 10.0, kExact);
  // WHEN tick 1 completes, THEN its distance and error are NaN, not the others' minimum
  feed_tick(2);
  recorder.process();
  EXPECT_EQ(recorder.ticks_recorded(), 2u);
  EXPECT_TRUE(std::isnan(recorder.latest().min_distance_m));
  EXPECT_TRUE(std::isnan(recorder.latest().max_pos_error_m));
}

TEST_F(MissionRecorderTest, ALostVesselIsListedOnceWithItsTimeAndCauseAndSaturationIsCountedPerVessel) {
  // GIVEN vessel 2 lost at 0.015 s (speed beyond bounds) from tick 2 on, and vessel 4's commands
  // saturated 3 and then 5 times
  MissionRecorder recorder(gateway_config(scenario_, ClockMode::kLockstep));
  const auto feed_tick = [&](std::uint64_t k) {
    for (const VesselSpec& v : scenario_.vessels) {
      VesselTruth t;
      t.vessel_id = v.id;
      t.seq = k;
      t.eta = Pose(10.0 * v.id, 0.0, 0.0);
      if (v.id == 2 && k >= 2) {
        t.lost_cause = 2;
        t.lost_stamp_s = 0.015;
      }
      if (v.id == 4) t.commands_saturated = k < 2 ? 3 : 5;
      recorder.add_truth(t);
    }
  };
  for (std::uint64_t k = 0; k < 6; ++k) feed_tick(k);
  recorder.process();
  // THEN the loss is listed once, with the plant's time and cause, and counted in the snapshot
  ASSERT_EQ(recorder.lost_vessels().size(), 1u);
  EXPECT_EQ(recorder.lost_vessels()[0].vessel_id, 2);
  EXPECT_EQ(recorder.lost_vessels()[0].t_s, 0.015);
  EXPECT_STREQ(lost_cause_name(recorder.lost_vessels()[0].cause), "speed beyond bounds");
  EXPECT_EQ(recorder.latest().lost, 1);
  // AND the saturation counts are the newest tick's, per vessel
  EXPECT_EQ(recorder.commands_saturated(), (std::vector<double>{0.0, 0.0, 0.0, 5.0}));
  EXPECT_STREQ(lost_cause_name(9), "unknown");
}

// ---- metrics over windows (common/results/run_recorder) ----------------------------------------

TEST(RunMetrics, AWindowWithNoDataIsNullAndFailsItsCheckUnlessTheRunWasPlannedShorter) {
  // GIVEN a record of two vessels that stops at 20 s (a mission stopped early)
  FormationSchedule formation;
  formation.phase_count = 1;
  formation.vessel_count = 2;
  RunRecorder run(formation);
  for (int k = 0; k <= 20; ++k) {
    for (std::int32_t vessel : {1, 2}) {
      TrajectoryRow row;
      row.t_s = k;
      row.vessel = vessel;
      row.eta << 4.0 * vessel, 0.0, 0.0;
      row.eta_d << 4.0 * vessel + 0.01, 0.0, 0.0;
      run.add_row(row);
    }
  }
  const std::vector<Metric> metrics = run.metrics();
  const auto metric = [&](const std::string& name) {
    return *std::find_if(metrics.begin(), metrics.end(), [&](const Metric& m) { return m.name == name; });
  };
  // THEN the metric over the window after 30 s has no value, and says why; the one after 10 s has one
  EXPECT_TRUE(metric("max_pos_error_after_30s_m").values.empty());
  EXPECT_EQ(metric("max_pos_error_after_30s_m").empty_window, "no data in its window (no sample at or after 30 s)");
  ASSERT_EQ(metric("max_pos_error_after_10s_m").values.size(), 1u);
  EXPECT_NEAR(metric("max_pos_error_after_10s_m").values[0], 0.01, 1e-12);

  // WHEN checked as a 120 s mission: the check fails with a note (0 over no data never passes)
  MetricCheck check;
  check.metric = "max_pos_error_after_30s_m";
  check.max = 0.05;
  const CheckResult planned_long = evaluate_checks(metrics, {check}, 120.0)[0];
  EXPECT_FALSE(planned_long.pass);
  EXPECT_TRUE(planned_long.applicable);
  EXPECT_NE(planned_long.note.find("no sample at or after 30 s"), std::string::npos) << planned_long.note;
  // WHEN the run was planned to last 20 s: not applicable, said so, and counted against nothing
  const CheckResult planned_short = evaluate_checks(metrics, {check}, 20.0)[0];
  EXPECT_FALSE(planned_short.applicable);
  EXPECT_NE(planned_short.note.find("not applicable"), std::string::npos) << planned_short.note;

  // AND metrics.json writes the value as null, the check's pass false and its note
  const std::string path = (std::filesystem::temp_directory_path() / ("flotilla_run_metrics_test." + std::to_string(::getpid()) + ".json")).string();
  std::string error;
  ASSERT_TRUE(write_metrics_json(path, "t", {}, metrics, {planned_long}, error)) << error;
  std::ifstream in(path);
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_TRUE(doc["max_pos_error_after_30s_m"].is_null()) << doc;
  ASSERT_EQ(doc["checks"].size(), 1u);
  EXPECT_EQ(doc["checks"][0]["pass"], false);
  EXPECT_TRUE(doc["checks"][0]["value"].is_null());
  EXPECT_EQ(doc["checks"][0]["note"].get<std::string>().rfind("no value: no data in its window", 0), 0u) << doc;
  EXPECT_EQ(doc["pass"], false);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace flotilla::gateway
