// Shared-memory capacity by role (common/dds/participant.hpp, shm_capacity_for): the sizes each
// role asks for, and that a real participant's segment in /dev/shm has the size it asked for.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "common/dds/participant.hpp"

namespace {

using flotilla::dds::ParticipantOptions;
using flotilla::dds::ShmRole;

ParticipantOptions sized(ShmRole role, std::size_t vessels) {
  ParticipantOptions options;
  flotilla::dds::shm_capacity_for(role, vessels, options);
  return options;
}

// The Fast DDS segment files in /dev/shm ("fastrtps_<id>", not the ports, locks or mutexes).
std::set<std::string> segment_files() {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 && name.find("port") == std::string::npos && name.find('_', 9) == std::string::npos)
      names.insert(name);
  }
  return names;
}

TEST(ShmCapacity, EveryRoleGrowsWithTheFleet) {
  for (ShmRole role : {ShmRole::kPlant, ShmRole::kGateway, ShmRole::kVessel}) {
    EXPECT_EQ(sized(role, 1).shm_segment_bytes, 512u * 1024u);  // the library's default at small fleets
    EXPECT_EQ(sized(role, 1000).shm_port_cells, sized(role, 64).shm_port_cells);  // capped at the capacity
  }
  EXPECT_EQ(sized(ShmRole::kPlant, 1).shm_port_cells, 512u);  // the library's default
  EXPECT_EQ(sized(ShmRole::kPlant, 32).shm_port_cells, 8192u);  // 128 ticks of the plant's 64 samples
  EXPECT_EQ(sized(ShmRole::kPlant, 32).shm_segment_bytes, 8u << 20);
  EXPECT_EQ(sized(ShmRole::kPlant, 64).shm_segment_bytes, 16u << 20);
  EXPECT_EQ(sized(ShmRole::kGateway, 1).shm_port_cells, 512u);
  EXPECT_EQ(sized(ShmRole::kGateway, 32).shm_port_cells, 8192u);
  EXPECT_EQ(sized(ShmRole::kGateway, 32).shm_segment_bytes, 8u << 20);
  EXPECT_EQ(sized(ShmRole::kVessel, 4).shm_port_cells, 512u);
  EXPECT_EQ(sized(ShmRole::kVessel, 32).shm_port_cells, 2048u);
  EXPECT_EQ(sized(ShmRole::kVessel, 32).shm_segment_bytes, 2u << 20);
}

// The sizes reach the library: the participant's segment file is as large as asked.
TEST(ShmCapacity, ARealParticipantsSegmentHasTheSizeAskedFor) {
  const std::set<std::string> before = segment_files();
  ParticipantOptions options = sized(ShmRole::kPlant, 32);
  options.domain_id = 168;  // no other test uses it
  options.transport = flotilla::dds::TransportMode::kShm;
  options.participant_id = 40;
  options.peers = {41};
  options.name = "shm-capacity-test";
  std::string error;
  eprosima::fastdds::dds::DomainParticipant* participant = flotilla::dds::make_participant(options, error);
  ASSERT_NE(participant, nullptr) << error;
  std::set<std::string> created;
  for (const std::string& name : segment_files()) {
    if (before.count(name) == 0) created.insert(name);
  }
  ASSERT_EQ(created.size(), 1u) << "one new segment file in /dev/shm";
  const auto bytes = std::filesystem::file_size("/dev/shm/" + *created.begin());
  EXPECT_GE(bytes, std::uintmax_t{8u << 20});
  EXPECT_LT(bytes, std::uintmax_t{12u << 20});  // the segment plus the library's bookkeeping
  flotilla::dds::destroy_participant(participant);
}

}  // namespace
