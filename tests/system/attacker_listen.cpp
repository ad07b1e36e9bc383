// flotilla-attacker listen and unauthorised (attacker_main.cpp).
//   listen: one subscriber in partition "*" with a reader on every fleet topic (nav, formation,
//     telemetry, truth, truth replay, sensor and actuator of vessels 1..N), each with the QoS that matches the
//     fleet's writers; for --seconds it takes and counts the samples per topic, and counts the
//     remote participants, publications and subscriptions its participant discovered (listener
//     callbacks, so SEDP of a fleet that hides its endpoints shows as 0).
//   unauthorised: with --security-dir/--identity of vessel --as, tries a NavState writer in
//     another vessel's partition, a FormationCommand writer (partition gateway) and a SensorState
//     writer (partition plant); and as the control, a NavState writer in its own partition. Access
//     control refuses at create_datawriter (nullptr).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <cstdio>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotillaPubSubTypes.h"
#include "tests/system/attacker_support.hpp"

namespace flotilla::attacker {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GUID_t;
namespace rtps = eprosima::fastrtps::rtps;

// The participant names of the fleet's processes (common/dds/participant.hpp's name option).
bool is_fleet(const std::string& name) {
  return name == "flotilla-plant" || name == "flotilla-gateway" || name.rfind("flotilla-vessel-", 0) == 0;
}

// Remote participants and endpoints, by GUID (a re-announcement is not a new one); those of the
// fleet's processes (by participant name) also on their own.
class DiscoveryCounter : public DomainParticipantListener {
 public:
  void on_participant_discovery(DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard<std::mutex> lock(mutex_);
    participants_.insert(info.info.m_guid);
    const std::string name = info.info.m_participantName.to_string();
    names_.insert(name);
    if (is_fleet(name)) fleet_.insert(info.info.m_guid.guidPrefix);
  }
  void on_subscriber_discovery(DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    readers_.insert(info.info.guid());
    if (fleet_.count(info.info.guid().guidPrefix) > 0) fleet_readers_.insert(info.info.guid());
    topics_.insert(info.info.topicName().to_string());
  }
  void on_publisher_discovery(DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    writers_.insert(info.info.guid());
    if (fleet_.count(info.info.guid().guidPrefix) > 0) fleet_writers_.insert(info.info.guid());
    topics_.insert(info.info.topicName().to_string());
  }
  Json summary(const rtps::GuidPrefix_t& own) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto remote = [&own](const std::set<GUID_t>& guids) {
      std::uint64_t n = 0;
      for (const GUID_t& g : guids) n += g.guidPrefix == own ? 0 : 1;
      return n;
    };
    std::string topics, names;
    for (const std::string& t : topics_) topics += (topics.empty() ? "" : ",") + t;
    for (const std::string& n : names_) names += (names.empty() ? "" : ",") + n;
    return Json()
        .count("participants", remote(participants_))
        .count("publications", remote(writers_))
        .count("subscriptions", remote(readers_))
        .count("fleet_participants", fleet_.size())
        .count("fleet_publications", fleet_writers_.size())
        .count("fleet_subscriptions", fleet_readers_.size())
        .text("participant_names", names)
        .text("topics", topics);
  }

 private:
  std::mutex mutex_;
  std::set<GUID_t> participants_, readers_, writers_;
  std::set<std::string> topics_, names_;
  std::set<rtps::GuidPrefix_t> fleet_;  // participants named as the fleet's processes
  std::set<GUID_t> fleet_readers_, fleet_writers_;
};

struct CountedReader {
  std::string topic;
  DataReader* reader = nullptr;
  std::function<bool(DataReader*)> take_one;  // true while a sample was taken (valid or not)
  std::uint64_t samples = 0;
};

template <typename Sample>
std::function<bool(DataReader*)> taker(std::uint64_t& valid) {
  return [&valid](DataReader* r) {
    Sample s;
    SampleInfo info;
    if (r->take_next_sample(&s, &info) != ReturnCode_t::RETCODE_OK) return false;
    valid += info.valid_data ? 1 : 0;
    return true;
  };
}

template <typename PubSub, typename Sample>
bool add_reader(DomainParticipant* p, Subscriber* s, const std::string& topic, const DataReaderQos& qos,
                std::vector<CountedReader>& out) {
  Topic* t = dds::make_topic<PubSub>(p, topic);
  DataReader* r = t ? s->create_datareader(t, qos) : nullptr;
  if (r == nullptr) return false;
  out.push_back(CountedReader{topic, r, nullptr, 0});
  return true;
}

bool make_readers(DomainParticipant* p, int vessels, std::vector<CountedReader>& out) {
  Subscriber* s = p->create_subscriber(dds::subscriber_qos("*"));
  if (s == nullptr) return false;
  bool ok = add_reader<msg::NavStatePubSubType, msg::NavState>(p, s, dds::kNavTopic, dds::state_reader_qos(false), out) &&
            add_reader<msg::FormationCommandPubSubType, msg::FormationCommand>(p, s, dds::kFormationTopic,
                                                                              dds::formation_reader_qos(), out) &&
            add_reader<msg::TelemetryPubSubType, msg::Telemetry>(p, s, dds::kTelemetryTopic, dds::record_reader_qos(64), out) &&
            add_reader<msg::PlantTruthPubSubType, msg::PlantTruth>(p, s, dds::kTruthTopic, dds::truth_reader_qos(false), out) &&
            add_reader<msg::PlantTruthPubSubType, msg::PlantTruth>(p, s, dds::kTruthReplayTopic, dds::truth_reader_qos(false), out);
  for (int id = 1; ok && id <= vessels; ++id) {
    ok = add_reader<msg::SensorStatePubSubType, msg::SensorState>(p, s, dds::sensor_topic_name(id),
                                                                  dds::state_reader_qos(false), out) &&
         add_reader<msg::ActuatorCommandPubSubType, msg::ActuatorCommand>(p, s, dds::actuator_topic_name(id),
                                                                          dds::state_reader_qos(false), out);
  }
  return ok;
}

// The take function of each reader, bound to its own counter (after the vector stopped growing).
void bind_takers(std::vector<CountedReader>& readers) {
  for (CountedReader& r : readers) {
    if (r.topic == dds::kNavTopic) r.take_one = taker<msg::NavState>(r.samples);
    else if (r.topic == dds::kFormationTopic) r.take_one = taker<msg::FormationCommand>(r.samples);
    else if (r.topic == dds::kTelemetryTopic) r.take_one = taker<msg::Telemetry>(r.samples);
    else if (r.topic == dds::kTruthTopic || r.topic == dds::kTruthReplayTopic) r.take_one = taker<msg::PlantTruth>(r.samples);
    else if (r.topic.find("sensor") != std::string::npos) r.take_one = taker<msg::SensorState>(r.samples);
    else r.take_one = taker<msg::ActuatorCommand>(r.samples);
  }
}

int fail(const std::string& mode, const std::string& error) {
  std::fprintf(stderr, "flotilla-attacker %s: %s\n", mode.c_str(), error.c_str());
  std::printf("%s\n", Json().text("mode", mode).flag("ok", false).text("error", error).str().c_str());
  return 1;
}

}  // namespace

int run_listen(const Options& o) {
  DiscoveryCounter discovery;
  std::string error;
  DomainParticipant* p = make_attacker_participant(o, "flotilla-attacker-listen", &discovery, error);
  if (p == nullptr) return fail(o.mode, error);
  std::vector<CountedReader> readers;
  if (!make_readers(p, o.vessels, readers)) {
    dds::destroy_participant(p);
    return fail(o.mode, "cannot create the readers");
  }
  bind_takers(readers);
  const std::int64_t start = rt::monotonic_now_ns();
  while (!g_stop && seconds_since(start) < o.seconds) {
    for (CountedReader& r : readers) {
      while (r.take_one(r.reader)) {
      }
    }
    sleep_until(rt::monotonic_now_ns() + 10'000'000);
  }
  Json samples, matched;
  std::uint64_t total = 0, total_matched = 0;
  for (CountedReader& r : readers) {
    SubscriptionMatchedStatus status{};
    r.reader->get_subscription_matched_status(status);
    samples.count(r.topic, r.samples);
    matched.count(r.topic, static_cast<std::uint64_t>(status.total_count));
    total += r.samples;
    total_matched += static_cast<std::uint64_t>(status.total_count);
  }
  const Json out = Json()
                       .text("mode", o.mode)
                       .flag("ok", true)
                       .flag("secured", !o.security_dir.empty())
                       .num("seconds", seconds_since(start))
                       .count("samples_total", total)
                       .object("samples", samples)
                       .count("matched_publications_total", total_matched)
                       .object("matched_publications", matched)
                       .object("discovered", discovery.summary(p->guid().guidPrefix));
  dds::destroy_participant(p);
  std::printf("%s\n", out.str().c_str());
  return 0;
}

namespace {

// A writer of `topic` in a publisher of `partition`: whether each could be created.
template <typename PubSub>
Json try_writer(DomainParticipant* p, const std::string& topic, const std::string& partition, const DataWriterQos& qos) {
  Topic* t = dds::make_topic<PubSub>(p, topic);
  Publisher* pub = t ? p->create_publisher(dds::publisher_qos(partition)) : nullptr;
  DataWriter* w = pub ? pub->create_datawriter(t, qos) : nullptr;
  return Json()
      .text("topic", topic)
      .text("partition", partition)
      .flag("topic_created", t != nullptr)
      .flag("publisher_created", pub != nullptr)
      .flag("writer_created", w != nullptr)
      .flag("refused", w == nullptr);
}

}  // namespace

int run_unauthorised(const Options& o) {
  std::string error;
  DomainParticipant* p = make_attacker_participant(o, "flotilla-attacker-unauthorised", nullptr, error);
  if (p == nullptr) return fail(o.mode, error);
  const int other = o.as_vessel % o.vessels + 1;
  const std::string other_partition = dds::vessel_partition(o.as_vessel == 2 ? 3 : 2);
  const Json nav_other = try_writer<msg::NavStatePubSubType>(p, dds::kNavTopic, other_partition, dds::state_writer_qos(false));
  const Json formation =
      try_writer<msg::FormationCommandPubSubType>(p, dds::kFormationTopic, dds::kGatewayPartition, dds::formation_writer_qos());
  const Json sensor = try_writer<msg::SensorStatePubSubType>(p, dds::sensor_topic_name(other), dds::kPlantPartition,
                                                             dds::state_writer_qos(false));
  const Json nav_own = try_writer<msg::NavStatePubSubType>(p, dds::kNavTopic, dds::vessel_partition(o.as_vessel),
                                                           dds::state_writer_qos(false));
  const Json out = Json()
                       .text("mode", o.mode)
                       .flag("ok", true)
                       .flag("secured", !o.security_dir.empty())
                       .text("identity", o.identity)
                       .integer("as_vessel", o.as_vessel)
                       .object("nav_other_vessel", nav_other)
                       .object("formation", formation)
                       .object("sensor_as_plant", sensor)
                       .object("nav_own_control", nav_own);
  dds::destroy_participant(p);
  std::printf("%s\n", out.str().c_str());
  return 0;
}

}  // namespace flotilla::attacker
