// flotilla-dds-pingpong: the bare DDS round trip, as the baseline of the timing report.
//   flotilla-dds-pingpong --role pong --domain D --transport shm|udp|both [--duration S] [--fifo-priority P]
//   flotilla-dds-pingpong --role ping --domain D --transport shm|udp|both --rate-hz F --duration S
//                         --out FILE [--warmup S] [--fifo-priority P] [--slow-us T]
// The ping side writes a SensorState at a fixed rate (the plant's type, QoS and transport); the
// pong side answers each with an ActuatorCommand from its reader thread (the vessel's type and
// QoS, nothing in between: no mailbox, no control thread). The ping side records the round trip
// from its send to the answer's DDS reception time into a fixed-bucket histogram and writes
//   {"role": "ping", "transport", "rate_hz", "sent", "answered", "unanswered",
//    "round_trip_us": {count, mean, p50, p90, p99, p999, max, ...},
//    "slow_threshold_us", "stalls": [{"kind", "start_ns", "end_ns"}], "stalls_dropped"}
// where stalls are what the timing report matches the vessels' overruns with, on CLOCK_MONOTONIC
// (ns, one clock for every process): each round trip longer than --slow-us T (default 2000 us;
// kind "round_trip", from the ping's send to the answer's reception) and each send that woke
// more than T late (kind "send_wakeup", from its deadline to its wake-up); the first 4096 of each.
// --fifo-priority P runs every thread of the process (Fast DDS's included) at SCHED_FIFO P, as
// the fleet's comms threads run (firmware.realtime.comms_fifo_priority); 0 or absent: normal.
// --security-dir DIR joins a secured fleet's domain with the fleet's keys (tools/security/): the
// identities dds_ping and dds_pong, allowed only the ping-pong topics.
// Exit codes: 0 ok, 1 DDS failed or no answer came, 2 bad usage.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/participant.hpp"
#include "common/dds/reader_waitset.hpp"
#include "common/dds/topics.hpp"
#include "common/results/timing_json.hpp"
#include "common/rt/latency_histogram.hpp"
#include "common/rt/mono_clock.hpp"
#include "common/rt/realtime_setup.hpp"
#include "flotillaPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;
namespace msg = flotilla::msg;

constexpr const char* kUsage =
    "usage: flotilla-dds-pingpong --role ping|pong --domain D --transport shm|udp|both\n"
    "                             [--rate-hz F] [--duration S] [--warmup S] [--out FILE] [--fifo-priority P]\n"
    "                             [--security-dir DIR] [--slow-us T]\n";
using flotilla::dds::kPingTopic;  // SensorState, ping -> pong
using flotilla::dds::kPongTopic;  // ActuatorCommand, pong -> ping
using flotilla::dds::kPingPartition;
using flotilla::dds::kPongPartition;
constexpr std::int32_t kPingParticipantId = flotilla::dds::kFirstToolParticipantId + 4;
constexpr std::int32_t kPongParticipantId = flotilla::dds::kFirstToolParticipantId + 5;
constexpr std::int32_t kPingKey = 1;
constexpr std::size_t kMaxStalls = 4096;  // per kind

// A stretch of CLOCK_MONOTONIC time in which the ping-pong was held up (see the header).
struct Stall {
  const char* kind;
  std::int64_t start_ns;
  std::int64_t end_ns;
};

// The stalls of one thread: the first kMaxStalls, the others counted.
struct StallLog {
  std::vector<Stall> stalls;
  std::uint64_t dropped = 0;
  StallLog() { stalls.reserve(kMaxStalls); }
  void add(const char* kind, std::int64_t start_ns, std::int64_t end_ns) {
    if (stalls.size() < kMaxStalls) stalls.push_back(Stall{kind, start_ns, end_ns});
    else ++dropped;
  }
};

// CLOCK_REALTIME minus CLOCK_MONOTONIC now: maps DDS's wall-clock stamps to CLOCK_MONOTONIC.
std::int64_t realtime_minus_monotonic_ns() {
  const std::int64_t mono_ns = flotilla::rt::monotonic_now_ns();
  return flotilla::rt::realtime_now_ns() - mono_ns;
}

void add_stalls(nlohmann::ordered_json& doc, double slow_us, const StallLog& sends, const StallLog& round_trips) {
  doc["slow_threshold_us"] = slow_us;
  doc["stalls_dropped"] = sends.dropped + round_trips.dropped;
  nlohmann::ordered_json stalls = nlohmann::ordered_json::array();
  for (const StallLog* log : {&sends, &round_trips}) {
    for (const Stall& s : log->stalls) stalls.push_back({{"kind", s.kind}, {"start_ns", s.start_ns}, {"end_ns", s.end_ns}});
  }
  doc["stalls"] = stalls;
}

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla-dds-pingpong: %s\n%s", message.c_str(), kUsage);
  return 2;
}

bool parse_number(const std::string& text, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && out >= lo && out <= hi;
}

// The participant, one writer and one reader of the round trip, on the fleet's QoS.
struct Endpoints {
  DomainParticipant* participant = nullptr;
  DataWriter* writer = nullptr;
  DataReader* reader = nullptr;

  bool make(bool ping, std::uint32_t domain, flotilla::dds::TransportMode transport, const std::string& security_dir,
            std::string& error) {
    flotilla::dds::ParticipantOptions options;
    options.security_dir = security_dir;  // its own identities in the fleet's keys: dds_ping, dds_pong
    options.security_identity = ping ? "dds_ping" : "dds_pong";
    options.domain_id = domain;
    options.transport = transport;
    options.participant_id = ping ? kPingParticipantId : kPongParticipantId;
    options.name = ping ? "flotilla-dds-ping" : "flotilla-dds-pong";
    participant = flotilla::dds::make_participant(options, error);
    if (participant == nullptr) return false;
    Topic* ping_topic = flotilla::dds::make_topic<msg::SensorStatePubSubType>(participant, kPingTopic);
    Topic* pong_topic = flotilla::dds::make_topic<msg::ActuatorCommandPubSubType>(participant, kPongTopic);
    Publisher* publisher = participant->create_publisher(flotilla::dds::publisher_qos(ping ? kPingPartition : kPongPartition));
    Subscriber* subscriber = participant->create_subscriber(flotilla::dds::subscriber_qos(ping ? kPongPartition : kPingPartition));
    if (ping_topic == nullptr || pong_topic == nullptr || publisher == nullptr || subscriber == nullptr) {
      error = "cannot create the ping-pong topics";
      return false;
    }
    writer = publisher->create_datawriter(ping ? ping_topic : pong_topic, flotilla::dds::state_writer_qos(false));
    reader = subscriber->create_datareader(ping ? pong_topic : ping_topic, flotilla::dds::state_reader_qos(false));
    if (writer == nullptr || reader == nullptr) {
      error = "cannot create the ping-pong writer or reader";
      return false;
    }
    return true;
  }
  bool matched() const {
    PublicationMatchedStatus pub;
    SubscriptionMatchedStatus sub;
    writer->get_publication_matched_status(pub);
    reader->get_subscription_matched_status(sub);
    return pub.current_count > 0 && sub.current_count > 0;
  }
};

int run_pong(Endpoints& e, double duration_s) {
  flotilla::dds::ReaderWaitSet waitset;
  waitset.add(e.reader);
  const std::int64_t end_ns = flotilla::rt::monotonic_now_ns() + std::llround(duration_s * 1e9);
  msg::SensorState ping;
  msg::ActuatorCommand pong;
  SampleInfo info;
  std::uint64_t answered = 0;
  while (!g_stop && (duration_s <= 0 || flotilla::rt::monotonic_now_ns() < end_ns)) {
    waitset.wait(0.1);
    while (e.reader->take_next_sample(&ping, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      pong.vessel_id(ping.vessel_id());
      pong.seq(ping.seq());
      pong.sensor_seq(ping.seq());
      pong.sensor_plant_send_ns(ping.plant_send_ns());
      pong.stamp_s(ping.stamp_s());
      e.writer->write(&pong);
      ++answered;
    }
  }
  waitset.detach_all();
  std::fprintf(stderr, "flotilla-dds-pingpong: pong answered %llu pings\n", static_cast<unsigned long long>(answered));
  return 0;
}

int run_ping(Endpoints& e, double rate_hz, double duration_s, double warmup_s, double slow_us,
             const std::string& out, const std::string& transport, int fifo_priority) {
  const std::int64_t give_up_ns = flotilla::rt::monotonic_now_ns() + 15'000'000'000;
  while (!e.matched()) {
    if (g_stop || flotilla::rt::monotonic_now_ns() > give_up_ns) {
      std::fprintf(stderr, "flotilla-dds-pingpong: no pong matched within 15 s\n");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::int64_t period_ns = std::llround(1e9 / rate_hz);
  const std::uint64_t warmup = static_cast<std::uint64_t>(std::llround(warmup_s * rate_hz));
  const std::uint64_t total = warmup + static_cast<std::uint64_t>(std::llround(duration_s * rate_hz));
  flotilla::rt::LatencyHistogram round_trip;
  // Which measured pings were answered, one flag each, kept apart from the round-trip count: an
  // answer twice, or to a ping never sent, is counted as unexpected, not as answered.
  std::vector<std::uint8_t> answered_seq(static_cast<std::size_t>(total) + 1, 0);
  std::uint64_t unexpected = 0;
  const std::int64_t slow_ns = std::llround(slow_us * 1e3);
  StallLog send_stalls;        // the ping thread's
  StallLog round_trip_stalls;  // the receiver thread's

  std::thread receiver([&] {
    flotilla::dds::ReaderWaitSet waitset;
    waitset.add(e.reader);
    msg::ActuatorCommand pong;
    SampleInfo info;
    while (!g_stop) {
      waitset.wait(0.05);
      while (e.reader->take_next_sample(&pong, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const std::uint64_t seq = pong.sensor_seq();
        // The send stamp travels in the sample (wall clock, as DDS's reception stamp).
        if (seq <= warmup) continue;
        if (seq > total || answered_seq[static_cast<std::size_t>(seq)] != 0) {
          ++unexpected;
          continue;
        }
        answered_seq[static_cast<std::size_t>(seq)] = 1;
        const std::int64_t trip_ns = info.reception_timestamp.to_ns() - pong.sensor_plant_send_ns();
        round_trip.record_ns(trip_ns);
        if (trip_ns > slow_ns) {
          const std::int64_t offset_ns = realtime_minus_monotonic_ns();
          round_trip_stalls.add("round_trip", pong.sensor_plant_send_ns() - offset_ns,
                                info.reception_timestamp.to_ns() - offset_ns);
        }
      }
    }
    waitset.detach_all();
  });

  msg::SensorState ping;
  ping.vessel_id(kPingKey);
  ping.mission_running(true);
  std::int64_t deadline_ns = flotilla::rt::monotonic_now_ns();
  for (std::uint64_t k = 1; k <= total && !g_stop; ++k) {
    deadline_ns += period_ns;
    flotilla::rt::sleep_until_ns(deadline_ns);
    const std::int64_t woke_ns = flotilla::rt::monotonic_now_ns();
    if (woke_ns - deadline_ns > slow_ns) send_stalls.add("send_wakeup", deadline_ns, woke_ns);
    ping.seq(k);
    ping.stamp_s(static_cast<double>(k) / rate_hz);
    ping.plant_send_ns(flotilla::rt::realtime_now_ns());  // the clock of DDS's reception stamps
    e.writer->write(&ping);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the last answers
  g_stop = true;
  receiver.join();

  const std::uint64_t measured = total - warmup;
  std::uint64_t unanswered = 0;  // measured pings with no answer, flag by flag
  for (std::uint64_t k = warmup + 1; k <= total; ++k) unanswered += answered_seq[static_cast<std::size_t>(k)] == 0 ? 1 : 0;
  std::ofstream file(out);
  nlohmann::ordered_json doc = {{"role", "ping"}, {"transport", transport}, {"rate_hz", rate_hz},
                                {"fifo_priority", fifo_priority}, {"sent", measured}, {"answered", round_trip.count()},
                                {"unanswered", unanswered}, {"unexpected", unexpected},
                                {"round_trip_us", flotilla::histogram_json(round_trip)}};
  add_stalls(doc, slow_us, send_stalls, round_trip_stalls);
  file << doc.dump() << '\n';
  if (!file) {
    std::fprintf(stderr, "flotilla-dds-pingpong: cannot write %s\n", out.c_str());
    return 1;
  }
  std::fprintf(stderr, "flotilla-dds-pingpong: %llu of %llu answered; round trip p50 %.1f us, p99 %.1f us\n",
               static_cast<unsigned long long>(round_trip.count()), static_cast<unsigned long long>(measured),
               round_trip.percentile_us(0.5), round_trip.percentile_us(0.99));
  return round_trip.count() > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (arg != "--role" && arg != "--domain" && arg != "--transport" && arg != "--rate-hz" && arg != "--duration" &&
        arg != "--warmup" && arg != "--out" && arg != "--fifo-priority" && arg != "--security-dir" &&
        arg != "--slow-us")
      return usage_error("unknown option " + arg);
    if (k + 1 >= argc) return usage_error(arg + " needs a value");
    args[arg] = argv[++k];
  }
  const std::string role = args["--role"];
  if (role != "ping" && role != "pong") return usage_error("--role must be ping or pong");
  double domain = 0, rate_hz = 100, duration_s = 0, warmup_s = 1;
  if (!parse_number(args["--domain"], 0, flotilla::kMaxDomainId, domain) || domain != std::floor(domain))
    return usage_error("--domain must be a whole number in 0..231");
  flotilla::dds::TransportMode transport;
  if (!flotilla::dds::parse_transport_mode(args["--transport"], transport))
    return usage_error("--transport must be shm, udp or both");
  if (args.count("--rate-hz") && !parse_number(args["--rate-hz"], 1, 10000, rate_hz))
    return usage_error("--rate-hz must be in [1, 10000]");
  if (args.count("--duration") && !parse_number(args["--duration"], 0, 86400, duration_s))
    return usage_error("--duration must be in [0, 86400] s");
  if (args.count("--warmup") && !parse_number(args["--warmup"], 0, 3600, warmup_s))
    return usage_error("--warmup must be in [0, 3600] s");
  double slow_us = 2000;
  if (args.count("--slow-us") && !parse_number(args["--slow-us"], 1, 1e7, slow_us))
    return usage_error("--slow-us must be in [1, 1e7] us");
  double fifo_priority = 0;
  if (args.count("--fifo-priority") && (!parse_number(args["--fifo-priority"], 0, 99, fifo_priority) ||
                                        fifo_priority != std::floor(fifo_priority)))
    return usage_error("--fifo-priority must be a whole number in 0..99");
  if (role == "ping" && (duration_s <= 0 || !args.count("--out")))
    return usage_error("ping needs --duration S > 0 and --out FILE");

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (fifo_priority > 0) {  // before the participant: its threads inherit this thread's scheduling
    flotilla::rt::RealtimeGrant grant;
    flotilla::rt::apply_thread_realtime(flotilla::rt::RealtimeRequest{false, static_cast<int>(fifo_priority), -1, 0}, grant);
    for (const auto& warning : grant.warnings) std::fprintf(stderr, "flotilla-dds-pingpong: %s\n", warning.c_str());
  }
  Endpoints endpoints;
  std::string error;
  int rc = 1;
  if (!endpoints.make(role == "ping", static_cast<std::uint32_t>(domain), transport, args["--security-dir"], error)) {
    std::fprintf(stderr, "flotilla-dds-pingpong: %s\n", error.c_str());
  } else {
    rc = role == "ping" ? run_ping(endpoints, rate_hz, duration_s, warmup_s, slow_us, args["--out"],
                                   args["--transport"], static_cast<int>(fifo_priority))
                        : run_pong(endpoints, duration_s);
  }
  if (endpoints.participant != nullptr) flotilla::dds::destroy_participant(endpoints.participant);
  return rc;
}
