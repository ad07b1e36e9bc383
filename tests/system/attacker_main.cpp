// flotilla-attacker: a participant that attacks a running fleet over DDS, on loopback, for the
// attack tests (tests/system/attack_test.py, tests/README.md). It joins the fleet's domain through
// common/dds/participant.hpp (participant id kFirstToolParticipantId + --tool-index), without
// credentials or, with --security-dir DIR --identity NAME, with those of the fleet's PKI, and runs
// one mode (the usage below; attacker_support.cpp):
//   listen           readers on every fleet topic; samples counted per topic, remote participants,
//                    publications and subscriptions discovered (attacker_listen.cpp);
//   unauthorised     with a vessel's credentials, writers that access control must refuse
//                    (attacker_listen.cpp);
//   forge-formation  a FormationCommand of a higher epoch: the mission stopped, or contradicted
//                    (attacker_forge.cpp);
//   forge-nav        a vessel's NavState, self-consistent and following the real one, placed next
//                    to another vessel (attacker_forge.cpp);
//   forgeries        item 2's forgeries of issue 12, every crafted sample sent (attacker_forgeries.cpp).
// One JSON object on stdout at the end. Exit 0 done, 1 a DDS failure (or, for the forgers, no
// running fleet seen), 2 a bad command line. SIGINT/SIGTERM end the mode early, with its summary.
#include <csignal>
#include <cstdio>

#include "tests/system/attacker_support.hpp"

namespace {
extern "C" void on_stop_signal(int) { flotilla::attacker::g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  namespace a = flotilla::attacker;
  a::Options options;
  bool help = false;
  if (const int code = a::parse_options(argc, argv, options, help); code != 0) return code;
  if (help) {
    std::printf("%s", a::usage());
    return 0;
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  if (options.mode == "listen") return a::run_listen(options);
  if (options.mode == "unauthorised") return a::run_unauthorised(options);
  if (options.mode == "forge-formation") return a::run_forge_formation(options);
  if (options.mode == "forge-nav") return a::run_forge_nav(options);
  return a::run_forgeries(options);
}
