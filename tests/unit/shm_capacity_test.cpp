// Shared-memory capacity by role (common/dds/participant.hpp, shm_capacity_for): the sizes each
// role asks for, and that a real participant's segment in /dev/shm has the size it asked for.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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

// The Fast DDS segments this process maps ("/dev/shm/fastrtps_<id>", not the ports, locks or
// mutexes): other processes' segments, created meanwhile by tests running in parallel, are not.
std::set<std::string> mapped_segments() {
  std::set<std::string> paths;
  std::ifstream maps("/proc/self/maps");
  std::string line;
  const std::string prefix = "/dev/shm/fastrtps_";
  while (std::getline(maps, line)) {
    const auto at = line.find(prefix);
    if (at == std::string::npos) continue;
    const std::string path = line.substr(at);
    if (path.find("port") == std::string::npos && path.find('_', prefix.size()) == std::string::npos) paths.insert(path);
  }
  return paths;
}

TEST(ShmCapacity, EveryRoleGrowsWithTheFleet) {
  for (ShmRole role : {ShmRole::kPlant, ShmRole::kGateway, ShmRole::kVessel}) {
    EXPECT_EQ(sized(role, 1).shm_segment_bytes, 512u * 1024u);  // the library's default at small fleets
    EXPECT_EQ(sized(role, 1000).shm_port_cells, sized(role, 64).shm_port_cells);  // capped at the capacity
  }
  EXPECT_EQ(sized(ShmRole::kPlant, 1).shm_port_cells, 512u);  // the library's default
  EXPECT_EQ(sized(ShmRole::kPlant, 32).shm_port_cells, 8192u);  // 128 ticks of the plant's 64 samples
  EXPECT_EQ(sized(ShmRole::kPlant, 32).shm_segment_bytes, 4u << 20);
  EXPECT_EQ(sized(ShmRole::kPlant, 64).shm_segment_bytes, 8u << 20);
  EXPECT_EQ(sized(ShmRole::kGateway, 1).shm_port_cells, 512u);
  EXPECT_EQ(sized(ShmRole::kGateway, 32).shm_port_cells, 8192u);
  EXPECT_EQ(sized(ShmRole::kGateway, 32).shm_segment_bytes, 4u << 20);
  EXPECT_EQ(sized(ShmRole::kVessel, 4).shm_port_cells, 512u);
  EXPECT_EQ(sized(ShmRole::kVessel, 32).shm_port_cells, 2048u);
  EXPECT_EQ(sized(ShmRole::kVessel, 32).shm_segment_bytes, 512u * 1024u);  // the library's default
  EXPECT_EQ(sized(ShmRole::kVessel, 64).shm_segment_bytes, 1u << 20);
}

// The sizes reach the library: the participant's segment file is as large as asked.
TEST(ShmCapacity, ARealParticipantsSegmentHasTheSizeAskedFor) {
  ParticipantOptions options = sized(ShmRole::kPlant, 32);
  options.domain_id = 168;  // no other test uses it
  options.transport = flotilla::dds::TransportMode::kShm;
  options.participant_id = 40;
  options.peers = {41};
  options.name = "shm-capacity-test";
  std::string error;
  eprosima::fastdds::dds::DomainParticipant* participant = flotilla::dds::make_participant(options, error);
  ASSERT_NE(participant, nullptr) << error;
  const std::set<std::string> segments = mapped_segments();
  ASSERT_EQ(segments.size(), 1u) << "this process maps one segment, its participant's";
  const auto bytes = std::filesystem::file_size(*segments.begin());
  EXPECT_GE(bytes, std::uintmax_t{4u << 20});
  EXPECT_LT(bytes, std::uintmax_t{6u << 20});  // the segment plus the library's bookkeeping
  flotilla::dds::destroy_participant(participant);
}

}  // namespace
