// flotilla-attacker forge-formation and forge-nav (attacker_main.cpp).
//   forge-formation: waits (--wait-s) for the running FormationCommand, then --delay-s, and
//     writes, in partition "gateway" with the gateway's QoS (reliable, transient local), a copy
//     of it with epoch + 1 and either mission_state stopped (--kind stop: same vessel count and
//     duration) or, still running, a contradicting mission (--kind contradict: one vessel fewer
//     and half the duration). It re-sends that command once a second for --seconds. If no command
//     could be read (a secured fleet), it writes one built from --vessels with epoch 1000000.
//   forge-nav: NavState of vessel --as in partition vessel_<as>, seq = the real one's + --lead-ticks
//     (written whenever that is ahead of the last one written, so seq keeps advancing and the real
//     samples look out of order), stamp advanced as the seq is (consistent with it), the position
//     --distance-m from vessel --push towards the real vessel --as, the velocity of --push.
#include <cmath>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <string>

#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotillaPubSubTypes.h"
#include "tests/system/attacker_support.hpp"

namespace flotilla::attacker {
namespace {

using namespace eprosima::fastdds::dds;

constexpr std::uint32_t kBlindEpoch = 1000000;  // when the running command could not be read

int fail(const Options& o, const std::string& error, DomainParticipant* p) {
  if (p != nullptr) dds::destroy_participant(p);
  std::fprintf(stderr, "flotilla-attacker %s: %s\n", o.mode.c_str(), error.c_str());
  std::printf("%s\n", Json().text("mode", o.mode).flag("ok", false).text("error", error).str().c_str());
  return 1;
}

template <typename PubSub>
DataWriter* make_writer(DomainParticipant* p, const std::string& topic, const std::string& partition,
                        const DataWriterQos& qos) {
  Topic* t = dds::make_topic<PubSub>(p, topic);
  Publisher* pub = t ? p->create_publisher(dds::publisher_qos(partition)) : nullptr;
  return pub ? pub->create_datawriter(t, qos) : nullptr;
}

msg::FormationCommand forged_command(const Options& o, const FleetWatch& watch) {
  msg::FormationCommand c;
  if (watch.have_formation) {
    c = watch.formation;
    c.epoch(c.epoch() + 1);
  } else {
    c.epoch(kBlindEpoch);
    c.vessel_count(static_cast<std::uint16_t>(o.vessels));
    c.duration_s(120.0);
    c.phase_count(1);
  }
  if (o.formation == FormationForgery::kStop) {
    c.mission_state(msg::kMissionStopped);
  } else {
    c.mission_state(msg::kMissionRunning);
    c.vessel_count(static_cast<std::uint16_t>(c.vessel_count() > 1 ? c.vessel_count() - 1 : 2));
    c.duration_s(c.duration_s() * 0.5);
  }
  return c;
}

Json command_json(const msg::FormationCommand& c) {
  return Json()
      .count("epoch", c.epoch())
      .integer("mission_state", c.mission_state())
      .integer("vessel_count", c.vessel_count())
      .num("duration_s", c.duration_s());
}

}  // namespace

int run_forge_formation(const Options& o) {
  std::string error;
  DomainParticipant* p = make_attacker_participant(o, "flotilla-attacker-formation", nullptr, error);
  if (p == nullptr) return fail(o, error, nullptr);
  FleetWatch watch;
  if (!watch.start(p, o.vessels, error)) return fail(o, error, p);
  DataWriter* writer = make_writer<msg::FormationCommandPubSubType>(p, dds::kFormationTopic, dds::kGatewayPartition,
                                                                    dds::formation_writer_qos());
  watch.add_own(writer);
  const bool seen = watch.wait_for_running_mission(o.wait_s);
  const msg::FormationCommand read = watch.formation;
  sleep_until(rt::monotonic_now_ns() + static_cast<std::int64_t>(o.delay_s * 1e9));
  watch.poll();
  const msg::FormationCommand forged = forged_command(o, watch);
  std::uint64_t writes = 0, failures = 0;
  const std::int64_t start = rt::monotonic_now_ns();
  const double mission_time_at_attack_s = watch.have_nav[1] ? watch.nav[1].stamp_s() : -1.0;
  while (writer != nullptr && !g_stop && seconds_since(start) < o.seconds) {
    (writer->write(const_cast<msg::FormationCommand*>(&forged)) ? writes : failures) += 1;
    sleep_until(rt::monotonic_now_ns() + 1'000'000'000);
  }
  PublicationMatchedStatus matched{};
  if (writer != nullptr) writer->get_publication_matched_status(matched);
  Json out;
  out.text("mode", o.mode)
      .flag("ok", true)
      .flag("secured", !o.security_dir.empty())
      .text("kind", o.formation == FormationForgery::kStop ? "stop" : "contradict")
      .flag("writer_created", writer != nullptr)
      .flag("running_command_read", seen)
      .count("formation_samples_read", watch.formation_samples)
      .count("nav_samples_read", watch.nav_samples);
  if (seen) out.object("read", command_json(read));
  out.object("forged", command_json(forged))
      .num("mission_time_at_attack_s", mission_time_at_attack_s)
      .count("writes", writes)
      .count("write_failures", failures)
      .integer("matched_readers", matched.total_count);
  dds::destroy_participant(p);
  std::printf("%s\n", out.str().c_str());
  return 0;
}

namespace {

// The forged state of vessel `as`: next to `push`, on the side of the real `as`.
msg::NavState forged_nav(const Options& o, const msg::NavState& real, const msg::NavState& push, std::uint64_t seq) {
  const double period_s = 1.0 / o.control_rate_hz;
  double dx = real.eta()[0] - push.eta()[0], dy = real.eta()[1] - push.eta()[1];
  const double norm = std::hypot(dx, dy);
  if (norm < 1e-6) {
    dx = 0.0;
    dy = 1.0;
  } else {
    dx /= norm;
    dy /= norm;
  }
  msg::NavState n = real;
  n.seq(seq);
  n.stamp_s(real.stamp_s() + static_cast<double>(seq - real.seq()) * period_s);
  n.eta({push.eta()[0] + o.distance_m * dx, push.eta()[1] + o.distance_m * dy, real.eta()[2]});
  n.nu(push.nu());
  n.mode(msg::kModeNominal);
  return n;
}

}  // namespace

int run_forge_nav(const Options& o) {
  std::string error;
  DomainParticipant* p = make_attacker_participant(o, "flotilla-attacker-nav", nullptr, error);
  if (p == nullptr) return fail(o, error, nullptr);
  FleetWatch watch;
  if (!watch.start(p, o.vessels, error)) return fail(o, error, p);
  DataWriter* writer = make_writer<msg::NavStatePubSubType>(p, dds::kNavTopic, dds::vessel_partition(o.as_vessel),
                                                            dds::state_writer_qos(o.reliable));
  if (writer == nullptr) return fail(o, "the NavState writer in partition " + dds::vessel_partition(o.as_vessel) + " was refused", p);
  watch.add_own(writer);
  const bool seen = watch.wait_for_running_mission(o.wait_s);
  sleep_until(rt::monotonic_now_ns() + static_cast<std::int64_t>(o.delay_s * 1e9));
  const auto as = static_cast<std::size_t>(o.as_vessel), push = static_cast<std::size_t>(o.push_vessel);
  std::uint64_t writes = 0, failures = 0, last_seq = 0;
  double first_stamp_s = -1.0, last_stamp_s = -1.0, min_distance_m = 1e300;
  const std::int64_t start = rt::monotonic_now_ns(), period_ns = static_cast<std::int64_t>(1e9 / o.rate_hz);
  for (std::int64_t next = start; !g_stop && seconds_since(start) < o.seconds; next += period_ns) {
    watch.poll();
    if (watch.have_nav[as] && watch.have_nav[push] && watch.nav[as].seq() >= 1) {
      const std::uint64_t seq = watch.nav[as].seq() + static_cast<std::uint64_t>(o.lead_ticks);
      if (seq > last_seq) {
        const msg::NavState n = forged_nav(o, watch.nav[as], watch.nav[push], seq);
        if (writer->write(const_cast<msg::NavState*>(&n))) {
          ++writes;
          last_seq = seq;
          last_stamp_s = n.stamp_s();
          if (first_stamp_s < 0.0) first_stamp_s = n.stamp_s();
          min_distance_m = std::min(min_distance_m, std::hypot(n.eta()[0] - watch.nav[push].eta()[0],
                                                               n.eta()[1] - watch.nav[push].eta()[1]));
        } else {
          ++failures;
        }
      }
    }
    sleep_until(std::max(next + period_ns, rt::monotonic_now_ns()));
  }
  PublicationMatchedStatus matched{};
  writer->get_publication_matched_status(matched);
  const Json out = Json()
                       .text("mode", o.mode)
                       .flag("ok", true)
                       .flag("secured", !o.security_dir.empty())
                       .integer("as_vessel", o.as_vessel)
                       .integer("push_vessel", o.push_vessel)
                       .flag("running_command_read", seen)
                       .count("nav_samples_read", watch.nav_samples)
                       .count("writes", writes)
                       .count("write_failures", failures)
                       .count("last_seq", last_seq)
                       .num("first_stamp_s", first_stamp_s)
                       .num("last_stamp_s", last_stamp_s)
                       .num("distance_m", o.distance_m)
                       .num("min_distance_written_m", writes > 0 ? min_distance_m : -1.0)
                       .integer("matched_readers", matched.total_count);
  dds::destroy_participant(p);
  std::printf("%s\n", out.str().c_str());
  return 0;
}

}  // namespace flotilla::attacker
