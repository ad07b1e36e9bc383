// Tests of flotilla-gateway's command line: bad arguments and bad config exit 2 with one clear
// line on stderr, before any DDS participant exists; --status-out writes the status channel.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const std::string kGateway = FLOTILLA_GATEWAY_BIN;
// Security off: these cases are about the command line (tests/system/security_test.py starts
// gateways with the fleet's keys, and without them).
const std::string kPaper = std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml --set fleet.security=off";

struct Result {
  int code = -1;
  std::string err;
};

Result run(const std::string& arguments) {
  // One file per test process: ctest runs the tests of this binary in parallel.
  const std::string err_path =
      (std::filesystem::temp_directory_path() / ("gateway_cli_test." + std::to_string(::getpid()) + ".err")).string();
  const std::string command = kGateway + " " + arguments + " >/dev/null 2>" + err_path;
  const int status = std::system(command.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream file(err_path);
  std::stringstream text;
  text << file.rdbuf();
  r.err = text.str();
  std::filesystem::remove(err_path);
  return r;
}

std::string out_dir() {
  return (std::filesystem::temp_directory_path() / ("gateway_cli_test_out." + std::to_string(::getpid()))).string();
}

TEST(GatewayCli, BadCommandLinesExit2) {
  const std::string ok = " --out " + out_dir() + " --clock realtime";
  EXPECT_EQ(run("--out x --clock realtime").code, 2) << "no --scenario";
  EXPECT_EQ(run("--scenario " + kPaper + " --clock realtime").code, 2) << "no --out";
  EXPECT_EQ(run("--scenario " + kPaper + " --out " + out_dir()).code, 2) << "no --clock";
  EXPECT_EQ(run("--scenario " + kPaper + " --out " + out_dir() + " --clock fast").code, 2);
  EXPECT_EQ(run("--scenario " + kPaper + ok + " --domain 233").code, 2);
  EXPECT_EQ(run("--scenario " + kPaper + ok + " --domain x7").code, 2);
  EXPECT_EQ(run("--scenario " + kPaper + ok + " --transport tcp").code, 2);
  EXPECT_EQ(run("--scenario " + kPaper + ok + " --bogus").code, 2);
  EXPECT_EQ(run("--scenario " + kPaper + ok + " --set").code, 2);
  const Result r = run("--scenario " + kPaper + ok + " --transport tcp");
  EXPECT_NE(r.err.find("--transport must be shm, udp or both"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
}

TEST(GatewayCli, BadConfigExits2NamingTheKey) {
  const Result missing = run("--scenario /nonexistent/s.yaml --out " + out_dir() + " --clock realtime");
  EXPECT_EQ(missing.code, 2);
  const Result bad =
      run("--scenario " + kPaper + " --set firmware.control_rate_hz=0 --out " + out_dir() + " --clock lockstep");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("firmware.control_rate_hz"), std::string::npos) << bad.err;
  // One line of error (plus nothing else: no DDS started, no log)
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

TEST(GatewayCli, RejoinNeedsAJournalOfThisMission) {
  const std::string ok = " --scenario " + kPaper + " --out " + out_dir() + " --clock realtime";
  const Result bare = run(ok + " --rejoin");
  EXPECT_EQ(bare.code, 2);
  EXPECT_NE(bare.err.find("--rejoin needs --journal"), std::string::npos) << bare.err;
  // A file that is not a journal is refused, named, before any DDS entity exists
  const std::string foreign = out_dir() + ".not-a-journal";
  std::ofstream(foreign) << "t_s,vessel\n";
  const Result bad = run(ok + " --rejoin --journal " + foreign);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find(foreign + ": not a gateway journal"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  std::filesystem::remove(foreign);
  std::filesystem::remove_all(out_dir());
}

TEST(GatewayCli, HelpExits0) { EXPECT_EQ(run("--help").code, 0); }

TEST(GatewayCli, AStatusChannelThatCannotBeOpenedExits2) {
  // GIVEN --status-out in a directory that does not exist, or without a path
  const std::string ok = " --scenario " + kPaper + " --out " + out_dir() + " --clock realtime";
  const Result bad = run(ok + " --status-out /nonexistent-dir/status.jsonl");
  // THEN exit 2 with one line naming the option and the path, before any DDS entity exists
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--status-out /nonexistent-dir/status.jsonl"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_EQ(run(ok + " --status-out").code, 2);
  EXPECT_EQ(run(ok + " --status-out ''").code, 2);
  std::filesystem::remove_all(out_dir());
}

TEST(GatewayCli, AnMcapFileThatCannotBeCreatedExits2) {
  const std::string ok = " --scenario " + kPaper + " --out " + out_dir() + " --clock realtime";
  const Result bad = run(ok + " --mcap /nonexistent-dir/run.mcap");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--mcap: cannot create /nonexistent-dir/run.mcap"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_EQ(run(ok + " --mcap ''").code, 2);
  std::filesystem::remove_all(out_dir());
}

TEST(GatewayCli, TheStatusChannelFollowsAMissionThatNeverStarts) {
  // GIVEN a gateway alone on a domain of its own, with a 1 s start-up timeout
  const std::string status = out_dir() + ".status.jsonl";
  const std::string domain = std::to_string(200 + ::getpid() % 30);
  const Result r = run("--scenario " + kPaper + " --set fleet.startup_timeout_s=1 --out " + out_dir() +
                       " --clock realtime --transport udp --domain " + domain + " --status-out " + status);
  // THEN it exits 1 (fleet not up), and its status channel went starting, waiting..., stopped, done,
  // one JSON object per line, the last with the end and the exit code
  EXPECT_EQ(r.code, 1) << r.err;
  std::ifstream file(status);
  std::vector<std::string> lines;
  for (std::string line; std::getline(file, line);) lines.push_back(line);
  ASSERT_GE(lines.size(), 4u);
  std::vector<nlohmann::ordered_json> parsed;
  for (const std::string& line : lines) parsed.push_back(nlohmann::ordered_json::parse(line));  // one object a line
  EXPECT_EQ(parsed.front()["state"], "starting");
  EXPECT_EQ(parsed[1]["state"], "waiting");
  EXPECT_EQ(parsed[parsed.size() - 2]["state"], "stopped");
  EXPECT_EQ(parsed.back()["state"], "done");
  for (const nlohmann::ordered_json& line : parsed) {
    EXPECT_TRUE(line["mission_time_s"].is_null()) << line;
    EXPECT_EQ(line["vessels_heard"], 0) << line;
  }
  EXPECT_EQ(parsed.back()["end"], "startup timeout");
  EXPECT_EQ(parsed.back()["exit_code"], 1);
  std::filesystem::remove(status);
  std::filesystem::remove_all(out_dir());
}

}  // namespace
