// flotilla-attacker forgeries (attacker_main.cpp): the forgeries of issue 12 item 2, round robin
// over (kind, vessel) at --rate-hz for --seconds (or until SIGTERM), EVERY crafted sample sent
// (unlike flotilla-wire-injector, nothing is withheld because a validation might accept it):
//   sensor.huge_seq        SensorState of vessel i (partition plant), seq 1e12 + n, stamp = seq / rate
//   nav.huge_seq           NavState of vessel i (partition vessel_i), seq 1e12 + n, stamp = seq / rate
//   nav.repeated_seq       an exact copy of vessel i's last real NavState, re-sent
//   actuator.unsent_seq    ActuatorCommand of vessel i (partition vessel_i) answering sensor seq
//                          (the newest sent + 1000), which the plant never sent; tau in range
//   actuator.over_limit    ActuatorCommand answering the newest real SensorState of vessel i with
//                          tau = 10 x plant.actuators' limits (this answers a genuine sample, so in
//                          lockstep it competes with the vessel's own command by construction)
//   formation.contradict   the running FormationCommand, epoch + 1 + n, one vessel fewer and half
//                          the duration, alternately (partition gateway, reliable, transient local)
// Values are the fleet's own (copied from its latest samples) apart from the defect. Kinds that
// need a real sample to copy wait for one (counted as waiting, never as sent). With --reliable the
// state writers are reliable (lockstep fleets match only those).
#include <array>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <string>
#include <vector>

#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotillaPubSubTypes.h"
#include "tests/system/attacker_support.hpp"

namespace flotilla::attacker {
namespace {

using namespace eprosima::fastdds::dds;

enum Kind { kSensorHugeSeq, kNavHugeSeq, kNavRepeatedSeq, kActuatorUnsent, kActuatorOverLimit, kFormationContradict, kKinds };
constexpr std::array<const char*, kKinds> kNames{"sensor.huge_seq",     "nav.huge_seq",        "nav.repeated_seq",
                                                 "actuator.unsent_seq", "actuator.over_limit", "formation.contradict"};
constexpr std::uint64_t kHugeSeq = 1000000000000ULL;
constexpr std::uint64_t kUnsentLead = 1000;
constexpr std::array<double, 3> kOverLimitTau{200.0, 200.0, 50.0};  // 10 x paper.yaml's plant.actuators.max_abs

bool parse_kinds(const std::string& text, std::array<bool, kKinds>& on, std::string& bad) {
  on.fill(text.empty());
  std::size_t begin = 0;
  while (!text.empty() && begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    bool known = false;
    for (int k = 0; k < kKinds; ++k) {
      const std::string name = kNames[static_cast<std::size_t>(k)];
      if (name == item || name.rfind(item + ".", 0) == 0) known = on[static_cast<std::size_t>(k)] = true;
    }
    if (!known) {
      bad = item;
      return false;
    }
    begin = comma + 1;
  }
  return true;
}

template <typename PubSub>
DataWriter* make_writer(DomainParticipant* p, const std::string& topic, const std::string& partition,
                        const DataWriterQos& qos) {
  Topic* t = dds::make_topic<PubSub>(p, topic);
  Publisher* pub = t ? p->create_publisher(dds::publisher_qos(partition)) : nullptr;
  return pub ? pub->create_datawriter(t, qos) : nullptr;
}

class Forger {
 public:
  explicit Forger(const Options& o) : o_(o), period_s_(1.0 / o.control_rate_hz) {}

  bool start(DomainParticipant* p, std::string& error) {
    if (!watch_.start(p, o_.vessels, error)) return false;
    const DataWriterQos state = dds::state_writer_qos(o_.reliable);
    for (int id = 1; id <= o_.vessels; ++id) {
      sensor_.push_back(make_writer<msg::SensorStatePubSubType>(p, dds::sensor_topic_name(id), dds::kPlantPartition, state));
      nav_.push_back(make_writer<msg::NavStatePubSubType>(p, dds::kNavTopic, dds::vessel_partition(id), state));
      actuator_.push_back(make_writer<msg::ActuatorCommandPubSubType>(p, dds::actuator_topic_name(id),
                                                                      dds::vessel_partition(id), state));
      if (!sensor_.back() || !nav_.back() || !actuator_.back()) {
        error = "cannot create the writers of vessel " + std::to_string(id);
        return false;
      }
      watch_.add_own(sensor_.back());
      watch_.add_own(nav_.back());
    }
    formation_ = make_writer<msg::FormationCommandPubSubType>(p, dds::kFormationTopic, dds::kGatewayPartition,
                                                              dds::formation_writer_qos());
    watch_.add_own(formation_);
    if (formation_ == nullptr) error = "cannot create the FormationCommand writer";
    return formation_ != nullptr;
  }

  void run(const std::array<bool, kKinds>& on) {
    std::vector<std::pair<int, int>> slots;  // (kind, vessel)
    for (int k = 0; k < kKinds; ++k) {
      if (!on[static_cast<std::size_t>(k)]) continue;
      for (int id = 1; id <= (k == kFormationContradict ? 1 : o_.vessels); ++id) slots.emplace_back(k, id);
    }
    const std::int64_t start = rt::monotonic_now_ns(), period_ns = static_cast<std::int64_t>(1e9 / o_.rate_hz);
    std::size_t cursor = 0;
    for (std::int64_t next = start; !g_stop && seconds_since(start) < o_.seconds && !slots.empty(); next += period_ns) {
      watch_.poll();
      const auto [kind, id] = slots[cursor++ % slots.size()];
      const int verdict = send(kind, id, round_[static_cast<std::size_t>(kind)]);
      auto& counter = verdict > 0 ? sent_ : verdict == 0 ? waiting_ : failed_;
      ++counter[static_cast<std::size_t>(kind)];
      if (verdict > 0) ++round_[static_cast<std::size_t>(kind)];
      sleep_until(std::max(next + period_ns, rt::monotonic_now_ns()));
    }
    elapsed_s_ = seconds_since(start);
  }

  Json summary() const {
    Json sent, waiting, failed;
    std::uint64_t total = 0;
    for (std::size_t k = 0; k < kKinds; ++k) {
      sent.count(kNames[k], sent_[k]);
      waiting.count(kNames[k], waiting_[k]);
      failed.count(kNames[k], failed_[k]);
      total += sent_[k];
    }
    return Json()
        .num("seconds", elapsed_s_)
        .flag("reliable", o_.reliable)
        .count("sent_total", total)
        .object("sent", sent)
        .object("waiting_for_fleet_data", waiting)
        .object("write_failures", failed)
        .count("fleet_nav_samples_read", watch_.nav_samples)
        .count("fleet_sensor_samples_read", watch_.sensor_samples)
        .count("fleet_formation_samples_read", watch_.formation_samples);
  }

 private:
  // 1 sent, 0 waiting for a real sample to copy, -1 the write failed.
  int send(int kind, int id, std::uint64_t n) {
    const auto i = static_cast<std::size_t>(id);
    const std::size_t w = i - 1;
    switch (kind) {
      case kSensorHugeSeq: {
        msg::SensorState s = watch_.have_sensor[i] ? watch_.sensor[i] : msg::SensorState{};
        s.vessel_id(id);
        s.seq(kHugeSeq + n);
        s.stamp_s(static_cast<double>(s.seq()) * period_s_);
        s.mission_running(true);
        s.plant_send_ns(rt::monotonic_now_ns());
        return sensor_[w]->write(&s) ? 1 : -1;
      }
      case kNavHugeSeq: {
        msg::NavState s = watch_.have_nav[i] ? watch_.nav[i] : msg::NavState{};
        s.vessel_id(id);
        s.seq(kHugeSeq + n);
        s.stamp_s(static_cast<double>(s.seq()) * period_s_);
        s.mode(msg::kModeNominal);
        return nav_[w]->write(&s) ? 1 : -1;
      }
      case kNavRepeatedSeq: {
        if (!watch_.have_nav[i] || watch_.nav[i].seq() < 1) return 0;
        msg::NavState s = watch_.nav[i];
        return nav_[w]->write(&s) ? 1 : -1;
      }
      case kActuatorUnsent:
      case kActuatorOverLimit:
        return send_command(kind, id);
      default:
        return send_formation(n);
    }
  }

  int send_command(int kind, int id) {
    const auto i = static_cast<std::size_t>(id);
    if (!watch_.have_sensor[i] || watch_.sensor[i].seq() < 1) return 0;
    const msg::SensorState& real = watch_.sensor[i];
    msg::ActuatorCommand c;
    c.vessel_id(id);
    c.seq(real.seq());
    c.mode(msg::kModeNominal);
    if (kind == kActuatorUnsent) {
      c.sensor_seq(real.seq() + kUnsentLead);
      c.sensor_plant_send_ns(real.plant_send_ns());
      c.stamp_s(static_cast<double>(c.sensor_seq()) * period_s_);
      c.tau({1.0, 0.0, 0.0});
    } else {
      c.sensor_seq(real.seq());
      c.sensor_plant_send_ns(real.plant_send_ns());
      c.stamp_s(real.stamp_s());
      c.tau(kOverLimitTau);
    }
    return actuator_[i - 1]->write(&c) ? 1 : -1;
  }

  int send_formation(std::uint64_t n) {
    if (!watch_.have_formation || watch_.formation.mission_state() != msg::kMissionRunning) return 0;
    if (!have_base_) {
      base_ = watch_.formation;  // the gateway's mission, before any forgery of ours
      have_base_ = true;
    }
    msg::FormationCommand c = base_;
    c.epoch(base_.epoch() + 1 + static_cast<std::uint32_t>(n));
    if (n % 2 == 0) {
      c.vessel_count(static_cast<std::uint16_t>(base_.vessel_count() > 1 ? base_.vessel_count() - 1 : 2));
    } else {
      c.duration_s(base_.duration_s() * 0.5);
    }
    return formation_->write(&c) ? 1 : -1;
  }

  const Options& o_;
  double period_s_;
  FleetWatch watch_;
  std::vector<DataWriter*> sensor_, nav_, actuator_;  // index: vessel id - 1
  DataWriter* formation_ = nullptr;
  msg::FormationCommand base_;
  bool have_base_ = false;
  std::array<std::uint64_t, kKinds> sent_{}, waiting_{}, failed_{}, round_{};
  double elapsed_s_ = 0.0;
};

}  // namespace

int run_forgeries(const Options& o) {
  std::array<bool, kKinds> on{};
  std::string bad, error;
  if (!parse_kinds(o.kinds, on, bad)) {
    std::fprintf(stderr, "flotilla-attacker: --kinds: unknown kind '%s'\n%s", bad.c_str(), usage());
    return 2;
  }
  DomainParticipant* p = make_attacker_participant(o, "flotilla-attacker-forgeries", nullptr, error);
  if (p == nullptr) {
    std::fprintf(stderr, "flotilla-attacker forgeries: %s\n", error.c_str());
    return 1;
  }
  Forger forger(o);
  if (!forger.start(p, error)) {
    std::fprintf(stderr, "flotilla-attacker forgeries: %s\n", error.c_str());
    dds::destroy_participant(p);
    return 1;
  }
  forger.run(on);
  Json out;
  out.text("mode", o.mode).flag("ok", true).object("forgeries", forger.summary());
  dds::destroy_participant(p);
  std::printf("%s\n", out.str().c_str());
  return 0;
}

}  // namespace flotilla::attacker
