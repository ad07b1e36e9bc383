#include "gateway/recording/startup_tracker.hpp"

#include <algorithm>
#include <utility>

namespace flotilla::gateway {
namespace {

int count_true(const std::vector<bool>& flags) { return static_cast<int>(std::count(flags.begin(), flags.end(), true)); }

// "2, 4": the vessels whose flag is false.
std::string ids_without(const std::vector<bool>& flags) {
  std::string ids;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    if (!flags[i]) ids += (ids.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  return ids;
}

}  // namespace

StartupTracker::StartupTracker(int vessel_count, std::vector<int> expected)
    : vessel_count_(std::max(vessel_count, 1)),
      expected_(std::move(expected)),
      vessels_(static_cast<std::size_t>(vessel_count_)),
      truth_(static_cast<std::size_t>(vessel_count_), false),
      commands_heard_(static_cast<std::size_t>(vessel_count_), false) {
  if (expected_.empty()) expected_.assign(static_cast<std::size_t>(vessel_count_), vessel_count_ - 1);
  expected_.resize(static_cast<std::size_t>(vessel_count_), 0);
}

void StartupTracker::note_telemetry(const TelemetryRecord& telemetry) {
  if (telemetry.vessel_id < 1 || telemetry.vessel_id > vessel_count_) return;
  vessels_[static_cast<std::size_t>(telemetry.vessel_id - 1)] =
      VesselReport{telemetry.neighbour_count, telemetry.mission_epoch >= 1, telemetry.sensor_heard};
}

void StartupTracker::note_truth(const VesselTruth& truth) {
  if (truth.vessel_id < 1 || truth.vessel_id > vessel_count_) return;
  const auto i = static_cast<std::size_t>(truth.vessel_id - 1);
  truth_[i] = true;
  commands_heard_[i] = commands_heard_[i] || truth.commands_heard;
}

bool StartupTracker::up(std::size_t i) const {
  const VesselReport& v = vessels_[i];
  return v.neighbours == expected_[i] && v.holds_mission && v.sensor_heard;
}

int StartupTracker::vessels_up() const {
  int count = 0;
  for (std::size_t i = 0; i < vessels_.size(); ++i) count += up(i);
  return count;
}

int StartupTracker::vessels_heard() const {
  return static_cast<int>(std::count_if(vessels_.begin(), vessels_.end(), [](const VesselReport& v) { return v.neighbours >= 0; }));
}

bool StartupTracker::plant_up() const { return count_true(truth_) == vessel_count_ && count_true(commands_heard_) == vessel_count_; }

std::string StartupTracker::progress() const {
  std::string out = "vessels up " + std::to_string(vessels_up()) + "/" + std::to_string(vessel_count_) + ", ";
  if (plant_up()) return out + "plant up";
  const int seen = count_true(truth_);
  if (seen == 0) return out + "plant not up";
  if (seen < vessel_count_) return out + "plant: truth of " + std::to_string(seen) + "/" + std::to_string(vessel_count_) + " vessels";
  return out + "plant: hears " + std::to_string(count_true(commands_heard_)) + "/" + std::to_string(vessel_count_) + " vessels";
}

// "sees 1/3 neighbours, no mission yet, no SensorState yet" (empty if the vessel is up).
std::string StartupTracker::vessel_missing(std::size_t i) const {
  const VesselReport& v = vessels_[i];
  if (v.neighbours < 0) return "no telemetry";
  std::string out;
  const auto append = [&out](const std::string& part) { out += (out.empty() ? "" : ", ") + part; };
  if (v.neighbours != expected_[i])
    append("sees " + std::to_string(v.neighbours) + "/" + std::to_string(expected_[i]) + " neighbours");
  if (!v.holds_mission) append("no mission (FormationCommand) yet");
  if (!v.sensor_heard) append("no SensorState yet");
  return out;
}

std::string StartupTracker::missing() const {
  std::string out;
  const auto append = [&out](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  for (std::size_t i = 0; i < vessels_.size(); ++i) {
    const std::string what = vessel_missing(i);
    if (!what.empty()) append("vessel " + std::to_string(i + 1) + ": " + what);
  }
  if (count_true(truth_) == 0) {
    append("plant: no truth at all");
  } else if (count_true(truth_) < vessel_count_) {
    append("plant: no truth of vessel(s) " + ids_without(truth_));
  }
  // Only among the vessels whose truth came: without truth the plant cannot say.
  std::string unheard;
  for (std::size_t i = 0; i < truth_.size(); ++i) {
    if (truth_[i] && !commands_heard_[i]) unheard += (unheard.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  if (!unheard.empty()) append("plant: no commands from vessel(s) " + unheard);
  return out.empty() ? "nothing" : out;
}

}  // namespace flotilla::gateway
