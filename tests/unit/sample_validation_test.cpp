// Tests of the validation of network samples (firmware/comms/sample_validation): every reject
// reason of SensorState and NavState, and acceptance of good samples up to the limits.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <ostream>
#include <vector>

#include "common/fleet_capacity.hpp"
#include "firmware/comms/sample_validation.hpp"

namespace flotilla {

// Readable names in failure messages.
void PrintTo(RejectReason reason, std::ostream* os) {
  *os << reject_reason_name(reason);
}

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::int32_t kSender = 2;      // the vessel a sample comes from
constexpr std::int32_t kReceiver = 1;    // the vessel validating a neighbour's NavState
constexpr int kMissionVessels = 4;
constexpr int kMaxIdBeforeMission = ::flotilla::kMaxVessels;
constexpr std::uint64_t kSeq = 1000;
constexpr double kStampS = 10.0;         // kSeq * control period
constexpr double kOwnTimeS = 10.0;       // the receiver's own latest stamp
constexpr std::uint64_t kLastSeq = 999;  // the sender's last accepted sequence
// The stamp must match seq * period within this relative tolerance (sample_validation.cpp).
constexpr double kStampRelativeTolerance = 1e-6;

const ValidationLimits kLimits{};

// A plausible state: vessel 2 at tick 1000, moving slowly.
StateFields good_sample() {
  StateFields s;
  s.vessel_id = kSender;
  s.seq = kSeq;
  s.stamp_s = kStampS;
  s.eta = {12.0, -3.0, 0.5};
  s.nu = {0.4, 0.1, 0.02};
  return s;
}

// The sample as its own vessel's SensorState during a running mission.
RejectReason as_sensor(const StateFields& s) { return validate_sensor_state(s, kSender, true, kLastSeq, kLimits); }

// The sample as a neighbour's NavState, received by vessel 1 of a four-vessel mission.
RejectReason as_nav(const StateFields& s) {
  return validate_nav_state(s, kReceiver, kMissionVessels, kOwnTimeS, kLastSeq, kLimits);
}

struct ValueCase {
  const char* what;
  std::function<void(StateFields&)> change;
  RejectReason expected;
};

// Cases decided by the value checks that SensorState and NavState share.
std::vector<ValueCase> value_cases() {
  const double lim_pos = kLimits.max_abs_position_m;
  const double lim_yaw = kLimits.max_yaw_rate_radps;
  const double lim_heading = kLimits.max_abs_heading_rad;
  const double stamp_tolerance_s = kStampRelativeTolerance * (1.0 + kStampS);
  std::vector<ValueCase> cases = {
      {"good sample", [](StateFields&) {}, RejectReason::kAccepted},
      // non-finite, field by field
      {"NaN stamp", [](StateFields& s) { s.stamp_s = kNan; }, RejectReason::kNonFinite},
      {"infinite stamp", [](StateFields& s) { s.stamp_s = kInf; }, RejectReason::kNonFinite},
      {"NaN x", [](StateFields& s) { s.eta[0] = kNan; }, RejectReason::kNonFinite},
      {"NaN y", [](StateFields& s) { s.eta[1] = kNan; }, RejectReason::kNonFinite},
      {"NaN heading", [](StateFields& s) { s.eta[2] = kNan; }, RejectReason::kNonFinite},
      {"NaN surge", [](StateFields& s) { s.nu[0] = kNan; }, RejectReason::kNonFinite},
      {"NaN sway", [](StateFields& s) { s.nu[1] = kNan; }, RejectReason::kNonFinite},
      {"NaN yaw rate", [](StateFields& s) { s.nu[2] = kNan; }, RejectReason::kNonFinite},
      {"+Inf x", [](StateFields& s) { s.eta[0] = kInf; }, RejectReason::kNonFinite},
      {"-Inf heading", [](StateFields& s) { s.eta[2] = -kInf; }, RejectReason::kNonFinite},
      {"+Inf sway", [](StateFields& s) { s.nu[1] = kInf; }, RejectReason::kNonFinite},
      {"-Inf yaw rate", [](StateFields& s) { s.nu[2] = -kInf; }, RejectReason::kNonFinite},
      // physically impossible, and the limits themselves still possible
      {"x at +limit", [=](StateFields& s) { s.eta[0] = lim_pos; }, RejectReason::kAccepted},
      {"y at -limit", [=](StateFields& s) { s.eta[1] = -lim_pos; }, RejectReason::kAccepted},
      {"x beyond limit", [=](StateFields& s) { s.eta[0] = lim_pos * (1.0 + 1e-9); }, RejectReason::kImpossible},
      {"y beyond -limit", [=](StateFields& s) { s.eta[1] = -lim_pos * (1.0 + 1e-9); }, RejectReason::kImpossible},
      {"heading at limit", [=](StateFields& s) { s.eta[2] = -lim_heading; }, RejectReason::kAccepted},
      {"heading beyond limit", [=](StateFields& s) { s.eta[2] = lim_heading * (1.0 + 1e-9); }, RejectReason::kImpossible},
      {"speed at limit (18, 24)", [](StateFields& s) { s.nu[0] = 18.0; s.nu[1] = 24.0; }, RejectReason::kAccepted},
      {"speed beyond limit, each component within it (25, 25)",
       [](StateFields& s) { s.nu[0] = 25.0; s.nu[1] = 25.0; }, RejectReason::kImpossible},
      {"astern surge beyond limit", [](StateFields& s) { s.nu[0] = -30.001; s.nu[1] = 0.0; }, RejectReason::kImpossible},
      {"yaw rate at -limit", [=](StateFields& s) { s.nu[2] = -lim_yaw; }, RejectReason::kAccepted},
      {"yaw rate beyond limit", [=](StateFields& s) { s.nu[2] = lim_yaw * (1.0 + 1e-9); }, RejectReason::kImpossible},
      // the stamp against seq * period
      {"stamp just within tolerance", [=](StateFields& s) { s.stamp_s = kStampS + 0.9 * stamp_tolerance_s; },
       RejectReason::kAccepted},
      {"stamp just beyond tolerance", [=](StateFields& s) { s.stamp_s = kStampS + 1.1 * stamp_tolerance_s; },
       RejectReason::kBadStamp},
      {"stamp one tick late for its seq", [](StateFields& s) { s.stamp_s = kStampS + 0.01; }, RejectReason::kBadStamp},
      {"stamp of seq 0", [](StateFields& s) { s.stamp_s = 0.0; }, RejectReason::kBadStamp},
      // negative, though within the consistency tolerance of seq 0
      {"negative stamp", [](StateFields& s) { s.seq = 0; s.stamp_s = -1e-9; }, RejectReason::kBadStamp},
      {"negative stamp, far", [](StateFields& s) { s.seq = 0; s.stamp_s = -0.5; }, RejectReason::kBadStamp},
  };
  return cases;
}

TEST(ValidateStateValues, EveryValueRejectionAndItsBoundariesForSensorAndNavState) {
  for (const ValueCase& c : value_cases()) {
    SCOPED_TRACE(c.what);
    // GIVEN a good sample changed in one respect
    StateFields s = good_sample();
    c.change(s);
    // WHEN it is validated as the shared values, as own SensorState and as a neighbour's NavState
    // THEN each gives the same verdict
    EXPECT_EQ(validate_state_values(s, kLimits), c.expected);
    EXPECT_EQ(as_sensor(s), c.expected);
    EXPECT_EQ(as_nav(s), c.expected);
  }
}

TEST(ValidateStateValues, LimitsComeFromTheLimitsStruct) {
  // GIVEN a sample at 20 m/s and limits lowered to 10 m/s, and a 20 ms control period
  StateFields fast = good_sample();
  fast.nu = {20.0, 0.0, 0.0};
  ValidationLimits slow = kLimits;
  slow.max_speed_mps = 10.0;
  ValidationLimits fifty_hz = kLimits;
  fifty_hz.control_period_s = 0.02;
  StateFields at_50hz = good_sample();
  at_50hz.seq = 500;  // 500 * 20 ms = 10 s

  // WHEN validated THEN the configured limits decide
  EXPECT_EQ(validate_state_values(fast, kLimits), RejectReason::kAccepted);
  EXPECT_EQ(validate_state_values(fast, slow), RejectReason::kImpossible);
  EXPECT_EQ(validate_state_values(at_50hz, fifty_hz), RejectReason::kAccepted);
  EXPECT_EQ(validate_state_values(at_50hz, kLimits), RejectReason::kBadStamp);
}

// ---- SensorState -------------------------------------------------------------------------------

TEST(ValidateSensorState, OnlyTheOwnIdIsAccepted) {
  // GIVEN own id 2 WHEN samples carry other ids THEN they are rejected for their id
  for (const std::int32_t id : {1, 3, 0, -2, 17}) {
    SCOPED_TRACE(id);
    StateFields s = good_sample();
    s.vessel_id = id;
    EXPECT_EQ(as_sensor(s), RejectReason::kBadId);
  }
  EXPECT_EQ(as_sensor(good_sample()), RejectReason::kAccepted);
}

TEST(ValidateSensorState, AnOlderSeqIsOutOfOrderWhileTheMissionRuns) {
  // GIVEN last accepted seq 1000 and a sample of seq 999 (stamp consistent with it)
  StateFields older = good_sample();
  older.seq = 999;
  older.stamp_s = 9.99;
  StateFields same = good_sample();
  StateFields newer = good_sample();
  newer.seq = 1001;
  newer.stamp_s = 10.01;

  // WHEN validated during a running mission THEN the older one is out of order, a repeat of the
  // last seq is rejected as a repeat (it must not refresh freshness), and a newer one passes
  EXPECT_EQ(validate_sensor_state(older, kSender, true, 1000, kLimits), RejectReason::kOutOfOrder);
  EXPECT_EQ(validate_sensor_state(same, kSender, true, 1000, kLimits), RejectReason::kRepeated);
  EXPECT_EQ(validate_sensor_state(newer, kSender, true, 1000, kLimits), RejectReason::kAccepted);
  // AND before the mission runs the order is not enforced (the plant may restart its ticks)
  EXPECT_EQ(validate_sensor_state(older, kSender, false, 1000, kLimits), RejectReason::kAccepted);
  // AND before any accepted sample (last_seq 0) the first sample passes
  EXPECT_EQ(validate_sensor_state(older, kSender, true, 0, kLimits), RejectReason::kAccepted);
}

// ---- NavState ----------------------------------------------------------------------------------

TEST(ValidateNavState, IdsMustBeAnotherVesselOfTheMission) {
  struct Case {
    std::int32_t id;
    int vessel_count;
    RejectReason expected;
  };
  const Case cases[] = {
      {kReceiver, kMissionVessels, RejectReason::kBadId},  // our own id
      {0, kMissionVessels, RejectReason::kBadId},
      {-3, kMissionVessels, RejectReason::kBadId},
      {2, kMissionVessels, RejectReason::kAccepted},
      {kMissionVessels, kMissionVessels, RejectReason::kAccepted},
      {kMissionVessels + 1, kMissionVessels, RejectReason::kBadId},
      // before the mission is known (vessel_count 0): any of 2..kMaxVessels
      {kReceiver, 0, RejectReason::kBadId},
      {0, 0, RejectReason::kBadId},
      {9, 0, RejectReason::kAccepted},
      {kMaxIdBeforeMission, 0, RejectReason::kAccepted},
      {kMaxIdBeforeMission + 1, 0, RejectReason::kBadId},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "id " << c.id << " of " << c.vessel_count);
    // GIVEN a good sample from vessel c.id WHEN vessel 1 validates it THEN the id decides
    StateFields s = good_sample();
    s.vessel_id = c.id;
    EXPECT_EQ(validate_nav_state(s, kReceiver, c.vessel_count, kOwnTimeS, kLastSeq, kLimits), c.expected);
  }
}

TEST(ValidateNavState, TheStampMustBeNearOurOwnTime) {
  struct Case {
    const char* what;
    std::uint64_t seq;
    double stamp_s;
    double own_time_s;
    RejectReason expected;
  };
  // own time 10 s, lead and lag 1 s each
  const Case cases[] = {
      {"same time", 1000, 10.0, kOwnTimeS, RejectReason::kAccepted},
      {"exactly max lead ahead", 1100, 11.0, kOwnTimeS, RejectReason::kAccepted},
      {"one tick beyond max lead", 1101, 11.01, kOwnTimeS, RejectReason::kOutsideWindow},
      {"far ahead", 5000, 50.0, kOwnTimeS, RejectReason::kOutsideWindow},
      {"exactly max lag behind", 900, 9.0, kOwnTimeS, RejectReason::kAccepted},
      {"one tick beyond max lag", 899, 8.99, kOwnTimeS, RejectReason::kOutsideWindow},
      {"far behind", 0, 0.0, kOwnTimeS, RejectReason::kOutsideWindow},
      {"far ahead, but no own time yet", 5000, 50.0, -1.0, RejectReason::kAccepted},
      // without a clock: within the longest mission (86400 s) plus the margin (10 s)
      {"no own time, at the longest mission plus margin", 8641000, 86410.0, -1.0, RejectReason::kAccepted},
      {"no own time, beyond the longest mission plus margin", 8641001, 86410.01, -1.0, RejectReason::kOutsideWindow},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    // GIVEN a neighbour's sample with a stamp consistent with its seq
    StateFields s = good_sample();
    s.seq = c.seq;
    s.stamp_s = c.stamp_s;
    // WHEN validated against our own time (last_seq 0: order does not interfere) THEN
    EXPECT_EQ(validate_nav_state(s, kReceiver, kMissionVessels, c.own_time_s, 0, kLimits), c.expected);
  }
}

TEST(ValidateNavState, AnOlderSeqOfThatNeighbourIsOutOfOrder) {
  // GIVEN vessel 2's last accepted seq 1000
  StateFields older = good_sample();
  older.seq = 999;
  older.stamp_s = 9.99;
  StateFields same = good_sample();
  StateFields newer = good_sample();
  newer.seq = 1001;
  newer.stamp_s = 10.01;

  // WHEN its samples are validated THEN an older one is out of order, a repeat is rejected as a
  // repeat (a neighbour whose seq stops advancing must go silent), a newer one passes
  EXPECT_EQ(validate_nav_state(older, kReceiver, kMissionVessels, kOwnTimeS, 1000, kLimits), RejectReason::kOutOfOrder);
  EXPECT_EQ(validate_nav_state(same, kReceiver, kMissionVessels, kOwnTimeS, 1000, kLimits), RejectReason::kRepeated);
  EXPECT_EQ(validate_nav_state(newer, kReceiver, kMissionVessels, kOwnTimeS, 1000, kLimits), RejectReason::kAccepted);
  // AND before mission (vessel_count 0, no own time) the order is still enforced
  EXPECT_EQ(validate_nav_state(older, kReceiver, 0, -1.0, 1000, kLimits), RejectReason::kOutOfOrder);
}

}  // namespace
}  // namespace flotilla
