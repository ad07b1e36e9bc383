// The mission: the reference path (reference), the fleet's vessels (vessels: offsets and initial
// states) and the formation with its scheduled changes (formation_changes).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr Range kAngle = symmetric(kTwoPi);     // headings and courses, rad
constexpr Range kPosition = symmetric(1e6);     // earth-frame positions, m
constexpr Range kBodySpeed = symmetric(100.0);  // initial body velocities, m/s or rad/s
constexpr double kSameSpotM = 1e-9;             // two offsets or start points closer are the same

// The first pair of `points` closer than kSameSpotM, refused as the same spot.
void refuse_same_spot(const std::vector<Field>& items, const std::vector<Vector2>& points,
                      const std::string& key, const std::string& what) {
  for (std::size_t j = 1; j < points.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if ((points[j] - points[i]).norm() <= kSameSpotM) {
        fail(items[j].path() + "." + key,
             "[" + format_number(points[j].x()) + ", " + format_number(points[j].y()) + "] is the same " +
                 what + " as " + items[i].path(),
             "every " + what + " more than " + format_number(kSameSpotM) + " m from the others");
      }
    }
  }
}

}  // namespace

ReferenceSpec read_reference(const Field& field) {
  const Section section(field, {"kind", "origin_m", "speed_mps", "amplitude_m", "angular_frequency_radps",
                                "course_rad", "radius_m"});
  ReferenceSpec spec;
  spec.kind = section["kind"].choice<ReferenceKind>({{"sinusoid", ReferenceKind::kSinusoid},
                                                     {"straight_line", ReferenceKind::kStraightLine},
                                                     {"circle", ReferenceKind::kCircle}});
  spec.origin_m = section["origin_m"].numbers<2>(kPosition);
  // The heading atan2(y', x') needs a path velocity that never vanishes: speeds and radii > 0.
  switch (spec.kind) {
    case ReferenceKind::kSinusoid:
      section.restrict_to({"kind", "origin_m", "speed_mps", "amplitude_m", "angular_frequency_radps"},
                          "with kind sinusoid");
      spec.speed_mps = section["speed_mps"].number(positive(100.0));
      spec.amplitude_m = section["amplitude_m"].number(closed(0.0, 1e5));
      spec.angular_frequency_radps = section["angular_frequency_radps"].number(closed(0.0, 100.0));
      break;
    case ReferenceKind::kStraightLine:
      section.restrict_to({"kind", "origin_m", "speed_mps", "course_rad"}, "with kind straight_line");
      spec.speed_mps = section["speed_mps"].number(positive(100.0));
      spec.course_rad = section["course_rad"].number(kAngle);
      break;
    case ReferenceKind::kCircle: {
      section.restrict_to({"kind", "origin_m", "radius_m", "angular_frequency_radps"}, "with kind circle");
      spec.radius_m = section["radius_m"].number(positive(1e5));
      const Field omega = section["angular_frequency_radps"];
      spec.angular_frequency_radps = omega.number(symmetric(100.0));
      if (spec.angular_frequency_radps == 0.0) {
        fail(omega.path(), "0 is out of range (the circle would stand still)",
             "[-100, 0) or (0, 100] (negative: clockwise)");
      }
      break;
    }
  }
  return spec;
}

std::vector<VesselSpec> read_vessels(const Field& field) {
  const std::vector<Field> items =
      field.items(1, kVesselCapacity,
                  "a list of 1 to " + std::to_string(kVesselCapacity) + " vessels (the neighbour table holds " +
                      std::to_string(kMaxNeighbours) + " neighbours)");
  std::vector<VesselSpec> vessels;
  std::vector<Vector2> offsets, starts;
  for (const Field& item : items) {
    const Section section(item, kVesselEntryKeys);  // mmsi and name: read_shore's
    VesselSpec vessel;
    vessel.id = static_cast<std::int32_t>(vessels.size() + 1);
    vessel.offset_m = section["offset_m"].numbers<2>(kOffset);
    const Vector2 start = section["initial_position_m"].numbers<2>(kPosition);
    // Read every value before building a vector: a refusal must not unwind through an Eigen
    // comma initializer.
    const double heading_rad = section["initial_heading_rad"].number(kAngle);
    vessel.initial_pose = Pose(start.x(), start.y(), heading_rad);
    if (section.has("initial_velocity_body")) {
      const Section velocity(section["initial_velocity_body"], {"surge_mps", "sway_mps", "yaw_rate_radps"});
      const double surge_mps = velocity["surge_mps"].number(kBodySpeed);
      const double sway_mps = velocity["sway_mps"].number(kBodySpeed);
      const double yaw_rate_radps = velocity["yaw_rate_radps"].number(kBodySpeed);
      vessel.initial_velocity = BodyVelocity(surge_mps, sway_mps, yaw_rate_radps);
    }
    offsets.push_back(vessel.offset_m);
    starts.push_back(start);
    vessels.push_back(vessel);
  }
  refuse_same_spot(items, offsets, "offset_m", "offset");
  refuse_same_spot(items, starts, "initial_position_m", "initial position");
  return vessels;
}

// The initial formation (the vessels' offsets) and the scheduled changes.
FormationSchedule read_formation(const Section& top, const std::vector<VesselSpec>& vessels, double duration_s) {
  FormationSchedule schedule;
  schedule.vessel_count = static_cast<int>(vessels.size());
  schedule.phase_count = 1;
  for (std::size_t i = 0; i < vessels.size(); ++i) schedule.phases[0].offsets_m[i] = vessels[i].offset_m;
  if (!top.has("formation_changes")) return schedule;
  const std::vector<Field> changes = top["formation_changes"].items(
      0, kMaxFormationPhases - 1, "a list of 0 to " + std::to_string(kMaxFormationPhases - 1) + " changes {at_s, offsets_m}");
  double previous_s = 0.0;
  for (const Field& change : changes) {
    const Section section(change, {"at_s", "offsets_m"});
    FormationPhase& phase = schedule.phases[static_cast<std::size_t>(schedule.phase_count++)];
    phase.effective_from_s = section["at_s"].number(positive(duration_s));
    if (phase.effective_from_s <= previous_s)
      fail(section.child_path("at_s"), format_number(phase.effective_from_s) + " is not after the previous phase",
           "times increasing, after " + format_number(previous_s));
    previous_s = phase.effective_from_s;
    const std::vector<Field> offsets = section["offsets_m"].items(
        vessels.size(), vessels.size(), "a list of " + std::to_string(vessels.size()) + " offsets [x_m, y_m], one per vessel");
    std::vector<Vector2> points;
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      phase.offsets_m[i] = offsets[i].numbers<2>(kOffset);
      points.push_back(phase.offsets_m[i]);
    }
    for (std::size_t j = 1; j < points.size(); ++j) {
      for (std::size_t i = 0; i < j; ++i) {
        if ((points[j] - points[i]).norm() <= kSameSpotM)
          fail(offsets[j].path(), "the same offset as " + offsets[i].path(), "every offset of a phase distinct");
      }
    }
  }
  return schedule;
}

}  // namespace flotilla::scenario_yaml
