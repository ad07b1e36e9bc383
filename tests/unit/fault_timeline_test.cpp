// Tests of the fault timeline of a scenario (`faults`, harness/fault_timeline.hpp): a
// timeline with every kind loads with its values, and each kind of bad spec is refused with one
// line naming the file, the dotted key, what was found and what is allowed. Real files: the
// paper's scenario (4 vessels, 120 s) with a `faults` list appended.
#include "harness/fault_timeline.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>  // mkdtemp

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "common/dds/participant.hpp"  // declarations only: the participant ids

namespace flotilla {
namespace {

// The link endpoints are the DDS participant ids, so a link goes straight into a FaultTable.
static_assert(kFaultEndpointPlant == dds::kPlantParticipantId);
static_assert(kFaultEndpointGateway == dds::kGatewayParticipantId);
static_assert(fault_endpoint_of_vessel(1) == dds::vessel_participant_id(1));
static_assert(fault_endpoint_of_vessel(kMaxFaultVessels) == dds::vessel_participant_id(kMaxFaultVessels));
static_assert(kFaultEndpointCount <= static_cast<std::int32_t>(dds::kMaxParticipants));

const std::string kPaperPath = std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml";
const std::string kFleet16Path = std::string(FLOTILLA_SOURCE_DIR) + "/configs/fleet16.yaml";

std::string read_text(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

class FaultTimelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "flotilla_fault_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    paper_ = read_text(kPaperPath);
    ASSERT_FALSE(paper_.empty()) << kPaperPath;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `base` (default: the paper's file) with "faults:\n" + `faults` appended, written and loaded.
  std::variant<Scenario, ConfigError> load_with_faults(const std::string& faults,
                                                       const std::vector<std::string>& overrides = {},
                                                       const std::string& base = "") {
    path_ = (dir_ / ("scenario_" + std::to_string(++files_) + ".yaml")).string();
    std::ofstream(path_) << (base.empty() ? paper_ : base) << "\nfaults:\n" << faults;
    return load_scenario(path_, overrides);
  }

  // By value: callers bind the result of a temporary load (`const Scenario& s = loaded_or_fail(
  // load_...(...))`), so a reference into the variant would dangle (ASan: stack-use-after-scope).
  static Scenario loaded_or_fail(const std::variant<Scenario, ConfigError>& loaded) {
    EXPECT_TRUE(std::holds_alternative<Scenario>(loaded))
        << (std::holds_alternative<ConfigError>(loaded) ? std::get<ConfigError>(loaded).message : "");
    static const Scenario kEmpty{};
    return std::holds_alternative<Scenario>(loaded) ? std::get<Scenario>(loaded) : kEmpty;
  }

  static std::string error_of(const std::variant<Scenario, ConfigError>& loaded) {
    const auto* error = std::get_if<ConfigError>(&loaded);
    EXPECT_NE(error, nullptr) << "the scenario loaded, but it should have been refused";
    return error != nullptr ? error->message : std::string();
  }

  // The message names the file and holds every fragment, on a single line.
  void expect_message(const std::string& message, const std::vector<std::string>& fragments) const {
    EXPECT_EQ(message.rfind(path_ + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find("; allowed: "), std::string::npos) << message;
    for (const std::string& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "missing '" << fragment << "' in: " << message;
    }
  }

  std::filesystem::path dir_;
  std::string paper_;
  std::string path_;
  int files_ = 0;
};

constexpr std::int32_t v(std::int32_t vessel_id) { return fault_endpoint_of_vessel(vessel_id); }

// ---------------------------------------------------------------------------------------------
// Timelines that load.

TEST_F(FaultTimelineTest, PaperScenarioHasNoFaults) {
  // GIVEN configs/paper.yaml (its faults example is commented out)
  // WHEN it is loaded
  const Scenario& s = loaded_or_fail(load_scenario(kPaperPath));
  // THEN its timeline is empty
  EXPECT_TRUE(s.faults.empty());
}

TEST_F(FaultTimelineTest, LongestGatewayOutageIsTheLongestStopGateway) {
  // The plant sizes its truth history on this: a rejoining gateway must find every tick it missed.
  EXPECT_EQ(longest_gateway_outage_s(loaded_or_fail(load_with_faults(
                "  - {kind: kill_plant, start_s: 10, end_s: 50}\n")).faults),
            0.0);
  EXPECT_EQ(longest_gateway_outage_s(loaded_or_fail(load_with_faults(
                "  - {kind: stop_gateway, start_s: 10, end_s: 12.5}\n"
                "  - {kind: stop_gateway, start_s: 40, end_s: 47}\n"
                "  - {kind: stop_gateway, start_s: 60, end_s: 61}\n")).faults),
            7.0);
}

TEST_F(FaultTimelineTest, EveryKindLoadsWithItsValues) {
  // GIVEN the paper's scenario with one fault of each kind (and a second partition, and
  // overlapping faults that may overlap: different kinds on one link, different thruster axes)
  const std::string faults =
      "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}\n"
      "  - kind: bursty_loss\n"
      "    start_s: 10\n"
      "    end_s: 40\n"
      "    links: [{from: vessel_1, to: vessel_2}, {from: vessel_2, to: vessel_1}]\n"
      "    params: {p_good_to_bad: 0.05, p_bad_to_good: 0.25, loss_in_good: 0.01, loss_in_bad: 0.9}\n"
      "  - {kind: delay, start_s: 0, end_s: 120, links: [{from: vessels, to: vessels}], params: {delay_ms: 50, jitter_ms: 20}}\n"
      "  - {kind: duplicate, start_s: 5, end_s: 15, links: [{from: plant, to: vessel_3}], params: {probability: 0.5}}\n"
      "  - {kind: reorder, start_s: 20, end_s: 30, links: [{from: gateway, to: vessels}], params: {probability: 0.1, delay_ms: 5}}\n"
      "  - {kind: partition, start_s: 60, end_s: 70, isolate: vessel_2}\n"
      "  - {kind: partition, start_s: 80, end_s: 85, isolate: vessel_4, isolate_from: all}\n"
      "  - {kind: kill_vessel, vessel: 3, start_s: 40, end_s: 50}\n"
      "  - {kind: freeze_vessel, vessel: 1, start_s: 30, end_s: 31}\n"
      "  - {kind: kill_plant, start_s: 100}\n"
      "  - {kind: freeze_plant, start_s: 90, end_s: 91}\n"
      "  - {kind: stop_gateway, start_s: 95, end_s: 96}\n"
      "  - {kind: sensor_dropout, vessel: 2, start_s: 10, end_s: 12}\n"
      "  - {kind: sensor_freeze, vessel: 2, start_s: 12, end_s: 14}\n"
      "  - {kind: sensor_noise_burst, vessel: 1, start_s: 20, end_s: 30, params: {position_std_m: 0.5, heading_std_rad: 0.05}}\n"
      "  - {kind: sensor_bias, vessel: 4, start_s: 30, end_s: 60, params: {x_m: 1.0, y_m: -1.0, heading_rad: 0.1}}\n"
      "  - {kind: thruster_lost, vessel: 3, start_s: 10, end_s: 20, params: {axis: sway}}\n"
      "  - {kind: thruster_limit, vessel: 3, start_s: 10, end_s: 20, params: {axis: yaw, max_abs_nm: 0.5}}\n"
      "  - {kind: thruster_limit, vessel: 3, start_s: 15, end_s: 25, params: {axis: surge, max_abs_n: 2.0}}\n";

  // WHEN it is loaded
  const Scenario& s = loaded_or_fail(load_with_faults(faults));

  // THEN every entry is there, in file order, with its kind, times, targets and parameters
  ASSERT_EQ(s.faults.count, 19u);
  const FaultTimeline& t = s.faults;

  EXPECT_EQ(t[0].kind, FaultKind::kLoss);
  EXPECT_EQ(t[0].start_s, 0.0);
  EXPECT_FALSE(t[0].end_s.has_value());
  EXPECT_EQ(t[0].effective_end_s(s.duration_s), 120.0);
  EXPECT_EQ(t[0].link.loss_probability, 0.2);
  EXPECT_EQ(t[0].links.count(), 12u);  // 4 x 3 inter-vessel links, none to itself
  EXPECT_TRUE(t[0].links.contains(v(1), v(4)));
  EXPECT_TRUE(t[0].links.contains(v(4), v(1)));
  EXPECT_FALSE(t[0].links.contains(v(2), v(2)));
  EXPECT_FALSE(t[0].links.contains(kFaultEndpointPlant, v(1)));

  EXPECT_EQ(t[1].kind, FaultKind::kBurstyLoss);
  EXPECT_EQ(*t[1].end_s, 40.0);
  EXPECT_TRUE(t[1].link.gilbert_elliott);
  EXPECT_EQ(t[1].link.p_good_to_bad, 0.05);
  EXPECT_EQ(t[1].link.p_bad_to_good, 0.25);
  EXPECT_EQ(t[1].link.loss_in_good, 0.01);
  EXPECT_EQ(t[1].link.loss_in_bad, 0.9);
  EXPECT_EQ(t[1].link.loss_probability, 0.0);
  EXPECT_EQ(t[1].links.count(), 2u);
  EXPECT_TRUE(t[1].links.contains(v(1), v(2)));
  EXPECT_TRUE(t[1].links.contains(v(2), v(1)));

  EXPECT_EQ(t[2].kind, FaultKind::kDelay);
  EXPECT_EQ(t[2].link.delay_ms, 50.0);
  EXPECT_EQ(t[2].link.jitter_ms, 20.0);

  EXPECT_EQ(t[3].kind, FaultKind::kDuplicate);
  EXPECT_EQ(t[3].link.duplicate_probability, 0.5);
  EXPECT_EQ(t[3].links.count(), 1u);
  EXPECT_TRUE(t[3].links.contains(kFaultEndpointPlant, v(3)));

  EXPECT_EQ(t[4].kind, FaultKind::kReorder);
  EXPECT_EQ(t[4].link.reorder_probability, 0.1);
  EXPECT_EQ(t[4].link.reorder_delay_ms, 5.0);
  EXPECT_EQ(t[4].links.count(), 4u);
  EXPECT_TRUE(t[4].links.contains(kFaultEndpointGateway, v(4)));

  // isolate: both directions to the other vessels only (the default isolate_from: vessels)
  EXPECT_EQ(t[5].kind, FaultKind::kPartition);
  EXPECT_TRUE(t[5].link.partition);
  EXPECT_EQ(t[5].links.count(), 6u);
  EXPECT_TRUE(t[5].links.contains(v(2), v(1)));
  EXPECT_TRUE(t[5].links.contains(v(3), v(2)));
  EXPECT_FALSE(t[5].links.contains(v(2), kFaultEndpointPlant));
  EXPECT_FALSE(t[5].links.contains(v(1), v(3)));
  // isolate_from: all adds the plant and the gateway
  EXPECT_EQ(t[6].links.count(), 10u);
  EXPECT_TRUE(t[6].links.contains(v(4), kFaultEndpointPlant));
  EXPECT_TRUE(t[6].links.contains(kFaultEndpointGateway, v(4)));

  EXPECT_EQ(t[7].kind, FaultKind::kKillVessel);
  EXPECT_EQ(t[7].vessel, 3);
  EXPECT_EQ(t[7].start_s, 40.0);
  EXPECT_EQ(*t[7].end_s, 50.0);
  EXPECT_EQ(t[8].kind, FaultKind::kFreezeVessel);
  EXPECT_EQ(t[8].vessel, 1);
  EXPECT_EQ(t[9].kind, FaultKind::kKillPlant);
  EXPECT_FALSE(t[9].end_s.has_value());  // never restarted
  EXPECT_EQ(t[10].kind, FaultKind::kFreezePlant);
  EXPECT_EQ(*t[10].end_s, 91.0);
  EXPECT_EQ(t[11].kind, FaultKind::kStopGateway);
  EXPECT_EQ(fault_class(t[11].kind), FaultClass::kProcess);

  EXPECT_EQ(t[12].kind, FaultKind::kSensorDropout);
  EXPECT_EQ(t[12].vessel, 2);
  EXPECT_EQ(t[13].kind, FaultKind::kSensorFreeze);
  EXPECT_EQ(t[14].kind, FaultKind::kSensorNoiseBurst);
  EXPECT_EQ(t[14].noise.position_std_m, 0.5);
  EXPECT_EQ(t[14].noise.heading_std_rad, 0.05);
  EXPECT_EQ(t[14].noise.velocity_std_mps, 0.0);
  EXPECT_EQ(t[15].kind, FaultKind::kSensorBias);
  EXPECT_EQ(t[15].bias.x_m, 1.0);
  EXPECT_EQ(t[15].bias.y_m, -1.0);
  EXPECT_EQ(t[15].bias.heading_rad, 0.1);
  EXPECT_EQ(t[16].kind, FaultKind::kThrusterLost);
  EXPECT_EQ(t[16].axis, ThrusterAxis::kSway);
  EXPECT_EQ(t[17].kind, FaultKind::kThrusterLimit);
  EXPECT_EQ(t[17].axis, ThrusterAxis::kYaw);
  EXPECT_EQ(t[17].max_abs_n_or_nm, 0.5);
  EXPECT_EQ(t[18].axis, ThrusterAxis::kSurge);
  EXPECT_EQ(t[18].max_abs_n_or_nm, 2.0);
  EXPECT_EQ(fault_class(t[18].kind), FaultClass::kSensorActuator);

  // and every kind's name reads back (one of each is in the file)
  std::vector<bool> seen(kFaultKindCount, false);
  for (const FaultSpec& fault : t) seen[static_cast<std::size_t>(fault.kind)] = true;
  for (std::size_t k = 0; k < kFaultKindCount; ++k) EXPECT_TRUE(seen[k]) << fault_kind_name(static_cast<FaultKind>(k));
}

TEST_F(FaultTimelineTest, BackToBackFaultsOfOneKindOnOneTargetLoad) {
  // GIVEN two losses on one link and a kill then a freeze of one vessel, each pair meeting at one instant
  const std::string faults =
      "  - {kind: loss, start_s: 0, end_s: 30, links: [{from: vessel_1, to: vessel_2}], params: {probability: 0.1}}\n"
      "  - {kind: loss, start_s: 30, end_s: 60, links: [{from: vessel_1, to: vessel_2}], params: {probability: 0.5}}\n"
      "  - {kind: kill_vessel, vessel: 2, start_s: 40, end_s: 50}\n"
      "  - {kind: freeze_vessel, vessel: 2, start_s: 50, end_s: 52}\n";
  // WHEN it is loaded
  const Scenario& s = loaded_or_fail(load_with_faults(faults));
  // THEN it loads: [start_s, end_s) intervals that only touch do not overlap
  EXPECT_EQ(s.faults.count, 4u);
}

TEST_F(FaultTimelineTest, EmptyListLoads) {
  const Scenario& s = loaded_or_fail(load_with_faults("  []\n"));
  EXPECT_TRUE(s.faults.empty());
}

TEST_F(FaultTimelineTest, OverridesSetFaultKeys) {
  // GIVEN one loss fault
  const std::string faults =
      "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}\n";
  // WHEN --set moves its start and changes its probability
  const Scenario& s =
      loaded_or_fail(load_with_faults(faults, {"faults[0].start_s=5", "faults[0].params.probability=0.3"}));
  // THEN the overrides win
  ASSERT_EQ(s.faults.count, 1u);
  EXPECT_EQ(s.faults[0].start_s, 5.0);
  EXPECT_EQ(s.faults[0].link.loss_probability, 0.3);
}

TEST_F(FaultTimelineTest, BadOverrideNamesTheOverride) {
  const std::string faults =
      "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}\n";
  const std::string message = error_of(load_with_faults(faults, {"faults[0].params.probability=1.5"}));
  expect_message(message, {"faults[0].params.probability (override 'faults[0].params.probability=1.5'): 1.5 is out "
                           "of range; allowed: [0, 1]"});
}

TEST_F(FaultTimelineTest, SixteenVesselsIsolateTheLast) {
  // GIVEN the 16-vessel scenario with vessel 16 partitioned from the others
  const std::string fleet16 = read_text(kFleet16Path);
  ASSERT_FALSE(fleet16.empty()) << kFleet16Path;
  const Scenario& s = loaded_or_fail(
      load_with_faults("  - {kind: partition, start_s: 10, end_s: 20, isolate: vessel_16}\n", {}, fleet16));
  // THEN both directions to each of the 15 others are cut
  ASSERT_EQ(s.faults.count, 1u);
  EXPECT_EQ(s.faults[0].links.count(), 30u);
  EXPECT_TRUE(s.faults[0].links.contains(v(16), v(1)));
  EXPECT_TRUE(s.faults[0].links.contains(v(15), v(16)));
}

// ---------------------------------------------------------------------------------------------
// Bad timelines: each refused with one line naming the file, the key and what is allowed.

struct BadFaults {
  const char* name;
  std::string faults;                 // the list appended as `faults:`
  std::vector<std::string> expected;  // fragments of the message besides the file name
};

std::ostream& operator<<(std::ostream& out, const BadFaults& bad) { return out << bad.name; }

class BadFaultTimeline : public FaultTimelineTest, public ::testing::WithParamInterface<BadFaults> {};

TEST_P(BadFaultTimeline, IsRefusedNamingFileKeyAndAllowedRange) {
  // GIVEN the paper's scenario (4 vessels, duration_s 120) with a bad fault list
  const BadFaults& bad = GetParam();
  // WHEN it is loaded
  const std::string message = error_of(load_with_faults(bad.faults));
  // THEN one line names the file, the key, what was wrong and what is allowed
  expect_message(message, bad.expected);
}

const std::string kLoss = "kind: loss, links: [{from: vessels, to: vessels}], params: {probability: 0.2}";

std::string too_many_faults() {
  std::string out;
  for (int k = 0; k < 33; ++k) out += "  - {kind: sensor_dropout, vessel: 1, start_s: " + std::to_string(k) + ", end_s: " + std::to_string(k + 1) + "}\n";
  return out;
}

const BadFaults kBadFaults[] = {
    {"NotAList", "  {kind: partition}\n", {": faults: found a map", "allowed: a list of 0 to 32 faults"}},
    {"TooManyEntries", too_many_faults(), {": faults: found a list of 33 items", "allowed: a list of 0 to 32 faults"}},
    {"BadKind",
     "  - {kind: lose, start_s: 0, links: [{from: vessels, to: vessels}]}\n",
     {": faults[0].kind: found 'lose'", "allowed: one of loss, bursty_loss, delay, duplicate, reorder, partition, "
                                        "kill_vessel, freeze_vessel, kill_plant, freeze_plant, stop_gateway, "
                                        "sensor_dropout, sensor_freeze, sensor_noise_burst, sensor_bias, "
                                        "thruster_lost, thruster_limit"}},
    {"MissingKind", "  - {start_s: 0}\n", {": faults[0].kind: missing required key", "allowed: one of loss,"}},
    {"UnknownFaultKey",
     "  - {" + kLoss + ", start_s: 0, duration_s: 3}\n",
     {": faults[0].duration_s: unknown key", "allowed: kind, start_s, end_s, links, isolate, isolate_from, vessel, params"}},
    {"MissingStart", "  - {" + kLoss + "}\n", {": faults[0].start_s: missing required key", "allowed: [0, 120)"}},
    {"StartAtTheEnd", "  - {" + kLoss + ", start_s: 120}\n", {": faults[0].start_s: 120 is out of range", "allowed: [0, 120)"}},
    {"NegativeStart", "  - {" + kLoss + ", start_s: -1}\n", {": faults[0].start_s: -1 is out of range", "allowed: [0, 120)"}},
    {"StartNotANumber", "  - {" + kLoss + ", start_s: soon}\n", {": faults[0].start_s: found 'soon', not a number", "allowed: [0, 120)"}},
    {"EndBeforeStart",
     "  - {" + kLoss + ", start_s: 20, end_s: 10}\n",
     {": faults[0].end_s: 10 is out of range", "allowed: (20, 120]: after start_s, at most duration_s"}},
    {"EndAtStart", "  - {" + kLoss + ", start_s: 20, end_s: 20}\n", {": faults[0].end_s: 20 is out of range", "allowed: (20, 120]"}},
    {"EndBeyondDuration",
     "  - {" + kLoss + ", start_s: 10, end_s: 130}\n",
     {": faults[0].end_s: 130 is out of range", "allowed: (10, 120]: after start_s, at most duration_s"}},
    {"MissingEndForFreeze",
     "  - {kind: freeze_vessel, vessel: 2, start_s: 10}\n",
     {": faults[0].end_s: missing required key", "(required: a freeze_vessel must end)"}},
    {"MissingEndForPlantFreeze",
     "  - {kind: freeze_plant, start_s: 10}\n",
     {": faults[0].end_s: missing required key", "(required: a freeze_plant must end)"}},
    {"MissingEndForGatewayStop",
     "  - {kind: stop_gateway, start_s: 10}\n",
     {": faults[0].end_s: missing required key", "(required: a stop_gateway must end)"}},
    {"VesselIdZero",
     "  - {kind: kill_vessel, vessel: 0, start_s: 10}\n",
     {": faults[0].vessel: 0 is out of range", "allowed: a vessel id of this scenario, a whole number in [1, 4]"}},
    {"VesselIdBeyondTheFleet",
     "  - {kind: sensor_dropout, vessel: 5, start_s: 10}\n",
     {": faults[0].vessel: 5 is out of range", "allowed: a vessel id of this scenario, a whole number in [1, 4]"}},
    {"VesselIdNotWhole",
     "  - {kind: sensor_dropout, vessel: 1.5, start_s: 10}\n",
     {": faults[0].vessel: 1.5 is not a whole number", "allowed: a vessel id of this scenario"}},
    {"VesselMissing", "  - {kind: kill_vessel, start_s: 10}\n", {": faults[0].vessel: missing required key", "[1, 4]"}},
    {"VesselOnAPlantFault",
     "  - {kind: kill_plant, vessel: 1, start_s: 10}\n",
     {": faults[0].vessel: not used with kind kill_plant", "allowed: kind, start_s, end_s"}},
    {"VesselOnANetworkFault",
     "  - {" + kLoss + ", start_s: 0, vessel: 2}\n",
     {": faults[0].vessel: not used with kind loss", "allowed: kind, start_s, end_s, links, isolate, isolate_from, params"}},
    {"LinkEndpointZero",
     "  - {kind: partition, start_s: 0, links: [{from: vessel_0, to: vessel_1}]}\n",
     {": faults[0].links[0].from: found 'vessel_0', not a vessel of this scenario (ids 1..4)",
      "allowed: vessel_1 to vessel_4, vessels (every vessel), plant or gateway"}},
    {"LinkEndpointBeyondTheFleet",
     "  - {kind: partition, start_s: 0, links: [{from: vessel_1, to: vessel_2}, {from: vessel_1, to: vessel_5}]}\n",
     {": faults[0].links[1].to: found 'vessel_5', not a vessel of this scenario (ids 1..4)",
      "allowed: vessel_1 to vessel_4, vessels (every vessel), plant or gateway"}},
    {"LinkEndpointUnknown",
     "  - {kind: partition, start_s: 0, links: [{from: shore, to: vessel_1}]}\n",
     {": faults[0].links[0].from: found 'shore'", "allowed: vessel_1 to vessel_4, vessels"}},
    {"SelfLink",
     "  - {kind: partition, start_s: 0, links: [{from: vessel_2, to: vessel_2}]}\n",
     {": faults[0].links[0]: vessel_2 -> vessel_2 is a link from a participant to itself",
      "allowed: two different endpoints"}},
    {"LinkWithoutTo",
     "  - {kind: partition, start_s: 0, links: [{from: vessel_2}]}\n",
     {": faults[0].links[0].to: missing required key", "allowed: vessel_1 to vessel_4"}},
    {"EmptyLinks", "  - {kind: partition, start_s: 0, links: []}\n", {": faults[0].links: found a list of 0 items", "allowed: a list of 1 to " + std::to_string(kFaultEndpointCount * (kFaultEndpointCount - 1)) + " directed links"}},
    {"NoTarget", "  - {kind: partition, start_s: 0}\n", {": faults[0]: no links or isolate given", "allowed: exactly one of links"}},
    {"LinksAndIsolate",
     "  - {kind: partition, start_s: 0, isolate: vessel_1, links: [{from: vessel_2, to: vessel_3}]}\n",
     {": faults[0]: both links and isolate given", "allowed: exactly one of links"}},
    {"IsolateThePlant",
     "  - {kind: partition, start_s: 0, isolate: plant}\n",
     {": faults[0].isolate: found 'plant'", "allowed: vessel_1 to vessel_4"}},
    {"IsolateFromUnknown",
     "  - {kind: partition, start_s: 0, isolate: vessel_1, isolate_from: everyone}\n",
     {": faults[0].isolate_from: found 'everyone'", "allowed: one of vessels, all"}},
    {"IsolateFromWithoutIsolate",
     "  - {kind: partition, start_s: 0, links: [{from: vessel_2, to: vessel_3}], isolate_from: all}\n",
     {": faults[0].isolate_from: given without isolate", "allowed: isolate_from only with isolate"}},
    {"ProbabilityAboveOne",
     "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 1.5}}\n",
     {": faults[0].params.probability: 1.5 is out of range", "allowed: [0, 1]"}},
    {"QuotedProbability",
     "  - {kind: duplicate, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: \"0.5\"}}\n",
     {": faults[0].params.probability: found the quoted string '0.5'", "allowed: a number in [0, 1]"}},
    {"StuckBadState",
     "  - {kind: bursty_loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {p_good_to_bad: 0.1, p_bad_to_good: 0}}\n",
     {": faults[0].params.p_bad_to_good: 0 is out of range", "allowed: (0, 1]"}},
    {"JitterAboveDelay",
     "  - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 20, jitter_ms: 30}}\n",
     {": faults[0].params.jitter_ms: 30 is out of range", "allowed: [0, 20]: at most delay_ms"}},
    {"DelayTooLong",
     "  - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 20000}}\n",
     {": faults[0].params.delay_ms: 20000 is out of range", "allowed: [0, 10000]"}},
    {"ReorderWithoutHoldBack",
     "  - {kind: reorder, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.1, delay_ms: 0}}\n",
     {": faults[0].params.delay_ms: 0 is out of range", "allowed: (0, 10000]"}},
    {"UnknownParamKey",
     "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.1, burst: 3}}\n",
     {": faults[0].params.burst: unknown key", "allowed: probability"}},
    {"MissingParams",
     "  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}]}\n",
     {": faults[0].params: missing required key", "allowed: a map with keys probability"}},
    {"ParamsOnAPartition",
     "  - {kind: partition, start_s: 0, isolate: vessel_1, params: {probability: 1}}\n",
     {": faults[0].params: not used with kind partition", "allowed: kind, start_s, end_s, links, isolate, isolate_from"}},
    {"NoiseBurstWithoutNoise",
     "  - {kind: sensor_noise_burst, vessel: 1, start_s: 0, params: {}}\n",
     {": faults[0].params: none of its keys given", "allowed: one or more of position_std_m, heading_std_rad, "
                                                    "velocity_std_mps, yaw_rate_std_radps"}},
    {"NoiseTooLarge",
     "  - {kind: sensor_noise_burst, vessel: 1, start_s: 0, params: {heading_std_rad: 2}}\n",
     {": faults[0].params.heading_std_rad: 2 is out of range", "allowed: [0, 1]"}},
    {"BiasUnitlessKey",
     "  - {kind: sensor_bias, vessel: 1, start_s: 0, params: {x: 1}}\n",
     {": faults[0].params.x: unknown key", "allowed: x_m, y_m, heading_rad"}},
    {"BadAxis",
     "  - {kind: thruster_lost, vessel: 1, start_s: 0, params: {axis: heave}}\n",
     {": faults[0].params.axis: found 'heave'", "allowed: one of surge, sway, yaw"}},
    {"ForceLimitOnTheYawAxis",
     "  - {kind: thruster_limit, vessel: 1, start_s: 0, params: {axis: yaw, max_abs_n: 2}}\n",
     {": faults[0].params.max_abs_n: not used with axis yaw (a moment: max_abs_nm)", "allowed: axis, max_abs_nm"}},
    {"NegativeLimit",
     "  - {kind: thruster_limit, vessel: 1, start_s: 0, params: {axis: surge, max_abs_n: -2}}\n",
     {": faults[0].params.max_abs_n: -2 is out of range", "allowed: [0, 1e6]"}},
    {"OverlappingSameLink",
     "  - {kind: loss, start_s: 0, end_s: 30, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}\n"
     "  - {kind: loss, start_s: 20, end_s: 40, links: [{from: vessel_2, to: vessel_3}], params: {probability: 0.5}}\n",
     {": faults[1]: loss on vessel_2 -> vessel_3 in [20, 40) s overlaps faults[0] (loss in [0, 30) s): the second "
      "would silently replace the first",
      "allowed: such faults at disjoint times"}},
    {"OverlappingOpenEndedPartition",
     "  - {kind: partition, start_s: 10, isolate: vessel_2}\n"
     "  - {kind: delay, start_s: 0, links: [{from: vessel_1, to: vessel_2}], params: {delay_ms: 5}}\n"
     "  - {kind: partition, start_s: 100, end_s: 110, links: [{from: vessel_1, to: vessel_2}]}\n",
     {": faults[2]: partition on vessel_1 -> vessel_2 in [100, 110) s overlaps faults[0] (partition from 10 s to "
      "the end of the run)"}},
    {"OverlappingKillAndFreeze",
     "  - {kind: kill_vessel, vessel: 3, start_s: 40, end_s: 50}\n"
     "  - {kind: freeze_vessel, vessel: 3, start_s: 45, end_s: 46}\n",
     {": faults[1]: freeze_vessel of vessel 3 in [45, 46) s overlaps faults[0] (kill_vessel in [40, 50) s): a "
      "killed process cannot be frozen, nor a frozen one killed",
      "allowed: such faults at disjoint times"}},
    {"OverlappingKillsWithoutRestart",
     "  - {kind: kill_vessel, vessel: 3, start_s: 40}\n"
     "  - {kind: kill_vessel, vessel: 3, start_s: 60, end_s: 70}\n",
     {": faults[1]: kill_vessel of vessel 3 in [60, 70) s overlaps faults[0] (kill_vessel from 40 s to the end of "
      "the run): the second would silently replace the first"}},
    {"OverlappingPlantKillAndFreeze",
     "  - {kind: freeze_plant, start_s: 10, end_s: 12}\n"
     "  - {kind: kill_plant, start_s: 11}\n",
     {": faults[1]: kill_plant of the plant from 11 s to the end of the run overlaps faults[0]", "a killed process "
                                                                                                 "cannot be frozen"}},
    {"OverlappingBiases",
     "  - {kind: sensor_bias, vessel: 1, start_s: 0, end_s: 20, params: {x_m: 1}}\n"
     "  - {kind: sensor_bias, vessel: 1, start_s: 10, end_s: 30, params: {y_m: 1}}\n",
     {": faults[1]: sensor_bias on vessel 1 in [10, 30) s overlaps faults[0]", "the second would silently replace"}},
    {"OverlappingDropoutAndFreeze",
     "  - {kind: sensor_dropout, vessel: 2, start_s: 0, end_s: 20}\n"
     "  - {kind: sensor_freeze, vessel: 2, start_s: 19, end_s: 30}\n",
     {": faults[1]: sensor_freeze on vessel 2 in [19, 30) s overlaps faults[0]",
      "a sensor cannot both send nothing and repeat a frozen sample"}},
    {"LostAxisAlsoLimited",
     "  - {kind: thruster_lost, vessel: 2, start_s: 0, end_s: 20, params: {axis: yaw}}\n"
     "  - {kind: thruster_limit, vessel: 2, start_s: 5, end_s: 10, params: {axis: yaw, max_abs_nm: 1}}\n",
     {": faults[1]: thruster_limit on vessel 2 axis yaw in [5, 10) s overlaps faults[0]",
      "a lost thruster axis cannot also be limited"}},
};

INSTANTIATE_TEST_SUITE_P(FaultTimeline, BadFaultTimeline, ::testing::ValuesIn(kBadFaults),
                         [](const ::testing::TestParamInfo<BadFaults>& param_info) {
                           return std::string(param_info.param.name);
                         });

TEST_F(FaultTimelineTest, SingleVesselCannotBeIsolatedFromOtherVessels) {
  // GIVEN the paper's scenario cut to one vessel, with vessel 1 to be isolated from the other vessels
  std::string one = paper_;
  const std::string from = "  - {offset_m: [1.0, -2.0]";
  const std::size_t cut = one.find(from);
  const std::size_t end = one.find("\n\n", cut);
  ASSERT_NE(cut, std::string::npos);
  one.erase(cut, end + 1 - cut);
  const std::size_t checks = one.find("    final_distances_from_vessel1_m");
  ASSERT_NE(checks, std::string::npos);
  one.erase(checks, one.find('\n', checks) + 1 - checks);
  // WHEN it is loaded
  const std::string message =
      error_of(load_with_faults("  - {kind: partition, start_s: 0, isolate: vessel_1}\n", {}, one));
  // THEN it is refused: there is nothing to cut
  expect_message(message, {": faults[0].isolate: vessel_1 has no other vessel to be isolated from",
                           "allowed: isolate_from: all, or a scenario of 2 or more vessels"});
}

TEST_F(FaultTimelineTest, NamespacesTakeTheKindsNftablesAppliesAndRefuseTheOthers) {
  // GIVEN the paper's scenario in network namespaces (fleet.network: namespaces)
  const std::vector<std::string> in_namespaces{"fleet.network=namespaces"};
  // WHEN loss, delay and a partition are in its timeline, THEN it loads
  const Scenario& ok = loaded_or_fail(load_with_faults(
      "  - {" + kLoss + ", start_s: 0}\n"
      "  - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 50, jitter_ms: 20}}\n"
      "  - {kind: partition, start_s: 30, end_s: 40, isolate: vessel_2}\n",
      in_namespaces));
  EXPECT_EQ(ok.fleet.network, "namespaces");
  EXPECT_EQ(ok.faults.count, 3u);
  // WHEN a kind only the DDS transport applies is there, THEN it is refused, naming the entry
  for (const std::string kind : {"bursty_loss", "duplicate", "reorder"}) {
    const std::string params = kind == "bursty_loss" ? "{p_good_to_bad: 0.1, p_bad_to_good: 0.1}"
                               : kind == "duplicate" ? "{probability: 0.1}"
                                                     : "{probability: 0.1, delay_ms: 5}";
    const std::string message = error_of(load_with_faults(
        "  - {" + kLoss + ", start_s: 0}\n  - {kind: " + kind +
            ", start_s: 1, links: [{from: vessels, to: vessels}], params: " + params + "}\n",
        in_namespaces));
    expect_message(message, {": faults[1].kind: " + kind + " is applied by the DDS transport only",
                             "allowed: loss, delay or partition"});
  }
  // AND shared memory, which would bypass the namespaces' network, is refused
  expect_message(error_of(load_with_faults("  - {" + kLoss + ", start_s: 0}\n",
                                           {"fleet.transport=shm", "fleet.network=namespaces"})),
                 {": fleet.transport (override 'fleet.transport=shm'): shared memory would bypass", "allowed: udp or both"});
}

}  // namespace
}  // namespace flotilla
