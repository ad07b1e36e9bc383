// Lockstep truth loses no tick (common/dds/topics.hpp, truth_writer_qos / truth_reader_qos;
// plant/comms/truth_publisher.hpp): two real participants on DDS domain 169 over UDP on
// 127.0.0.1, the plant's TruthPublisher writing ticks of one vessel while the reader takes
// nothing for a second. The lockstep reader holds them all; the real-time one keeps only the
// newest kTruthDepth (what a gateway behind a lockstep plant used to lose). And the lockstep
// writer waits for the acknowledgement of the oldest sample it holds, then gives up after its
// patience and counts the sample: shown with a reader that keeps all and never takes, so never
// acknowledges beyond its room.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "common/dds/participant.hpp"
#include "common/dds/topic_names.hpp"
#include "common/dds/topics.hpp"
#include "flotillaPubSubTypes.h"
#include "plant/comms/truth_publisher.hpp"

namespace {

using namespace eprosima::fastdds::dds;
using namespace std::chrono_literals;

DomainParticipant* participant(std::int32_t id, std::int32_t peer) {
  flotilla::dds::ParticipantOptions options;
  options.domain_id = 169;  // no other test uses it
  options.transport = flotilla::dds::TransportMode::kUdp;
  options.participant_id = id;
  options.peers = {peer};
  options.name = "truth-flow-control-test-" + std::to_string(id);
  std::string error;
  DomainParticipant* p = flotilla::dds::make_participant(options, error);
  EXPECT_NE(p, nullptr) << error;
  return p;
}

struct WriteRun {
  std::int32_t first_id = 40;  // the writer's participant id; the reader's is the next (ctest runs the cases at once)
  bool lockstep = true;
  DataReaderQos reader_qos;
  std::uint64_t ticks = 1000;
  double patience_s = 20.0;
  bool take = true;  // after the first second
};

struct Outcome {
  std::uint64_t written_in_first_second = 0;
  std::vector<std::uint64_t> received;  // seqs, in arrival order
  std::uint64_t dropped = 0;
};

bool matched(DataWriter* writer, DataReader* reader) {
  for (int k = 0; k < 200; ++k) {  // up to 10 s
    PublicationMatchedStatus p;
    SubscriptionMatchedStatus s;
    writer->get_publication_matched_status(p);
    reader->get_subscription_matched_status(s);
    if (p.current_count > 0 && s.current_count > 0) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

void take_until_last(DataReader* reader, std::uint64_t ticks, std::vector<std::uint64_t>& received) {
  flotilla::msg::PlantTruth sample;
  SampleInfo info;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < give_up && (received.empty() || received.back() + 1 < ticks)) {
    if (reader->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) {
      std::this_thread::sleep_for(1ms);
    } else if (info.valid_data) {
      received.push_back(sample.seq());
    }
  }
}

Outcome write_while_the_reader_waits(const WriteRun& run) {
  Outcome outcome;
  DomainParticipant* plant = participant(run.first_id, run.first_id + 1);
  DomainParticipant* gateway = participant(run.first_id + 1, run.first_id);
  const std::string partition = "truth-flow-control-" + std::to_string(run.first_id);
  if (plant == nullptr || gateway == nullptr) return outcome;
  Topic* w_topic = flotilla::dds::make_topic<flotilla::msg::PlantTruthPubSubType>(plant, flotilla::dds::kTruthTopic);
  Topic* r_topic = flotilla::dds::make_topic<flotilla::msg::PlantTruthPubSubType>(gateway, flotilla::dds::kTruthTopic);
  DataWriter* writer =
      plant->create_publisher(flotilla::dds::publisher_qos(partition))->create_datawriter(w_topic, flotilla::dds::truth_writer_qos(run.lockstep));
  DataReader* reader = gateway->create_subscriber(flotilla::dds::subscriber_qos(partition))->create_datareader(r_topic, run.reader_qos);
  if (writer != nullptr && reader != nullptr && matched(writer, reader)) {
    flotilla::plant::TruthHistory<flotilla::msg::PlantTruth> history({1}, run.ticks);
    std::atomic<std::uint64_t> written{0};
    flotilla::plant::TruthPublisher publisher(writer, history, !run.lockstep, run.patience_s);
    std::thread writing([&] {
      flotilla::msg::PlantTruth sample;
      sample.vessel_id(1);
      for (std::uint64_t seq = 0; seq < run.ticks; ++seq) {
        sample.seq(seq);
        publisher.publish(sample, true);
        written.store(seq + 1);
      }
    });
    std::this_thread::sleep_for(1s);  // the gateway busy elsewhere
    outcome.written_in_first_second = written.load();
    if (run.take) take_until_last(reader, run.ticks, outcome.received);
    writing.join();
    publisher.stop();
    outcome.dropped = publisher.dropped();
  } else {
    ADD_FAILURE() << "no writer and reader matched";
  }
  flotilla::dds::destroy_participant(gateway);
  flotilla::dds::destroy_participant(plant);
  return outcome;
}

TEST(TruthFlowControl, TheLockstepReaderHoldsAThousandUntakenTicksAndLosesNone) {
  WriteRun run;
  run.reader_qos = flotilla::dds::truth_reader_qos(true);
  const Outcome o = write_while_the_reader_waits(run);
  ASSERT_EQ(o.received.size(), run.ticks);
  for (std::uint64_t k = 0; k < run.ticks; ++k) ASSERT_EQ(o.received[k], k) << "tick " << k;
  EXPECT_EQ(o.dropped, 0u);
}

TEST(TruthFlowControl, TheRealTimeReaderKeepsTheLastAndTheWriterNeverWaits) {
  WriteRun run;
  run.first_id = 42;
  run.lockstep = false;
  run.reader_qos = flotilla::dds::truth_reader_qos(false);
  const Outcome o = write_while_the_reader_waits(run);
  EXPECT_EQ(o.written_in_first_second, run.ticks);
  ASSERT_FALSE(o.received.empty());
  EXPECT_EQ(o.received.back(), run.ticks - 1);
  EXPECT_LE(o.received.size(), static_cast<std::size_t>(flotilla::dds::kTruthDepth));  // the older ticks are gone
}

TEST(TruthFlowControl, TheLockstepWriterWaitsForTheAcknowledgementThenGivesUpAndCounts) {
  WriteRun run;
  run.first_id = 44;
  run.reader_qos = flotilla::dds::truth_reader_qos(true);
  run.reader_qos.history().kind = KEEP_ALL_HISTORY_QOS;  // room for kLockstepTruthReaderDepth, then none
  const auto depth = static_cast<std::uint64_t>(flotilla::dds::kTruthDepth);
  const auto room = static_cast<std::uint64_t>(flotilla::dds::kLockstepTruthReaderDepth);
  run.ticks = room + depth + 3;
  run.patience_s = 0.5;
  run.take = false;
  const Outcome o = write_while_the_reader_waits(run);
  // The reader acknowledged what it had room for; the writer then held kTruthDepth unacknowledged
  // samples, and each later one waited 0.5 s in vain.
  EXPECT_LE(o.written_in_first_second, room + depth + 2);
  EXPECT_EQ(o.dropped, 3u);
}

}  // namespace
