// A vessel's NavState subscriber (common/dds/topics.hpp, other_vessels_subscriber_qos): the
// partitions of the fleet's other vessels, so that its own NavState writer never matches its
// reader. Two real participants on DDS domain 174 over UDP on 127.0.0.1, each a vessel of a
// fleet of two with the lockstep QoS: vessel 1's reader hears vessel 2 and not itself.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "common/dds/participant.hpp"
#include "common/dds/topic_names.hpp"
#include "common/dds/topics.hpp"
#include "flotillaPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;
using namespace std::chrono_literals;
namespace dds = flotilla::dds;

std::vector<std::string> partitions(const SubscriberQos& qos) {
  std::vector<std::string> names;
  for (auto it = qos.partition().begin(); it != qos.partition().end(); ++it) names.emplace_back(it->name());
  return names;
}

TEST(OtherVesselsSubscriber, NamesEveryOtherVesselOfTheFleet) {
  EXPECT_EQ(partitions(dds::other_vessels_subscriber_qos(2, 4)),
            (std::vector<std::string>{"vessel_1", "vessel_3", "vessel_4"}));
  EXPECT_EQ(partitions(dds::other_vessels_subscriber_qos(4, 4)),
            (std::vector<std::string>{"vessel_1", "vessel_2", "vessel_3"}));
  // A fleet of one: no neighbour, and not the default partition either (that would match any
  // writer without one).
  EXPECT_EQ(partitions(dds::other_vessels_subscriber_qos(1, 1)), (std::vector<std::string>{dds::kNoVesselPartition}));
}

struct Vessel {
  DomainParticipant* participant = nullptr;
  DataWriter* writer = nullptr;
  DataReader* reader = nullptr;

  Vessel(std::int32_t id, std::int32_t fleet) {
    dds::ParticipantOptions options;
    options.domain_id = 174;  // no other test uses it
    options.transport = dds::TransportMode::kUdp;
    options.participant_id = id;
    options.peers = {1, 2};
    options.name = "nav-partition-test-" + std::to_string(id);
    std::string error;
    participant = dds::make_participant(options, error);
    if (participant == nullptr) {
      ADD_FAILURE() << error;
      return;
    }
    Topic* nav = dds::make_topic<flotilla::msg::NavStatePubSubType>(participant, dds::kNavTopic);
    Publisher* publisher = participant->create_publisher(dds::publisher_qos(dds::vessel_partition(id)));
    Subscriber* subscriber = participant->create_subscriber(dds::other_vessels_subscriber_qos(id, fleet));
    writer = publisher->create_datawriter(nav, dds::nav_writer_qos(true));
    reader = subscriber->create_datareader(nav, dds::state_reader_qos(true));
    EXPECT_NE(writer, nullptr);
    EXPECT_NE(reader, nullptr);
  }
  ~Vessel() {
    if (participant != nullptr) dds::destroy_participant(participant);
  }
  void write(std::int32_t id, std::uint64_t seq) {
    flotilla::msg::NavState nav;
    nav.vessel_id(id);
    nav.seq(seq);
    writer->write(&nav);
  }
};

TEST(OtherVesselsSubscriber, AVesselHearsItsNeighbourAndNotItself) {
  Vessel one(1, 2);
  Vessel two(2, 2);
  ASSERT_NE(one.reader, nullptr);
  ASSERT_NE(two.writer, nullptr);
  // GIVEN both discovered: vessel 1's reader and vessel 2's writer matched
  SubscriptionMatchedStatus heard;
  PublicationMatchedStatus told;
  for (int k = 0; k < 200 && (heard.current_count < 1 || told.current_count < 1); ++k) {  // up to 10 s
    std::this_thread::sleep_for(50ms);
    one.reader->get_subscription_matched_status(heard);
    two.writer->get_publication_matched_status(told);
  }
  ASSERT_EQ(told.current_count, 1) << "vessel 2's writer matched no reader";
  std::this_thread::sleep_for(200ms);  // a reader that matched itself would have done so by now
  one.reader->get_subscription_matched_status(heard);
  ASSERT_EQ(heard.current_count, 1) << "vessel 1's reader matched " << heard.current_count << " writers";
  // WHEN each vessel writes its NavState
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    one.write(1, seq);
    two.write(2, seq);
  }
  // THEN vessel 1 takes vessel 2's five, and none of its own
  std::vector<std::int32_t> ids;
  flotilla::msg::NavState nav;
  SampleInfo info;
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  while (ids.size() < 5 && std::chrono::steady_clock::now() < give_up) {
    if (one.reader->take_next_sample(&nav, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) ids.push_back(nav.vessel_id());
    } else {
      std::this_thread::sleep_for(5ms);
    }
  }
  std::this_thread::sleep_for(200ms);  // anything of its own would be in by now (it would come first, in-process)
  while (one.reader->take_next_sample(&nav, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) ids.push_back(nav.vessel_id());
  EXPECT_EQ(ids, (std::vector<std::int32_t>(5, 2)));
  PublicationMatchedStatus own;
  one.writer->get_publication_matched_status(own);
  EXPECT_EQ(own.current_count, 1) << "vessel 1's writer: matched by vessel 2's reader only";
}

}  // namespace
