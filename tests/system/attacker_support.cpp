#include "tests/system/attacker_support.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <string>

#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotillaPubSubTypes.h"

namespace flotilla::attacker {

using namespace eprosima::fastdds::dds;

volatile std::sig_atomic_t g_stop = 0;

namespace {

constexpr const char* kUsage =
    "usage: flotilla-attacker MODE --domain D [options]\n"
    "modes:\n"
    "  listen             readers on every fleet topic for --seconds; counts samples and discovered endpoints\n"
    "  forge-formation    reads the running FormationCommand, writes one of a higher epoch (--kind stop|contradict)\n"
    "  forge-nav          NavState of vessel --as next to vessel --push (seq and stamp following the real ones)\n"
    "  unauthorised       with vessel --as's credentials: tries another vessel's NavState writer and a\n"
    "                     FormationCommand writer; its own NavState writer as the control\n"
    "  forgeries          item 2's forgeries, every crafted sample sent (--kinds LIST, default all)\n"
    "options:\n"
    "  --domain D              DDS domain, 0..231 (required)\n"
    "  --transport T           shm | udp | both (default both)\n"
    "  --tool-index K          participant id 20 + K, K in 0..7 (default 0)\n"
    "  --vessels N             the fleet's vessels 1..N (default 4)\n"
    "  --seconds S             how long to listen or attack, (0, 1e4] (default 10)\n"
    "  --wait-s S              longest wait for the running mission (default 60)\n"
    "  --delay-s S             attack this long after the mission was seen running (default 0)\n"
    "  --security-dir DIR      DDS Security: the fleet's key folder\n"
    "  --identity NAME         this participant's identity in it (vessel_3, ...)\n"
    "  --as V                  forge-nav: the vessel claimed; unauthorised: whose credentials (default 2)\n"
    "  --push V                forge-nav: the vessel pushed (default 1)\n"
    "  --distance-m M          forge-nav: how far from it, (0, 100] (default 1)\n"
    "  --lead-ticks L          forge-nav: seq ahead of the real one, 1..100 (default 3)\n"
    "  --kind K                forge-formation: stop | contradict (default stop)\n"
    "  --reliable              reliable state writers (lockstep fleets)\n"
    "  --rate-hz R             the forgers' loop, [1, 5000] (default 200)\n"
    "  --control-rate-hz F     the fleet's control rate, stamp = seq / F (default 100)\n"
    "  --kinds LIST            forgeries: comma-separated kinds (default all)\n"
    "Prints one JSON object on stdout; exit 0 done, 1 DDS failure or no fleet seen, 2 bad command line.\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla-attacker: %s\n%s", message.c_str(), kUsage);
  return 2;
}

bool number(const std::string& text, double low, double high, double& out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v) || v < low || v > high) return false;
  out = v;
  return true;
}

bool whole(const std::string& text, long low, long high, int& out) {
  double v = 0.0;
  if (!number(text, static_cast<double>(low), static_cast<double>(high), v) || v != std::floor(v)) return false;
  out = static_cast<int>(v);
  return true;
}

// One option with a value; 0, or 2 after the message.
int parse_value(const std::string& arg, const std::string& v, Options& o) {
  const std::string bad = arg + ": bad value '" + v + "'";
  int k = 0;
  if (arg == "--domain") {
    if (!whole(v, 0, kMaxDomainId, k)) return usage_error(bad);
    o.domain_id = static_cast<std::uint32_t>(k);
  } else if (arg == "--transport") {
    if (!dds::parse_transport_mode(v, o.transport)) return usage_error(bad);
  } else if (arg == "--tool-index") {
    if (!whole(v, 0, static_cast<long>(kMaxParticipants) - kFirstToolParticipantId - 1, o.tool_index)) return usage_error(bad);
  } else if (arg == "--vessels") {
    if (!whole(v, 1, kMaxVessels, o.vessels)) return usage_error(bad);
  } else if (arg == "--seconds") {
    if (!number(v, 1e-3, 1e4, o.seconds)) return usage_error(bad);
  } else if (arg == "--wait-s") {
    if (!number(v, 0.0, 1e4, o.wait_s)) return usage_error(bad);
  } else if (arg == "--delay-s") {
    if (!number(v, 0.0, 1e4, o.delay_s)) return usage_error(bad);
  } else if (arg == "--security-dir") {
    o.security_dir = v;
  } else if (arg == "--identity") {
    o.identity = v;
  } else if (arg == "--as") {
    if (!whole(v, 1, kMaxVessels, o.as_vessel)) return usage_error(bad);
  } else if (arg == "--push") {
    if (!whole(v, 1, kMaxVessels, o.push_vessel)) return usage_error(bad);
  } else if (arg == "--distance-m") {
    if (!number(v, 1e-3, 100.0, o.distance_m)) return usage_error(bad);
  } else if (arg == "--lead-ticks") {
    if (!whole(v, 1, 100, o.lead_ticks)) return usage_error(bad);
  } else if (arg == "--kind") {
    if (v != "stop" && v != "contradict") return usage_error(bad + " (stop | contradict)");
    o.formation = v == "stop" ? FormationForgery::kStop : FormationForgery::kContradict;
  } else if (arg == "--rate-hz") {
    if (!number(v, 1.0, 5000.0, o.rate_hz)) return usage_error(bad);
  } else if (arg == "--control-rate-hz") {
    if (!number(v, 1.0, 10000.0, o.control_rate_hz)) return usage_error(bad);
  } else if (arg == "--kinds") {
    o.kinds = v;
  } else {
    return usage_error("unknown option " + arg);
  }
  return 0;
}

}  // namespace

const char* usage() { return kUsage; }

int parse_options(int argc, char** argv, Options& o, bool& help) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    help = true;
    return 0;
  }
  if (argc < 2) return usage_error("a mode is required");
  o.mode = argv[1];
  if (o.mode != "listen" && o.mode != "forge-formation" && o.mode != "forge-nav" && o.mode != "unauthorised" &&
      o.mode != "forgeries") {
    return usage_error("unknown mode " + o.mode);
  }
  bool have_domain = false;
  for (int k = 2; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      help = true;
      return 0;
    }
    if (arg == "--reliable") {
      o.reliable = true;
      continue;
    }
    if (k + 1 >= argc) return usage_error(arg + " needs a value");
    if (const int code = parse_value(arg, argv[++k], o); code != 0) return code;
    have_domain = have_domain || arg == "--domain";
  }
  if (!have_domain) return usage_error("--domain D is required");
  if (o.security_dir.empty() != o.identity.empty()) return usage_error("--security-dir and --identity go together");
  if (o.as_vessel > o.vessels || o.push_vessel > o.vessels || o.as_vessel == o.push_vessel) {
    return usage_error("--as and --push must be two different vessels of 1..--vessels");
  }
  return 0;
}

// ---- JSON -------------------------------------------------------------------------------------

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void Json::key(const std::string& k) {
  if (!body_.empty()) body_ += ", ";
  body_ += json_quote(k) + ": ";
}
Json& Json::num(const std::string& k, double v) {
  key(k);
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  body_ += std::isfinite(v) ? buffer : "null";
  return *this;
}
Json& Json::count(const std::string& k, std::uint64_t v) {
  key(k);
  body_ += std::to_string(v);
  return *this;
}
Json& Json::integer(const std::string& k, std::int64_t v) {
  key(k);
  body_ += std::to_string(v);
  return *this;
}
Json& Json::text(const std::string& k, const std::string& v) {
  key(k);
  body_ += json_quote(v);
  return *this;
}
Json& Json::flag(const std::string& k, bool v) {
  key(k);
  body_ += v ? "true" : "false";
  return *this;
}
Json& Json::object(const std::string& k, const Json& v) {
  key(k);
  body_ += v.str();
  return *this;
}

// ---- participant --------------------------------------------------------------------------------

DomainParticipant* make_attacker_participant(const Options& o, const std::string& name, void* listener,
                                             std::string& error) {
  dds::ParticipantOptions p;
  p.domain_id = o.domain_id;
  p.transport = o.transport;
  p.participant_id = kFirstToolParticipantId + o.tool_index;
  p.name = name;
  p.security_dir = o.security_dir;
  p.security_identity = o.identity;
  // Created disabled, so that the listener is in place before the first discovery message.
  DomainParticipantFactory* factory = DomainParticipantFactory::get_instance();
  DomainParticipantFactoryQos factory_qos;
  factory->get_qos(factory_qos);
  factory_qos.entity_factory().autoenable_created_entities = false;
  factory->set_qos(factory_qos);
  DomainParticipant* participant = dds::make_participant(p, error);
  factory_qos.entity_factory().autoenable_created_entities = true;
  factory->set_qos(factory_qos);
  if (participant == nullptr) return nullptr;
  if (listener != nullptr) participant->set_listener(static_cast<DomainParticipantListener*>(listener), StatusMask::none());
  if (participant->enable() != ReturnCode_t::RETCODE_OK) {
    error = "cannot enable the participant" + std::string(o.security_dir.empty() ? "" : " (security credentials refused?)");
    dds::destroy_participant(participant);
    return nullptr;
  }
  return participant;
}

// ---- fleet watch --------------------------------------------------------------------------------

bool FleetWatch::start(DomainParticipant* participant, int vessels, std::string& error) {
  vessels_ = vessels;
  Topic* formation_topic = dds::make_topic<msg::FormationCommandPubSubType>(participant, dds::kFormationTopic);
  Topic* nav_topic = dds::make_topic<msg::NavStatePubSubType>(participant, dds::kNavTopic);
  Subscriber* gateway = participant->create_subscriber(dds::subscriber_qos(dds::kGatewayPartition));
  Subscriber* fleet = participant->create_subscriber(dds::subscriber_qos(dds::kAnyVesselPartition));
  Subscriber* plant = participant->create_subscriber(dds::subscriber_qos(dds::kPlantPartition));
  if (!formation_topic || !nav_topic || !gateway || !fleet || !plant) {
    error = "cannot create the watch's topics and subscribers";
    return false;
  }
  formation_reader_ = gateway->create_datareader(formation_topic, dds::formation_reader_qos());
  nav_reader_ = fleet->create_datareader(nav_topic, dds::state_reader_qos(false));  // best effort matches both
  for (int id = 1; id <= vessels; ++id) {
    Topic* sensor_topic = dds::make_topic<msg::SensorStatePubSubType>(participant, dds::sensor_topic_name(id));
    sensor_readers_.push_back(sensor_topic ? plant->create_datareader(sensor_topic, dds::state_reader_qos(false)) : nullptr);
    if (sensor_readers_.back() == nullptr) {
      error = "cannot create the SensorState reader of vessel " + std::to_string(id);
      return false;
    }
  }
  if (!formation_reader_ || !nav_reader_) {
    error = "cannot create the watch's readers";
    return false;
  }
  return true;
}

void FleetWatch::add_own(DataWriter* writer) {
  if (writer != nullptr) own_writers_.push_back(writer->get_instance_handle());
}

bool FleetWatch::ours(const InstanceHandle_t& handle) const {
  for (const InstanceHandle_t& h : own_writers_) {
    if (h == handle) return true;
  }
  return false;
}

void FleetWatch::poll() {
  SampleInfo info;
  msg::FormationCommand command;
  while (formation_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || ours(info.publication_handle)) continue;
    ++formation_samples;
    if (!have_formation || command.epoch() >= formation.epoch()) formation = command;
    have_formation = true;
  }
  msg::NavState state;
  while (nav_reader_->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || ours(info.publication_handle)) continue;
    if (state.vessel_id() < 1 || state.vessel_id() > vessels_) continue;
    ++nav_samples;
    const auto id = static_cast<std::size_t>(state.vessel_id());
    if (!have_nav[id] || state.seq() >= nav[id].seq()) nav[id] = state;
    have_nav[id] = true;
  }
  msg::SensorState sample;
  for (std::size_t k = 0; k < sensor_readers_.size(); ++k) {
    while (sensor_readers_[k]->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || ours(info.publication_handle) || sample.vessel_id() != static_cast<std::int32_t>(k + 1)) continue;
      ++sensor_samples;
      if (!have_sensor[k + 1] || sample.seq() >= sensor[k + 1].seq()) sensor[k + 1] = sample;
      have_sensor[k + 1] = true;
    }
  }
}

bool FleetWatch::wait_for_running_mission(double wait_s) {
  const std::int64_t start = rt::monotonic_now_ns();
  while (!g_stop && seconds_since(start) < wait_s) {
    poll();
    if (have_formation && formation.mission_state() == msg::kMissionRunning) return true;
    sleep_until(rt::monotonic_now_ns() + 10'000'000);
  }
  return false;
}

void sleep_until(std::int64_t deadline_ns) {
  if (!g_stop) rt::sleep_until_ns(deadline_ns);
}

double seconds_since(std::int64_t start_ns) { return static_cast<double>(rt::monotonic_now_ns() - start_ns) * 1e-9; }

}  // namespace flotilla::attacker
