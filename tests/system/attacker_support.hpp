// What the modes of flotilla-attacker (attacker_main.cpp) share: the command line, the JSON summary,
// the participant (loopback, common/dds/participant.hpp, id kFirstToolParticipantId + index, with
// or without DDS Security credentials), and a watcher of the fleet's own traffic (the running
// FormationCommand, every vessel's latest NavState and SensorState).
#pragma once

#include <array>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/rtps/common/InstanceHandle.h>

#include "common/dds/participant.hpp"
#include "flotilla.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DataReader;
class DataWriter;
}  // namespace eprosima::fastdds::dds

namespace flotilla::attacker {

extern volatile std::sig_atomic_t g_stop;

enum class FormationForgery { kStop, kContradict };

struct Options {
  std::string mode;
  std::uint32_t domain_id = 0;
  dds::TransportMode transport = dds::TransportMode::kBoth;
  int tool_index = 0;                   // participant id kFirstToolParticipantId + tool_index
  int vessels = 4;                      // the fleet's vessels are 1..vessels
  double seconds = 10.0;                // how long the mode runs (listen, the forgers' attack)
  double wait_s = 60.0;                 // the longest wait for the fleet's mission to be seen running
  double delay_s = 0.0;                 // forgers: attack this long after the mission was seen running
  std::string security_dir;             // DDS Security: the fleet's key folder
  std::string identity;                 // and this participant's identity in it
  int as_vessel = 2;                    // forge-nav, unauthorised: the vessel claimed (or whose credentials)
  int push_vessel = 1;                  // forge-nav: the vessel placed next to
  double distance_m = 1.0;              // forge-nav: how far from it
  int lead_ticks = 3;                   // forge-nav: seq ahead of the real one
  FormationForgery formation = FormationForgery::kStop;
  bool reliable = false;                // state writers reliable (lockstep fleets)
  double rate_hz = 200.0;               // forgers' loop rate
  double control_rate_hz = 100.0;       // the fleet's (stamp = seq / rate)
  std::string kinds;                    // forgeries: comma-separated kinds (empty: all)
};

// 0 on success (or --help, with `help` set), else 2 after the message.
int parse_options(int argc, char** argv, Options& options, bool& help);
const char* usage();

// An ordered JSON object built by hand (numbers, strings, booleans, nested objects).
class Json {
 public:
  Json& num(const std::string& key, double value);
  Json& count(const std::string& key, std::uint64_t value);
  Json& integer(const std::string& key, std::int64_t value);
  Json& text(const std::string& key, const std::string& value);
  Json& flag(const std::string& key, bool value);
  Json& object(const std::string& key, const Json& value);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(const std::string& key);
  std::string body_;
};
std::string json_quote(const std::string& text);

// The participant of this tool; nullptr with `error`. `listener` (may be null) is set before the
// participant is enabled, so that no discovery event is missed.
eprosima::fastdds::dds::DomainParticipant* make_attacker_participant(const Options& o, const std::string& name,
                                                                      void* listener, std::string& error);

// The fleet as seen on the wire: FormationCommand (partition gateway), NavState (vessel_*) and
// SensorState of every vessel (plant), each latest value. Samples written by this participant's
// own writers are ignored (add_own).
class FleetWatch {
 public:
  bool start(eprosima::fastdds::dds::DomainParticipant* participant, int vessels, std::string& error);
  void add_own(eprosima::fastdds::dds::DataWriter* writer);
  void poll();  // takes everything pending
  // Blocks until a running FormationCommand was read, at most wait_s; false on timeout or signal.
  bool wait_for_running_mission(double wait_s);

  bool have_formation = false;
  msg::FormationCommand formation;
  std::array<bool, 17> have_nav{};
  std::array<msg::NavState, 17> nav{};         // by vessel id
  std::array<bool, 17> have_sensor{};
  std::array<msg::SensorState, 17> sensor{};   // by vessel id
  std::uint64_t nav_samples = 0, sensor_samples = 0, formation_samples = 0;

 private:
  bool ours(const eprosima::fastrtps::rtps::InstanceHandle_t& publication_handle) const;
  eprosima::fastdds::dds::DataReader* formation_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* nav_reader_ = nullptr;
  std::vector<eprosima::fastdds::dds::DataReader*> sensor_readers_;
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> own_writers_;
  int vessels_ = 0;
};

// Sleeps until `deadline_ns` on CLOCK_MONOTONIC or a signal.
void sleep_until(std::int64_t deadline_ns);
double seconds_since(std::int64_t start_ns);

int run_listen(const Options& o);
int run_unauthorised(const Options& o);
int run_forge_formation(const Options& o);
int run_forge_nav(const Options& o);
int run_forgeries(const Options& o);

}  // namespace flotilla::attacker
