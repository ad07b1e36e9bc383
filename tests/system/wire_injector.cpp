// flotilla-wire-injector: a test tool that puts bad samples on the wire at the vessels.
//   flotilla-wire-injector --domain D --vessels N --duration-s S [--transport shm|udp|both]
//                          [--seed K] [--reliable] [--rate-hz R] [--control-rate-hz F]
//                          [--kinds LIST]
// For S seconds it publishes, round robin at R Hz (default 200), samples that every vessel's
// validation (firmware/comms/sample_validation.hpp) must reject:
//   NavState on flotilla/nav from publishers in partitions vessel_1..vessel_N (each matches the
//     readers of the vessels but the one it names, like a real neighbour): NaN, Inf, unknown
//     ids (0, 99, -3), impossible speed and position, stamps inconsistent with the sequence,
//     negative, or far in the future or past while consistent with it;
//   SensorState on each vessel's sensor topic from a publisher in partition "plant" (pretending
//     to be the plant): another vessel's id, NaN, impossible speed, stamp inconsistent with seq.
// Each claimed vessel id is a plausible one: the writer's own partition's, or another vessel's.
// Before a sample is written it is run through the firmware's own validation from the point of
// view of every vessel 1..N, with the most permissive state that vessel could be in (no accepted
// sequence yet, mission known or not, its mission time as far as this tool has seen it on the
// vessels' own NavState, or up to kOwnTimeSlackS beyond). A sample that any vessel could accept
// is withheld and counted, never sent: e.g. a far-future stamp consistent with its sequence is
// only rejected once a vessel's clock runs, so that kind waits until every vessel's does.
// QoS: state_writer_qos(false) (best effort, for real-time fleets) or, with --reliable,
// state_writer_qos(true) (lockstep fleets: their readers are reliable and match only reliable
// writers). One loopback participant, id kFirstToolParticipantId, made by make_participant.
// Prints how many samples of each kind were sent (and how many round-robin turns of each were
// withheld because some vessel could have accepted that sample then); exit 0 when done (or stopped by SIGINT/
// SIGTERM), 1 on a DDS failure, 2 on a bad command line.
#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/dds/participant.hpp"
#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "firmware/comms/sample_validation.hpp"
#include "firmware/control/formation_schedule.hpp"
#include "flotillaPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;
namespace msg = flotilla::msg;
namespace fdds = flotilla::dds;

constexpr const char* kUsage =
    "usage: flotilla-wire-injector --domain D --vessels N --duration-s S [--transport shm|udp|both]\n"
    "                              [--seed K] [--reliable] [--rate-hz R] [--control-rate-hz F]\n"
    "                              [--kinds LIST]\n"
    "  --domain D            DDS domain, 0..231\n"
    "  --vessels N           the fleet's vessels are 1..N, N in 1..16\n"
    "  --duration-s S        how long to inject, (0, 1e5] s\n"
    "  --transport T         shm | udp | both (default both)\n"
    "  --seed K              seed of the plausible values around each defect (default 1)\n"
    "  --reliable            reliable writers (lockstep fleets); default best effort (real time)\n"
    "  --rate-hz R           samples per second, all kinds together, [1, 5000] (default 200)\n"
    "  --control-rate-hz F   the fleet's control rate (stamp = seq / F), [1, 10000] (default 100)\n"
    "  --kinds LIST          comma-separated kinds (as in the summary) or the prefixes nav, sensor\n"
    "                        (default: every kind)\n";

// How far beyond the mission time seen on a vessel's NavState its own clock may have run when a
// sample arrives (checked for the far-future kinds): a mission shorter than this is assumed.
constexpr double kOwnTimeSlackS = 1.0e5;
constexpr double kFarStampS = 1.0e6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }

enum class Kind : int {
  kNavNaN,
  kNavInf,
  kNavUnknownId,
  kNavImpossibleSpeed,
  kNavImpossiblePosition,
  kNavStampInconsistent,
  kNavStampFutureInconsistent,
  kNavStampFutureConsistent,
  kNavStampNegative,
  kNavStampPastConsistent,
  kSensorWrongId,
  kSensorNaN,
  kSensorImpossibleSpeed,
  kSensorStampInconsistent,
  kCount,
};
constexpr int kKindCount = static_cast<int>(Kind::kCount);

struct KindInfo {
  const char* name;
  bool nav;
  const char* defect;
};
constexpr std::array<KindInfo, kKindCount> kKinds{{
    {"nav.nan", true, "NaN in eta or nu"},
    {"nav.inf", true, "+-Inf in eta or nu"},
    {"nav.unknown_id", true, "vessel id 0, 99 or -3"},
    {"nav.impossible_speed", true, "speed 1e3 m/s"},
    {"nav.impossible_position", true, "position 1e9 m"},
    {"nav.stamp_inconsistent", true, "seq 5, stamp 77.7 s"},
    {"nav.stamp_future_inconsistent", true, "seq 5, stamp 1e6 s"},
    {"nav.stamp_future_consistent", true, "seq 1e8, stamp 1e6 s (once every vessel's clock runs)"},
    {"nav.stamp_negative", true, "seq 5, stamp -1e6 s"},
    {"nav.stamp_past_consistent", true, "seq 1, stamp one period (once every vessel is > 1 s in)"},
    {"sensor.wrong_id", false, "another vessel's id on a vessel's sensor topic"},
    {"sensor.nan", false, "NaN in eta or nu"},
    {"sensor.impossible_speed", false, "speed 1e3 m/s"},
    {"sensor.stamp_inconsistent", false, "seq 5, stamp 77.7 s"},
}};

struct Options {
  std::uint32_t domain_id = 0;
  int vessels = 0;
  double duration_s = 0.0;
  fdds::TransportMode transport = fdds::TransportMode::kBoth;
  std::uint64_t seed = 1;
  bool reliable = false;
  double rate_hz = 200.0;
  double control_rate_hz = 100.0;
  std::array<bool, kKindCount> enabled{};  // by Kind
};

// "nav.nan,sensor" -> the kinds named or prefixed; false on an unknown name.
bool parse_kinds(const std::string& text, std::array<bool, kKindCount>& out, std::string& bad) {
  out.fill(false);
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    bool known = false;
    for (int k = 0; k < kKindCount; ++k) {
      const std::string name = kKinds[static_cast<std::size_t>(k)].name;
      if (name == item || (name.rfind(item + ".", 0) == 0)) {
        out[static_cast<std::size_t>(k)] = true;
        known = true;
      }
    }
    if (!known) {
      bad = item;
      return false;
    }
    begin = comma + 1;
  }
  return true;
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla-wire-injector: %s\n%s", message.c_str(), kUsage);
  return 2;
}

bool parse_unsigned(const std::string& text, std::uint64_t max, std::uint64_t& out) {
  if (text.empty() || text.size() > 19) return false;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
  }
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (value > max) return false;
  out = value;
  return true;
}

bool parse_number(const std::string& text, double low, double high, bool low_open, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == nullptr || *end != '\0' || !std::isfinite(value)) return false;
  if ((low_open ? value <= low : value < low) || value > high) return false;
  out = value;
  return true;
}

// 0 on success, else the exit code (2) after the message.
int parse_options(int argc, char** argv, Options& o, bool& help) {
  o.enabled.fill(true);
  bool have_domain = false, have_vessels = false, have_duration = false;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      help = true;
      return 0;
    }
    if (arg == "--reliable") {
      o.reliable = true;
      continue;
    }
    if (arg != "--domain" && arg != "--vessels" && arg != "--duration-s" && arg != "--transport" && arg != "--seed" &&
        arg != "--rate-hz" && arg != "--control-rate-hz" && arg != "--kinds") {
      return usage_error((!arg.empty() && arg[0] == '-' ? "unknown option " : "unexpected argument ") + arg);
    }
    if (k + 1 >= argc) return usage_error(arg + " needs a value");
    const std::string value = argv[++k];
    std::uint64_t whole = 0;
    if (arg == "--domain") {
      if (!parse_unsigned(value, flotilla::kMaxDomainId, whole)) return usage_error("--domain must be a whole number in [0, 231] (got '" + value + "')");
      o.domain_id = static_cast<std::uint32_t>(whole);
      have_domain = true;
    } else if (arg == "--vessels") {
      if (!parse_unsigned(value, flotilla::kMaxVessels, whole) || whole < 1) {
        return usage_error("--vessels must be a whole number in [1, " + std::to_string(flotilla::kMaxVessels) +
                           "] (got '" + value + "')");
      }
      o.vessels = static_cast<int>(whole);
      have_vessels = true;
    } else if (arg == "--duration-s") {
      if (!parse_number(value, 0.0, 1e5, true, o.duration_s)) return usage_error("--duration-s must be in (0, 1e5] s (got '" + value + "')");
      have_duration = true;
    } else if (arg == "--transport") {
      if (!fdds::parse_transport_mode(value, o.transport)) return usage_error("--transport must be shm, udp or both (got '" + value + "')");
    } else if (arg == "--seed") {
      if (!parse_unsigned(value, std::numeric_limits<std::uint64_t>::max() / 2, o.seed)) {
        return usage_error("--seed must be a whole number (got '" + value + "')");
      }
    } else if (arg == "--kinds") {
      std::string bad;
      if (!parse_kinds(value, o.enabled, bad)) return usage_error("--kinds: unknown kind '" + bad + "'");
    } else if (arg == "--rate-hz") {
      if (!parse_number(value, 1.0, 5000.0, false, o.rate_hz)) return usage_error("--rate-hz must be in [1, 5000] Hz (got '" + value + "')");
    } else {
      if (!parse_number(value, 1.0, 10000.0, false, o.control_rate_hz)) {
        return usage_error("--control-rate-hz must be in [1, 10000] Hz (got '" + value + "')");
      }
    }
  }
  if (!have_domain) return usage_error("--domain D is required");
  if (!have_vessels) return usage_error("--vessels N is required");
  if (!have_duration) return usage_error("--duration-s S is required");
  return 0;
}

// The fields of one bad sample, before it becomes a NavState or a SensorState.
struct BadSample {
  Kind kind = Kind::kNavNaN;
  int target = 1;               // nav: the writer's partition vessel_<target>; sensor: the topic's vessel
  flotilla::StateFields fields;
};

// Builds the samples: plausible values (seeded) with exactly one kind of defect.
class SampleFactory {
 public:
  SampleFactory(const Options& o) : vessels_(o.vessels), period_s_(1.0 / o.control_rate_hz), random_(o.seed) {}

  BadSample make(Kind kind, int target, std::uint64_t round) {
    BadSample b;
    b.kind = kind;
    b.target = target;
    flotilla::StateFields& f = b.fields;
    // Plausible values: positions near the formation, a slow ship, a consistent stamp.
    std::uniform_real_distribution<double> position(-20.0, 20.0), heading(-3.0, 3.0), surge(0.0, 0.5),
        sway(-0.2, 0.2), yaw_rate(-0.2, 0.2);
    std::uniform_int_distribution<std::uint64_t> seq(1, 12000);
    f.eta = {position(random_), position(random_), heading(random_)};
    f.nu = {surge(random_), sway(random_), yaw_rate(random_)};
    f.seq = seq(random_);
    f.stamp_s = static_cast<double>(f.seq) * period_s_;
    // The claimed id: the writer's own partition's, or another vessel's (a wrong partition).
    f.vessel_id = (round % 2 == 0) ? target : other_vessel(target);
    const std::size_t component = static_cast<std::size_t>(round % 3);
    switch (kind) {
      case Kind::kNavNaN:
      case Kind::kSensorNaN:
        ((round / 3) % 2 == 0 ? f.eta : f.nu)[component] = kNaN;
        break;
      case Kind::kNavInf:
        ((round / 3) % 2 == 0 ? f.nu : f.eta)[component] = (round / 6) % 2 == 0 ? kInf : -kInf;
        break;
      case Kind::kNavUnknownId: {
        constexpr std::array<std::int32_t, 3> kUnknown{0, 99, -3};
        f.vessel_id = kUnknown[static_cast<std::size_t>(round % 3)];
        break;
      }
      case Kind::kNavImpossibleSpeed:
      case Kind::kSensorImpossibleSpeed:
        f.nu[round % 2] = 1.0e3;
        break;
      case Kind::kNavImpossiblePosition:
        f.eta[round % 2] = (round / 2) % 2 == 0 ? 1.0e9 : -1.0e9;
        break;
      case Kind::kNavStampInconsistent:
      case Kind::kSensorStampInconsistent:
        f.seq = 5;
        f.stamp_s = 77.7;
        break;
      case Kind::kNavStampFutureInconsistent:
        f.seq = 5;
        f.stamp_s = kFarStampS;
        break;
      case Kind::kNavStampFutureConsistent:
        f.seq = static_cast<std::uint64_t>(std::llround(kFarStampS / period_s_));
        f.stamp_s = static_cast<double>(f.seq) * period_s_;
        break;
      case Kind::kNavStampNegative:
        f.seq = 5;
        f.stamp_s = -kFarStampS;
        break;
      case Kind::kNavStampPastConsistent:
        f.seq = 1;
        f.stamp_s = period_s_;
        break;
      case Kind::kSensorWrongId:
        f.vessel_id = other_vessel(target);
        break;
      case Kind::kCount:
        break;
    }
    if (kind == Kind::kSensorNaN || kind == Kind::kSensorImpossibleSpeed || kind == Kind::kSensorStampInconsistent) {
      f.vessel_id = target;  // the right id on the right topic: only the values are wrong
    }
    return b;
  }

 private:
  int other_vessel(int id) const { return vessels_ > 1 ? id % vessels_ + 1 : id + 1; }

  int vessels_;
  double period_s_;
  std::mt19937_64 random_;
};

// What this tool knows of each vessel: a lower bound of its own mission time (the stamp of its
// latest NavState of a running mission), or < 0 if none seen.
struct FleetKnowledge {
  std::array<double, flotilla::kMaxVessels + 1> own_time_lower_s{};
  FleetKnowledge() { own_time_lower_s.fill(-1.0); }
};

// True if no vessel 1..N, in any state it could be in, accepts the sample.
bool every_vessel_rejects(const BadSample& b, int vessels, const FleetKnowledge& fleet,
                          const flotilla::ValidationLimits& limits) {
  using flotilla::RejectReason;
  if (!kKinds[static_cast<std::size_t>(b.kind)].nav) {
    // Only vessel `target` reads this topic. Most permissive: no sequence accepted yet.
    for (const bool running : {false, true}) {
      if (flotilla::validate_sensor_state(b.fields, b.target, running, 0, limits) == RejectReason::kAccepted) return false;
    }
    return true;
  }
  for (int v = 1; v <= vessels; ++v) {
    const double lower = fleet.own_time_lower_s[static_cast<std::size_t>(v)];
    // Its clock unknown (it may not have a sensor sample yet), or somewhere at or after `lower`.
    const std::array<double, 2> own_times{lower >= 0.0 ? lower : -1.0, lower >= 0.0 ? lower + kOwnTimeSlackS : -1.0};
    for (const int count : {0, vessels}) {
      for (const double own : own_times) {
        if (flotilla::validate_nav_state(b.fields, v, count, own, 0, limits) == RejectReason::kAccepted) return false;
      }
    }
  }
  return true;
}

class Injector {
 public:
  explicit Injector(const Options& o) : options_(o), factory_(o) {
    limits_.control_period_s = 1.0 / o.control_rate_hz;
  }
  ~Injector() { stop(); }
  Injector(const Injector&) = delete;
  Injector& operator=(const Injector&) = delete;

  bool start(std::string& error) {
    fdds::ParticipantOptions p;
    p.domain_id = options_.domain_id;
    p.transport = options_.transport;
    p.participant_id = fdds::kFirstToolParticipantId;
    p.name = "flotilla-wire-injector";
    participant_ = fdds::make_participant(p, error);
    if (participant_ == nullptr) return false;
    const DataWriterQos writer_qos = fdds::state_writer_qos(options_.reliable);
    Topic* nav = fdds::make_topic<msg::NavStatePubSubType>(participant_, fdds::kNavTopic);
    if (nav == nullptr) return fail(error, "cannot create the topic " + std::string(fdds::kNavTopic));
    Publisher* plant = participant_->create_publisher(fdds::publisher_qos(fdds::kPlantPartition));
    if (plant == nullptr) return fail(error, "cannot create the publisher in partition plant");
    for (int id = 1; id <= options_.vessels; ++id) {
      Publisher* vessel = participant_->create_publisher(fdds::publisher_qos(fdds::vessel_partition(id)));
      Topic* sensor = fdds::make_topic<msg::SensorStatePubSubType>(participant_, fdds::sensor_topic_name(id));
      if (vessel == nullptr || sensor == nullptr) return fail(error, "cannot create the endpoints of vessel " + std::to_string(id));
      nav_writers_.push_back(vessel->create_datawriter(nav, writer_qos));
      sensor_writers_.push_back(plant->create_datawriter(sensor, writer_qos));
      if (nav_writers_.back() == nullptr || sensor_writers_.back() == nullptr) {
        return fail(error, "cannot create the writers of vessel " + std::to_string(id));
      }
      own_writers_.push_back(nav_writers_.back()->get_instance_handle());
    }
    // The vessels' own NavState, to learn how far their clocks are (best effort matches both).
    Subscriber* vessels = participant_->create_subscriber(fdds::subscriber_qos(fdds::kAnyVesselPartition));
    if (vessels == nullptr) return fail(error, "cannot create the subscriber in partition vessel_*");
    nav_reader_ = vessels->create_datareader(nav, fdds::state_reader_qos(false));
    if (nav_reader_ == nullptr) return fail(error, "cannot create the NavState reader");
    return true;
  }

  void run() {
    const std::int64_t period_ns = std::llround(1e9 / options_.rate_hz);
    const std::int64_t start_ns = flotilla::rt::monotonic_now_ns();
    const std::int64_t end_ns = start_ns + std::llround(options_.duration_s * 1e9);
    std::int64_t next_ns = start_ns;
    const std::uint64_t slots = static_cast<std::uint64_t>(kKindCount) * static_cast<std::uint64_t>(options_.vessels);
    while (!g_stop) {
      const std::int64_t now_ns = flotilla::rt::monotonic_now_ns();
      if (now_ns >= end_ns) break;
      learn_fleet_clocks();
      // The next (kind, vessel) pair of the round robin whose sample every vessel rejects; pairs
      // whose sample a vessel could accept now are withheld and skipped.
      for (std::uint64_t attempt = 0; attempt < slots; ++attempt) {
        const std::uint64_t n = cursor_++;
        const Kind kind = static_cast<Kind>(n % static_cast<std::uint64_t>(kKindCount));
        if (!options_.enabled[static_cast<std::size_t>(kind)]) continue;
        const int target = static_cast<int>((n / static_cast<std::uint64_t>(kKindCount)) % static_cast<std::uint64_t>(options_.vessels)) + 1;
        const std::uint64_t round = n / slots;
        const BadSample sample = factory_.make(kind, target, round);
        if (!every_vessel_rejects(sample, options_.vessels, fleet_, limits_)) {
          ++withheld_[static_cast<std::size_t>(kind)];
          continue;
        }
        if (write(sample)) {
          ++sent_[static_cast<std::size_t>(kind)];
        } else {
          ++write_failures_;
        }
        break;
      }
      next_ns += period_ns;
      if (next_ns < now_ns) next_ns = now_ns;  // late: never burst to catch up
      flotilla::rt::sleep_until_ns(std::min(next_ns, end_ns));
    }
    elapsed_s_ = static_cast<double>(flotilla::rt::monotonic_now_ns() - start_ns) * 1e-9;
  }

  void print_summary() const {
    std::uint64_t total = 0;
    for (const std::uint64_t s : sent_) total += s;
    std::printf("flotilla-wire-injector: domain %u, %d vessels, %s, %.1f s%s: %llu bad samples sent, %llu write failures\n",
                options_.domain_id, options_.vessels, options_.reliable ? "reliable" : "best effort", elapsed_s_,
                g_stop ? " (stopped by a signal)" : "", static_cast<unsigned long long>(total),
                static_cast<unsigned long long>(write_failures_));
    std::printf("  %-32s %8s %8s  %s\n", "kind", "sent", "withheld", "defect");
    for (int k = 0; k < kKindCount; ++k) {
      const KindInfo& info = kKinds[static_cast<std::size_t>(k)];
      std::printf("  %-32s %8llu %8llu  %s\n", info.name, static_cast<unsigned long long>(sent_[static_cast<std::size_t>(k)]),
                  static_cast<unsigned long long>(withheld_[static_cast<std::size_t>(k)]), info.defect);
    }
    std::printf("  %-32s %8llu\n", "total", static_cast<unsigned long long>(total));
    for (int id = 1; id <= options_.vessels; ++id) {
      PublicationMatchedStatus nav{}, sensor{};
      nav_writers_[static_cast<std::size_t>(id - 1)]->get_publication_matched_status(nav);
      sensor_writers_[static_cast<std::size_t>(id - 1)]->get_publication_matched_status(sensor);
      // The nav writers also match this tool's own NavState reader: not counted.
      std::printf("  vessel %d: clock seen %.2f s; readers matched now: nav (vessel_%d) %d, sensor %d\n", id,
                  fleet_.own_time_lower_s[static_cast<std::size_t>(id)], id, std::max(0, nav.current_count - 1),
                  sensor.current_count);
    }
    std::fflush(stdout);
  }

  void stop() {
    if (participant_ == nullptr) return;
    fdds::destroy_participant(participant_);
    participant_ = nullptr;
  }

 private:
  bool fail(std::string& error, const std::string& message) {
    error = message;
    return false;
  }

  void learn_fleet_clocks() {
    msg::NavState nav;
    SampleInfo info;
    while (nav_reader_->take_next_sample(&nav, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      bool ours = false;
      for (const InstanceHandle_t& h : own_writers_) ours = ours || info.publication_handle == h;
      if (ours) continue;
      flotilla::StateFields f;
      f.vessel_id = nav.vessel_id();
      f.seq = nav.seq();
      f.stamp_s = nav.stamp_s();
      f.eta = nav.eta();
      f.nu = nav.nu();
      // Only a running vessel's state (seq >= 1: it has accepted that sensor sample) says its clock.
      if (f.vessel_id < 1 || f.vessel_id > options_.vessels || f.seq < 1) continue;
      if (flotilla::validate_state_values(f, limits_) != flotilla::RejectReason::kAccepted) continue;
      double& lower = fleet_.own_time_lower_s[static_cast<std::size_t>(f.vessel_id)];
      if (f.stamp_s > lower) lower = f.stamp_s;
    }
  }

  bool write(const BadSample& b) {
    const std::size_t index = static_cast<std::size_t>(b.target - 1);
    const flotilla::StateFields& f = b.fields;
    if (kKinds[static_cast<std::size_t>(b.kind)].nav) {
      msg::NavState nav;
      nav.vessel_id(f.vessel_id);
      nav.seq(f.seq);
      nav.stamp_s(f.stamp_s);
      nav.eta(f.eta);
      nav.nu(f.nu);
      nav.mode(msg::kModeNominal);
      return nav_writers_[index]->write(&nav);
    }
    msg::SensorState sensor;
    sensor.vessel_id(f.vessel_id);
    sensor.seq(f.seq);
    sensor.stamp_s(f.stamp_s);
    sensor.plant_send_ns(flotilla::rt::monotonic_now_ns());
    sensor.mission_running(true);
    sensor.eta(f.eta);
    sensor.nu(f.nu);
    return sensor_writers_[index]->write(&sensor);
  }

  const Options& options_;
  SampleFactory factory_;
  flotilla::ValidationLimits limits_;
  FleetKnowledge fleet_;
  DomainParticipant* participant_ = nullptr;
  std::vector<DataWriter*> nav_writers_;     // index: vessel id - 1 (partition vessel_<id>)
  std::vector<DataWriter*> sensor_writers_;  // index: vessel id - 1 (that vessel's sensor topic)
  std::vector<InstanceHandle_t> own_writers_;
  DataReader* nav_reader_ = nullptr;
  std::uint64_t cursor_ = 0;
  std::array<std::uint64_t, kKindCount> sent_{};
  std::array<std::uint64_t, kKindCount> withheld_{};
  std::uint64_t write_failures_ = 0;
  double elapsed_s_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  Options options;
  bool help = false;
  if (const int code = parse_options(argc, argv, options, help); code != 0) return code;
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  Injector injector(options);
  std::string error;
  if (!injector.start(error)) {
    std::fprintf(stderr, "flotilla-wire-injector: %s\n", error.c_str());
    return 1;
  }
  injector.run();
  injector.print_summary();
  injector.stop();
  return 0;
}
