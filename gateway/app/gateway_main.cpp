// flotilla-gateway: the shore side of a fleet run.
//   flotilla-gateway --scenario FILE [--set KEY=VALUE]... --out DIR --clock realtime|lockstep
//                    [--domain D] [--transport shm|udp|both] [--journal FILE [--rejoin]]
//                    [--status-out PATH] [--mcap FILE] [--nmea] [--view-port PORT [--view-case NAME]]
// Publishes the mission, waits for the fleet, starts and stops it, records the plant's truth and
// the vessels' telemetry, and writes DIR/trajectory.csv, metrics.json, telemetry.csv, modes.csv.
// With --journal it journals what it records; with --rejoin it resumes the mission of that
// journal (a gateway restarted after its own loss). With --status-out it writes its status there
// as JSON lines (gateway/README.md), at each status line and each change of the mission's state.
// With --mcap it records every DDS sample it takes or writes into FILE (MCAP, CDR with the IDL);
// with --nmea it sends NMEA 0183 and AIS sentences to chart plotters (the scenario's shore:);
// with --view-port it serves the live web view on 127.0.0.1 (DIR/view.jsonl is written always).
// The scenario is loaded here and handed on as the gateway's slice (GatewayConfig) only.
// Exit codes: 0 the mission completed and met the scenario's fleet checks; 1 it did not (checks
// failed, fleet not up in time, mission incomplete, interrupted, DDS or output failure);
// 2 bad command line or config (nothing started). Status lines on stdout, log on stderr.
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "common/config/gateway_slice.hpp"
#include "common/config/process_options.hpp"
#include "common/config/scenario_loader.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/topics.hpp"
#include "common/rt/shutdown_watchdog.hpp"
#include "gateway/app/mission_runner.hpp"
#include "gateway/comms/gateway_comms.hpp"

namespace {

constexpr const char* kUsage =
    "usage: flotilla-gateway --scenario FILE [--set KEY=VALUE]... --out DIR --clock realtime|lockstep\n"
    "                        [--domain D] [--transport shm|udp|both] [--journal FILE [--rejoin]]\n"
    "                        [--security-dir DIR]\n"
    "                        [--status-out PATH] [--mcap FILE] [--nmea] [--view-port PORT [--view-case NAME]]\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "flotilla-gateway: %s (usage: flotilla-gateway --help)\n", message.c_str());
  return 2;
}

struct Arguments {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  std::string clock;
  std::string domain;
  std::string transport;
  std::string security_dir;
  std::string journal;
  bool rejoin = false;
  std::string status_out;
  std::string mcap;
  bool nmea = false;
  std::string view_port;
  int view_port_number = -1;
  std::string view_case;
};

// The first SIGINT/SIGTERM asks for a clean stop (the handler only sets this flag); the handler
// is reset after it, so a second signal ends the process at once.
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag must be lock-free to be signal-safe");

extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// "[gateway] " for info, "[gateway] warning: " / "error: " otherwise.
class LevelPrefix : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    const char* text = msg.level >= spdlog::level::err    ? "error: "
                       : msg.level == spdlog::level::warn ? "warning: "
                                                          : "";
    dest.append(text, text + std::char_traits<char>::length(text));
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<LevelPrefix>(); }
};

void setup_logging() {
  auto logger = spdlog::stderr_logger_mt("gateway");
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<LevelPrefix>('*').set_pattern("[gateway] %*%v");
  logger->set_formatter(std::move(formatter));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

bool parse_domain(const std::string& text, std::uint32_t& out) {
  if (text.empty() || text.size() > 3) return false;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
  }
  const unsigned long value = std::strtoul(text.c_str(), nullptr, 10);
  if (value > flotilla::kMaxDomainId) return false;
  out = static_cast<std::uint32_t>(value);
  return true;
}

// The command line into `args`; 0 to go on, else the exit code (0 after --help is -1: exit 0).
int parse_arguments(int argc, char** argv, Arguments& args) {
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", kUsage);
      return -1;
    }
    if (arg == "--rejoin" || arg == "--nmea") {
      (arg == "--rejoin" ? args.rejoin : args.nmea) = true;
      continue;
    }
    std::string* value = arg == "--scenario"     ? &args.scenario_path
                         : arg == "--out"        ? &args.out_dir
                         : arg == "--clock"      ? &args.clock
                         : arg == "--domain"     ? &args.domain
                         : arg == "--transport"  ? &args.transport
                         : arg == "--security-dir" ? &args.security_dir
                         : arg == "--journal"    ? &args.journal
                         : arg == "--status-out" ? &args.status_out
                         : arg == "--mcap"       ? &args.mcap
                         : arg == "--view-port"  ? &args.view_port
                         : arg == "--view-case"  ? &args.view_case
                                                 : nullptr;
    if (value == nullptr && arg != "--set") {
      return usage_error((!arg.empty() && arg[0] == '-' ? "unknown option " : "unexpected argument ") + arg);
    }
    if (k + 1 >= argc) return usage_error(arg + " needs a value");
    if (value == nullptr) {
      args.overrides.push_back(argv[++k]);
    } else {
      *value = argv[++k];
      if (value == &args.status_out && value->empty()) return usage_error("--status-out needs a file path");
      if (value == &args.mcap && value->empty()) return usage_error("--mcap needs a file path");
    }
  }
  if (args.scenario_path.empty()) return usage_error("--scenario FILE is required");
  if (args.out_dir.empty()) return usage_error("--out DIR is required");
  if (args.clock != "realtime" && args.clock != "lockstep") {
    return usage_error("--clock must be realtime or lockstep (got '" + args.clock + "')");
  }
  if (args.rejoin && args.journal.empty()) return usage_error("--rejoin needs --journal FILE (the mission to rejoin)");
  if (!args.view_port.empty()) {
    char* end = nullptr;
    const long port = std::strtol(args.view_port.c_str(), &end, 10);
    if (*end != '\0' || port < 0 || port > 65535)
      return usage_error("--view-port must be a whole number in [0, 65535] (got '" + args.view_port + "')");
    args.view_port_number = static_cast<int>(port);
  }
  return 0;
}

// The scenario, with --domain and --transport applied, as the gateway's slice and the transport
// in use; 0 to go on, else exit code 2 (the message printed).
int load_config(const Arguments& args, flotilla::gateway::GatewayConfig& config,
                flotilla::dds::TransportMode& transport) {
  std::uint32_t domain_override = 0;
  if (!args.domain.empty() && !parse_domain(args.domain, domain_override)) {
    return usage_error("--domain must be a whole number in [0, " + std::to_string(flotilla::kMaxDomainId) + "] (got '" +
                       args.domain + "')");
  }
  flotilla::dds::TransportMode transport_override{};
  if (!args.transport.empty() && !flotilla::dds::parse_transport_mode(args.transport, transport_override)) {
    return usage_error("--transport must be shm, udp or both (got '" + args.transport + "')");
  }
  auto loaded = flotilla::load_scenario(args.scenario_path, args.overrides);
  if (const auto* error = std::get_if<flotilla::ConfigError>(&loaded)) {
    std::fprintf(stderr, "flotilla-gateway: %s\n", error->message.c_str());
    return 2;
  }
  flotilla::Scenario& scenario = std::get<flotilla::Scenario>(loaded);
  if (!args.domain.empty()) scenario.fleet.domain_id = domain_override;
  if (!args.transport.empty()) scenario.fleet.transport = args.transport;
  if (!args.security_dir.empty()) scenario.fleet.keys_dir = args.security_dir;
  if (const std::string keys = flotilla::security_key_folder_problem(scenario.fleet); !keys.empty()) {
    std::fprintf(stderr, "flotilla-gateway: %s\n", keys.c_str());
    return 2;
  }
  if (!flotilla::dds::parse_transport_mode(scenario.fleet.transport, transport)) {
    std::fprintf(stderr, "flotilla-gateway: %s: fleet.transport: '%s' is not a transport; allowed: shm, udp, both\n",
                 scenario.source_path.c_str(), scenario.fleet.transport.c_str());
    return 2;
  }
  if (scenario.vessels.empty()) {
    std::fprintf(stderr, "flotilla-gateway: %s: vessels: the fleet is empty\n", scenario.source_path.c_str());
    return 2;
  }
  config = flotilla::gateway_config(scenario, args.clock == "lockstep" ? flotilla::ClockMode::kLockstep
                                                                      : flotilla::ClockMode::kRealtime);
  if (config.fleet.network_namespaces) transport = flotilla::dds::TransportMode::kUdp;  // as every participant there
  return 0;
}

// `rejoins`: of the mission so far, this gateway's included. An odd one takes the gateway's other
// participant id (common/fleet_capacity.hpp), except in network namespaces, where the id is the
// host's address and only UDP is used.
std::unique_ptr<flotilla::gateway::GatewayComms> make_comms(const flotilla::gateway::GatewayConfig& config,
                                                            flotilla::dds::TransportMode transport,
                                                            std::uint64_t rejoins, std::string& error) {
  flotilla::gateway::CommsOptions options;
  options.domain_id = config.fleet.domain_id;
  options.transport = transport;
  options.lockstep = config.lockstep;
  options.faults = &config.faults;
  options.duration_s = config.duration_s;
  options.network_namespaces = config.fleet.network_namespaces;
  options.discovery_server = config.fleet.discovery_server;
  options.vessels_per_host = config.fleet.vessels_per_host;
  options.security_dir = config.fleet.security_dir;
  options.vessel_count = static_cast<std::size_t>(config.vessel_count);
  if (rejoins % 2 == 1 && !config.fleet.network_namespaces) options.participant_id = flotilla::dds::kGatewayRejoinParticipantId;
  return flotilla::gateway::GatewayComms::create(options, error);
}

// Runs the mission on `comms`; a watcher thread turns the signal handler's flag into a wake-up
// of the wait set (no DDS call in the handler).
int run_mission(flotilla::gateway::MissionRunner& runner, flotilla::gateway::GatewayComms& comms) {
  std::atomic<bool> watcher_done{false};
  std::thread watcher([&] {
    bool woken = false;
    while (!watcher_done.load()) {
      if (!woken && g_stop_requested.load()) {
        comms.wake();
        woken = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  pthread_setname_np(watcher.native_handle(), "stop-watcher");
  const int code = runner.run(comms);
  if (g_stop_requested.load()) spdlog::warn("interrupted by a signal");
  watcher_done.store(true);
  watcher.join();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  const auto gateway_start = std::chrono::steady_clock::now();
  Arguments args;
  if (const int code = parse_arguments(argc, argv, args); code != 0) return code < 0 ? 0 : code;
  flotilla::gateway::GatewayConfig config;
  flotilla::dds::TransportMode transport{};
  if (const int code = load_config(args, config, transport); code != 0) return code;
  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec) return usage_error("cannot create --out " + args.out_dir + ": " + ec.message());

  flotilla::gateway::RunSettings settings;
  settings.transport_name = flotilla::dds::transport_mode_name(transport);
  settings.out_dir = args.out_dir;
  settings.overrides = args.overrides;
  settings.journal_path = args.journal;
  settings.rejoin = args.rejoin;
  settings.status_path = args.status_out;
  settings.mcap_path = args.mcap;
  settings.nmea = args.nmea;
  settings.view_case = args.view_case;
  settings.view_port = args.view_port_number;

  setup_logging();
  std::string error;
  flotilla::gateway::MissionRunner runner(config, settings, g_stop_requested, gateway_start);
  if (!runner.open_outputs(error)) {
    std::fprintf(stderr, "flotilla-gateway: %s\n", error.c_str());
    return 2;
  }

  install_signal_handlers();
  auto comms = make_comms(config, transport, runner.rejoins(), error);
  if (!comms) {
    spdlog::error("{}", error);
    runner.report_done(1, "dds set-up failed");
    return 1;
  }
  const int code = run_mission(runner, *comms);
  spdlog::info("exit {}", code);
  runner.report_done(code);
  // Every output is written: the participant's deletion is bounded, as a vessel's and the plant's
  // (common/rt/shutdown_watchdog.hpp). It hung in 2 of 3 clean-clone runs on 2026-12-25, in
  // fault_test's vessel killed and restarted: the launcher SIGKILLed the gateway 110 s later.
  const flotilla::rt::ShutdownWatchdog bounded(3.0, "the DDS participant's deletion", code);
  comms->shutdown();
  return code;
}
