// Tests of the network fault injection (harness/):
//   FaultTransportModel*  the per-link fault model: statistics over many messages with fixed seeds
//                         against their settings (and the theory of the Gilbert-Elliott chain),
//                         repeatability, validation, no heap use per message;
//   FaultTransportTable   the run-time fault table;
//   FaultTransportQueue*  the transport's send hook and delay queue on a real UDP socket, without
//                         DDS discovery (a plain socket bound to a participant's port receives);
//   FaultTransportEndToEnd*  two real Fast DDS participants of this process (loopback, domains
//                         150..159), a NavState writer and reader, faults set at run time.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/rtps/common/LocatorList.hpp>
#include <fastdds/rtps/common/PortParameters.h>
#include <fastrtps/utils/IPLocator.h>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "harness/fault_table.hpp"
#include "harness/fault_transport.hpp"
#include "harness/link_faults.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/topics.hpp"
#include "common/rt/allocation_counter.hpp"
#include "flotillaPubSubTypes.h"

namespace {

using flotilla::dds::faults::FaultInjectionTransport;
using flotilla::dds::faults::FaultInjectionTransportDescriptor;
using flotilla::dds::faults::FaultTable;
using flotilla::dds::faults::LinkDecision;
using flotilla::dds::faults::LinkFaultModel;
using flotilla::dds::faults::LinkFaultSpec;
using flotilla::dds::faults::LinkStats;
using flotilla::dds::faults::LossCause;

constexpr std::int64_t kMsToNs = 1'000'000;
constexpr std::uint64_t kSeed = 20240505;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ------------------------------------------------------------------------------------------------
// The fault model alone
// ------------------------------------------------------------------------------------------------

TEST(FaultTransportModel, InactiveSpecPassesEveryMessageNow) {
  // GIVEN a model with the default spec WHEN 1000 messages are decided THEN each goes once, now
  LinkFaultModel model(kSeed);
  EXPECT_FALSE(LinkFaultSpec{}.active());
  for (std::int64_t k = 0; k < 1000; ++k) {
    const LinkDecision d = model.decide(k);
    ASSERT_EQ(d.copies, 1);
    ASSERT_EQ(d.release_ns[0], k);
    ASSERT_FALSE(d.delayed || d.duplicated || d.reordered);
  }
}

TEST(FaultTransportModel, PartitionDropsEverything) {
  LinkFaultSpec spec;
  spec.partition = true;
  spec.delay_ms = 5.0;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  for (std::int64_t k = 0; k < 1000; ++k) {
    const LinkDecision d = model.decide(k);
    ASSERT_EQ(d.copies, 0);
    ASSERT_EQ(d.loss, LossCause::kPartition);
  }
}

TEST(FaultTransportModel, RandomLossRateMatchesTheSetting) {
  // GIVEN 20% random loss WHEN 200,000 messages THEN the loss rate is 0.20 +- 0.005 (binomial
  // standard error 0.0009: more than 5 sigma)
  constexpr int kMessages = 200'000;
  constexpr double kTolerance = 0.005;
  LinkFaultSpec spec;
  spec.loss_probability = 0.2;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  int lost = 0;
  for (int k = 0; k < kMessages; ++k) {
    const LinkDecision d = model.decide(k);
    if (d.copies == 0) {
      ++lost;
      EXPECT_EQ(d.loss, LossCause::kRandom);
    }
  }
  EXPECT_NEAR(static_cast<double>(lost) / kMessages, 0.2, kTolerance);
}

// Runs of consecutive losses, for a chain whose bad state loses everything and good state nothing.
struct BurstFigures {
  double loss_rate = 0.0;
  double mean_burst = 0.0;
  int bursts = 0;
};
BurstFigures run_bursts(const LinkFaultSpec& spec, int messages, std::uint64_t seed) {
  LinkFaultModel model(seed);
  model.configure(spec);
  long lost = 0, bursts = 0, run = 0, run_total = 0;
  for (int k = 0; k < messages; ++k) {
    if (model.decide(k).copies == 0) {
      ++lost;
      ++run;
    } else if (run > 0) {
      ++bursts;
      run_total += run;
      run = 0;
    }
  }
  BurstFigures f;
  f.loss_rate = static_cast<double>(lost) / messages;
  f.bursts = static_cast<int>(bursts);
  f.mean_burst = bursts > 0 ? static_cast<double>(run_total) / static_cast<double>(bursts) : 0.0;
  return f;
}

TEST(FaultTransportModel, GilbertElliottMatchesTheTheory) {
  // GIVEN a chain with p_gb = 0.02, p_bg = 0.2, losing all in bad and nothing in good
  // WHEN 500,000 messages
  // THEN the loss rate is the stationary P(bad) = p_gb / (p_gb + p_bg) = 0.0909 and the mean burst
  // is 1 / p_bg = 5 messages.
  // Tolerances: the loss indicator is correlated (lag-1 correlation 1 - p_gb - p_bg = 0.78), which
  // inflates the binomial variance by (1 + 0.78) / (1 - 0.78) = 8.1: standard error 0.0012, so
  // 0.006 is 5 sigma. Burst lengths are geometric (variance (1 - p) / p^2 = 20) over ~9000 bursts:
  // standard error 0.047, so 0.25 is 5 sigma.
  constexpr int kMessages = 500'000;
  constexpr double kLossTolerance = 0.006;
  constexpr double kBurstTolerance = 0.25;
  LinkFaultSpec spec;
  spec.gilbert_elliott = true;
  spec.p_good_to_bad = 0.02;
  spec.p_bad_to_good = 0.2;
  spec.loss_in_good = 0.0;
  spec.loss_in_bad = 1.0;
  const BurstFigures f = run_bursts(spec, kMessages, kSeed);
  EXPECT_NEAR(f.loss_rate, 0.02 / (0.02 + 0.2), kLossTolerance);
  EXPECT_NEAR(f.mean_burst, 1.0 / 0.2, kBurstTolerance);
  EXPECT_GT(f.bursts, 8000);
}

TEST(FaultTransportModel, GilbertElliottFiftyPercentBurstyLoss) {
  // GIVEN the campaign's "50% bursty loss": p_gb = p_bg = 0.1 WHEN 500,000 messages THEN the loss
  // rate is 0.5 and the mean burst 10 messages (variance factor (1 + 0.8) / (1 - 0.8) = 9: standard
  // error 0.0021, tolerance 0.012; bursts: sd sqrt(90) / sqrt(25,000) = 0.06, tolerance 0.35)
  constexpr int kMessages = 500'000;
  LinkFaultSpec spec;
  spec.gilbert_elliott = true;
  spec.p_good_to_bad = 0.1;
  spec.p_bad_to_good = 0.1;
  const BurstFigures f = run_bursts(spec, kMessages, kSeed + 1);
  EXPECT_NEAR(f.loss_rate, 0.5, 0.012);
  EXPECT_NEAR(f.mean_burst, 10.0, 0.35);
}

TEST(FaultTransportModel, GilbertElliottPartialLossInEachState) {
  // GIVEN loss 1% in good, 50% in bad, P(bad) = 0.05 / (0.05 + 0.25) = 1/6
  // WHEN 500,000 messages THEN the loss rate is 5/6 * 0.01 + 1/6 * 0.5 = 0.0917 +- 0.005
  LinkFaultSpec spec;
  spec.gilbert_elliott = true;
  spec.p_good_to_bad = 0.05;
  spec.p_bad_to_good = 0.25;
  spec.loss_in_good = 0.01;
  spec.loss_in_bad = 0.5;
  const BurstFigures f = run_bursts(spec, 500'000, kSeed + 2);
  EXPECT_NEAR(f.loss_rate, 5.0 / 6.0 * 0.01 + 1.0 / 6.0 * 0.5, 0.005);
}

TEST(FaultTransportModel, DelayMeanAndRangeMatchTheSetting) {
  // GIVEN 50 ms +- 20 ms (uniform) WHEN 200,000 messages
  // THEN every delay lies in [30, 70] ms, both ends are reached within 0.05 ms, the mean is 50 ms
  // +- 0.2 ms (standard error 20 / sqrt(3) / sqrt(200,000) = 0.026 ms) and the standard deviation
  // is 20 / sqrt(3) = 11.55 ms +- 0.2 ms
  constexpr int kMessages = 200'000;
  LinkFaultSpec spec;
  spec.delay_ms = 50.0;
  spec.jitter_ms = 20.0;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  double sum = 0.0, sum_sq = 0.0, low = 1e9, high = -1e9;
  const std::int64_t now_ns = 1'000'000'000'000;
  for (int k = 0; k < kMessages; ++k) {
    const LinkDecision d = model.decide(now_ns);
    ASSERT_EQ(d.copies, 1);
    ASSERT_TRUE(d.delayed);
    const double ms = static_cast<double>(d.release_ns[0] - now_ns) / kMsToNs;
    sum += ms;
    sum_sq += ms * ms;
    low = std::min(low, ms);
    high = std::max(high, ms);
  }
  const double mean = sum / kMessages;
  const double sd = std::sqrt(sum_sq / kMessages - mean * mean);
  EXPECT_NEAR(mean, 50.0, 0.2);
  EXPECT_NEAR(sd, 20.0 / std::sqrt(3.0), 0.2);
  EXPECT_GE(low, 30.0);
  EXPECT_LE(high, 70.0);
  EXPECT_LT(low, 30.05);
  EXPECT_GT(high, 69.95);
}

TEST(FaultTransportModel, DuplicationRateMatchesTheSetting) {
  // GIVEN 30% duplication and 10 ms +- 5 ms delay WHEN 200,000 messages THEN 0.30 +- 0.005 are
  // sent twice, and the two copies' delays are drawn independently (they differ)
  constexpr int kMessages = 200'000;
  LinkFaultSpec spec;
  spec.duplicate_probability = 0.3;
  spec.delay_ms = 10.0;
  spec.jitter_ms = 5.0;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  int twice = 0, differ = 0;
  for (int k = 0; k < kMessages; ++k) {
    const LinkDecision d = model.decide(0);
    ASSERT_GE(d.copies, 1);
    if (d.copies == 2) {
      ASSERT_TRUE(d.duplicated);
      ++twice;
      if (d.release_ns[0] != d.release_ns[1]) ++differ;
      ASSERT_GE(d.release_ns[1], 5 * kMsToNs);
      ASSERT_LE(d.release_ns[1], 15 * kMsToNs);
    }
  }
  EXPECT_NEAR(static_cast<double>(twice) / kMessages, 0.3, 0.005);
  EXPECT_GT(differ, twice * 9 / 10);
}

TEST(FaultTransportModel, ReorderRateAndOvertaking) {
  // GIVEN 10% reordering held back 30 ms on a 10 ms delay, messages every 1 ms
  // WHEN 200,000 messages THEN 0.10 +- 0.005 are reordered, each is released at now + 40 ms, the
  // others at now + 10 ms, and so every reordered message is overtaken by the ~30 sent after it
  constexpr int kMessages = 200'000;
  LinkFaultSpec spec;
  spec.delay_ms = 10.0;
  spec.reorder_probability = 0.1;
  spec.reorder_delay_ms = 30.0;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  std::vector<std::pair<std::int64_t, int>> releases;  // (release, send index)
  releases.reserve(kMessages);
  int reordered = 0;
  for (int k = 0; k < kMessages; ++k) {
    const std::int64_t now_ns = static_cast<std::int64_t>(k) * kMsToNs;
    const LinkDecision d = model.decide(now_ns);
    ASSERT_EQ(d.copies, 1);
    if (d.reordered) {
      ++reordered;
      ASSERT_EQ(d.release_ns[0], now_ns + 40 * kMsToNs);
    } else {
      ASSERT_EQ(d.release_ns[0], now_ns + 10 * kMsToNs);
    }
    releases.emplace_back(d.release_ns[0], k);
  }
  EXPECT_NEAR(static_cast<double>(reordered) / kMessages, 0.1, 0.005);
  // Arrival order: by release time. A message arriving after a later-sent one was overtaken.
  std::stable_sort(releases.begin(), releases.end());
  int overtaken = 0, max_seen = -1;
  for (const auto& [release, index] : releases) {
    (void)release;
    if (index < max_seen) ++overtaken;
    max_seen = std::max(max_seen, index);
  }
  EXPECT_GE(overtaken, reordered * 99 / 100);  // all but those at the very end of the run
  EXPECT_LE(overtaken, reordered);
}

std::vector<LinkDecision> decisions(std::uint64_t seed, int count) {
  LinkFaultSpec spec;
  spec.loss_probability = 0.1;
  spec.gilbert_elliott = true;
  spec.p_good_to_bad = 0.05;
  spec.p_bad_to_good = 0.3;
  spec.delay_ms = 20.0;
  spec.jitter_ms = 10.0;
  spec.duplicate_probability = 0.1;
  spec.reorder_probability = 0.1;
  spec.reorder_delay_ms = 15.0;
  LinkFaultModel model(seed);
  model.configure(spec);
  std::vector<LinkDecision> out;
  for (int k = 0; k < count; ++k) out.push_back(model.decide(static_cast<std::int64_t>(k) * kMsToNs));
  return out;
}

bool same(const LinkDecision& a, const LinkDecision& b) {
  return a.copies == b.copies && a.loss == b.loss && a.reordered == b.reordered && a.duplicated == b.duplicated &&
         (a.copies == 0 || a.release_ns[0] == b.release_ns[0]) && (a.copies < 2 || a.release_ns[1] == b.release_ns[1]);
}

TEST(FaultTransportModel, SameSeedSameDecisionsOtherSeedOthers) {
  // GIVEN every effect on WHEN 10,000 messages are decided twice with one seed and once with another
  // THEN the two runs with one seed agree on every message; the other seed differs on most
  constexpr int kCount = 10'000;
  const auto a = decisions(kSeed, kCount);
  const auto b = decisions(kSeed, kCount);
  const auto c = decisions(kSeed + 1, kCount);
  int differ_ab = 0, differ_ac = 0;
  for (int k = 0; k < kCount; ++k) {
    differ_ab += same(a[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)]) ? 0 : 1;
    differ_ac += same(a[static_cast<std::size_t>(k)], c[static_cast<std::size_t>(k)]) ? 0 : 1;
  }
  EXPECT_EQ(differ_ab, 0);
  EXPECT_GT(differ_ac, kCount / 2);
  // Links get their own streams from one run seed.
  using flotilla::dds::faults::link_seed;
  EXPECT_EQ(link_seed(kSeed, 2, 3), link_seed(kSeed, 2, 3));
  EXPECT_NE(link_seed(kSeed, 2, 3), link_seed(kSeed, 3, 2));
  EXPECT_NE(link_seed(kSeed, 2, 3), link_seed(kSeed + 1, 2, 3));
}

TEST(FaultTransportModel, DecideAllocatesNothing) {
  // GIVEN every effect on WHEN 100,000 decisions are made with allocation counting armed THEN none
  LinkFaultSpec spec;
  spec.loss_probability = 0.1;
  spec.gilbert_elliott = true;
  spec.p_good_to_bad = 0.05;
  spec.delay_ms = 20.0;
  spec.jitter_ms = 10.0;
  spec.duplicate_probability = 0.1;
  spec.reorder_probability = 0.1;
  spec.reorder_delay_ms = 15.0;
  LinkFaultModel model(kSeed);
  model.configure(spec);
  std::int64_t sink = 0;
  flotilla::rt::ScopedAllocationCount scope;
  for (int k = 0; k < 100'000; ++k) sink += model.decide(k).release_ns[0];
  const auto counts = scope.counts();
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_NE(sink, 0);
}

TEST(FaultTransportModel, ValidationNamesTheFieldAndRange) {
  const auto refused = [](LinkFaultSpec spec, const std::string& field) {
    std::string error;
    EXPECT_FALSE(flotilla::dds::faults::validate(spec, error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << error;
  };
  LinkFaultSpec s;
  std::string error;
  EXPECT_TRUE(flotilla::dds::faults::validate(s, error));
  s = {};
  s.loss_probability = 1.5;
  refused(s, "loss_probability");
  s = {};
  s.loss_probability = std::nan("");
  refused(s, "loss_probability");
  s = {};
  s.p_bad_to_good = 0.0;
  refused(s, "p_bad_to_good");
  s = {};
  s.delay_ms = -1.0;
  refused(s, "delay_ms");
  s = {};
  s.delay_ms = 10.0;
  s.jitter_ms = 11.0;
  refused(s, "jitter_ms");
  s = {};
  s.reorder_probability = 0.2;
  refused(s, "reorder_delay_ms");
  s = {};
  s.duplicate_probability = -0.1;
  refused(s, "duplicate_probability");
}

TEST(FaultTransportModel, PortsDecodeToParticipantIds) {
  // GIVEN Fast DDS's own port computation WHEN its unicast ports are decoded THEN they give back
  // the domain and participant id, metatraffic (d1) and user (d3) told apart; multicast is no link
  const eprosima::fastrtps::rtps::PortParameters params;
  flotilla::dds::faults::RtpsPort port;
  for (std::uint32_t domain : {0u, 7u, 150u, 232u}) {
    for (std::uint32_t pid : {0u, 1u, 5u, 20u, 27u, 31u}) {
      const std::uint32_t meta = params.getUnicastPort(domain, pid);
      ASSERT_TRUE(flotilla::dds::faults::decode_rtps_unicast_port(meta, port));
      EXPECT_EQ(port.domain_id, domain);
      EXPECT_EQ(port.participant_id, static_cast<std::int32_t>(pid));
      EXPECT_TRUE(port.metatraffic);
      const std::uint32_t user = meta + params.offsetd3 - params.offsetd1;
      ASSERT_TRUE(flotilla::dds::faults::decode_rtps_unicast_port(user, port));
      EXPECT_EQ(port.participant_id, static_cast<std::int32_t>(pid));
      EXPECT_FALSE(port.metatraffic);
    }
    EXPECT_FALSE(flotilla::dds::faults::decode_rtps_unicast_port(params.getMulticastPort(domain), port));
    EXPECT_FALSE(flotilla::dds::faults::decode_rtps_unicast_port(params.getMulticastPort(domain) + 1, port));
  }
  EXPECT_FALSE(flotilla::dds::faults::decode_rtps_unicast_port(80, port));
}

// ------------------------------------------------------------------------------------------------
// The fault table
// ------------------------------------------------------------------------------------------------

TEST(FaultTransportTable, SetReadClearAndRefuseBadInput) {
  FaultTable table(kSeed);
  EXPECT_EQ(table.seed(), kSeed);
  EXPECT_EQ(table.version(2, 3), 0u);
  LinkFaultSpec spec;
  spec.loss_probability = 0.25;
  std::string error;
  ASSERT_TRUE(table.set_link(2, 3, spec, error)) << error;
  const auto v1 = table.version(2, 3);
  EXPECT_NE(v1, 0u);
  EXPECT_EQ(table.version(3, 2), 0u);  // directed
  EXPECT_DOUBLE_EQ(table.link(2, 3).loss_probability, 0.25);
  LinkFaultSpec read;
  EXPECT_EQ(table.read(2, 3, read), v1);
  EXPECT_DOUBLE_EQ(read.loss_probability, 0.25);

  // Bad spec and bad ids: refused with a message, the link unchanged.
  spec.loss_probability = 2.0;
  EXPECT_FALSE(table.set_link(2, 3, spec, error));
  EXPECT_NE(error.find("link 2 -> 3"), std::string::npos) << error;
  EXPECT_NE(error.find("loss_probability"), std::string::npos) << error;
  EXPECT_EQ(table.version(2, 3), v1);
  spec.loss_probability = 0.5;
  EXPECT_FALSE(table.set_link(2, flotilla::dds::faults::kFaultTableIds, spec, error));
  EXPECT_NE(error.find("participant ids"), std::string::npos) << error;
  EXPECT_FALSE(table.set_link(-1, 2, spec, error));

  ASSERT_TRUE(table.set_link_both_ways(4, 5, spec, error)) << error;
  EXPECT_DOUBLE_EQ(table.link(4, 5).loss_probability, 0.5);
  EXPECT_DOUBLE_EQ(table.link(5, 4).loss_probability, 0.5);

  table.clear_link(2, 3);
  EXPECT_FALSE(table.link(2, 3).active());
  EXPECT_NE(table.version(2, 3), v1);
  table.clear_all();
  EXPECT_FALSE(table.link(4, 5).active());
  EXPECT_FALSE(table.link(5, 4).active());

  table.count(4, 5, flotilla::dds::faults::LinkCounter::kDropped, 3);
  EXPECT_EQ(table.stats(4, 5).dropped, 3u);
  table.reset_stats();
  EXPECT_EQ(table.stats(4, 5).dropped, 0u);
  EXPECT_EQ(table.stats(99, 5).offered, 0u);
}

// ------------------------------------------------------------------------------------------------
// The transport's send hook and queue on a real UDP socket (no DDS discovery)
// ------------------------------------------------------------------------------------------------

constexpr std::uint32_t kQueueDomain = 159;
constexpr std::int32_t kSourceId = flotilla::dds::kFirstToolParticipantId;  // 20

std::uint32_t user_port(std::uint32_t domain, std::int32_t participant_id) {
  const eprosima::fastrtps::rtps::PortParameters params;
  return params.getUnicastPort(domain, static_cast<std::uint32_t>(participant_id)) + params.offsetd3 -
         params.offsetd1;
}

eprosima::fastrtps::rtps::Locator_t loopback(std::uint32_t port) {
  eprosima::fastrtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, 127, 0, 0, 1);
  locator.port = port;
  return locator;
}

// A plain UDP socket on 127.0.0.1:port: stands for the destination participant.
class UdpReceiver {
 public:
  explicit UdpReceiver(std::uint32_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~UdpReceiver() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  bool bound() const { return bound_; }

  // One datagram within timeout_ms, or -1.
  long receive(std::vector<std::uint8_t>& out, int timeout_ms) {
    timeval tv{};
    tv.tv_sec = timeout_ms / 1000;
    tv.tv_usec = (timeout_ms % 1000) * 1000;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    out.resize(70000);
    const ssize_t n = ::recv(fd_, out.data(), out.size(), 0);
    if (n >= 0) out.resize(static_cast<std::size_t>(n));
    return static_cast<long>(n);
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

// A transport made and initialised as Fast DDS would, with output channels opened towards every
// destination (as a participant does for each remote locator; Debian's Fast DDS asserts otherwise).
struct TransportUnderTest {
  TransportUnderTest(std::shared_ptr<FaultTable> table, std::uint32_t small_slots, std::uint32_t large_slots,
                     const eprosima::fastdds::rtps::LocatorList& destinations) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = {"127.0.0.1"};
    FaultInjectionTransportDescriptor descriptor(udp, std::move(table), kSourceId);
    descriptor.small_slots = small_slots;
    descriptor.large_slots = large_slots;
    transport.reset(descriptor.create_transport());
    initialised = transport && transport->init();
    for (const auto& destination : destinations) {
      initialised = initialised && transport->OpenOutputChannel(senders, destination);
    }
    initialised = initialised && !senders.empty();
  }
  // Sends `size` bytes starting with `tag` to every locator in `to`.
  bool send(std::uint64_t tag, const eprosima::fastdds::rtps::LocatorList& to, std::size_t size = 64) {
    std::vector<std::uint8_t> buffer(size, 0);
    std::memcpy(buffer.data(), &tag, sizeof(tag));
    eprosima::fastdds::rtps::Locators begin(to.begin());
    eprosima::fastdds::rtps::Locators end(to.end());
    return senders.front()->send(buffer.data(), static_cast<std::uint32_t>(size), &begin, &end,
                                 std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
  }
  std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> transport;
  eprosima::fastdds::rtps::SendResourceList senders;
  bool initialised = false;
};

std::uint64_t tag_of(const std::vector<std::uint8_t>& datagram) {
  std::uint64_t tag = 0;
  if (datagram.size() >= sizeof(tag)) std::memcpy(&tag, datagram.data(), sizeof(tag));
  return tag;
}

TEST(FaultTransportQueue, PassThroughPartitionAndSeveralDestinationsInOneSend) {
  // GIVEN a transport of participant 20 and two destinations (participants 21 and 22) in one send
  // call, the link 20 -> 22 partitioned WHEN 50 messages are sent THEN 21 receives all 50, 22 none,
  // and the counters say so
  auto table = std::make_shared<FaultTable>(kSeed);
  UdpReceiver to21(user_port(kQueueDomain, 21));
  UdpReceiver to22(user_port(kQueueDomain, 22));
  ASSERT_TRUE(to21.bound() && to22.bound());
  eprosima::fastdds::rtps::LocatorList both;
  both.push_back(loopback(user_port(kQueueDomain, 21)));
  both.push_back(loopback(user_port(kQueueDomain, 22)));
  TransportUnderTest t(table, 64, 4, both);
  ASSERT_TRUE(t.initialised);
  LinkFaultSpec partition;
  partition.partition = true;
  std::string error;
  ASSERT_TRUE(table->set_link(kSourceId, 22, partition, error)) << error;
  for (std::uint64_t k = 0; k < 50; ++k) ASSERT_TRUE(t.send(k, both));
  std::vector<std::uint8_t> datagram;
  for (std::uint64_t k = 0; k < 50; ++k) {
    ASSERT_GE(to21.receive(datagram, 2000), 0) << k;
    EXPECT_EQ(tag_of(datagram), k);
  }
  EXPECT_LT(to22.receive(datagram, 200), 0);
  const LinkStats s21 = table->stats(kSourceId, 21);
  const LinkStats s22 = table->stats(kSourceId, 22);
  EXPECT_EQ(s21.offered, 50u);
  EXPECT_EQ(s21.sent, 50u);
  EXPECT_EQ(s21.dropped, 0u);
  EXPECT_EQ(s22.offered, 50u);
  EXPECT_EQ(s22.dropped, 50u);
  EXPECT_EQ(s22.sent, 0u);
}

TEST(FaultTransportQueue, DelayedCopiesLeaveAtTheirReleaseTime) {
  // GIVEN 30 ms delay on 20 -> 23 WHEN 20 messages are sent 5 ms apart THEN each arrives no
  // earlier than 30 ms after it was sent, in order, and all went through the queue
  constexpr double kDelayMs = 30.0;
  auto table = std::make_shared<FaultTable>(kSeed);
  UdpReceiver to23(user_port(kQueueDomain, 23));
  ASSERT_TRUE(to23.bound());
  eprosima::fastdds::rtps::LocatorList to;
  to.push_back(loopback(user_port(kQueueDomain, 23)));
  TransportUnderTest t(table, 64, 4, to);
  ASSERT_TRUE(t.initialised);
  LinkFaultSpec spec;
  spec.delay_ms = kDelayMs;
  std::string error;
  ASSERT_TRUE(table->set_link(kSourceId, 23, spec, error)) << error;
  std::vector<std::uint8_t> datagram;
  std::vector<double> latencies_ms;
  std::thread receiver([&] {
    for (int k = 0; k < 20; ++k) {
      if (to23.receive(datagram, 3000) < 0) break;
      latencies_ms.push_back(static_cast<double>(steady_ns() - static_cast<std::int64_t>(tag_of(datagram))) / 1e6);
    }
  });
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(t.send(static_cast<std::uint64_t>(steady_ns()), to));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  receiver.join();
  ASSERT_EQ(latencies_ms.size(), 20u);
  for (double ms : latencies_ms) EXPECT_GE(ms, kDelayMs);
  std::vector<double> sorted = latencies_ms;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_LT(sorted[sorted.size() / 2], kDelayMs + 50.0);  // median: generous on a loaded machine
  // The queue thread counts a copy once the socket call has returned, which may be after the
  // datagram has already arrived here.
  const std::int64_t deadline_ns = steady_ns() + 1000 * kMsToNs;
  while (table->stats(kSourceId, 23).sent < 20u && steady_ns() < deadline_ns) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const LinkStats s = table->stats(kSourceId, 23);
  EXPECT_EQ(s.delayed, 20u);
  EXPECT_EQ(s.sent, 20u);
}

TEST(FaultTransportQueue, ReorderedMessageIsOvertaken) {
  // GIVEN every message on 20 -> 24 held back 100 ms WHEN A is sent, the fault cleared, and B, C
  // sent THEN B and C arrive before A
  auto table = std::make_shared<FaultTable>(kSeed);
  UdpReceiver to24(user_port(kQueueDomain, 24));
  ASSERT_TRUE(to24.bound());
  eprosima::fastdds::rtps::LocatorList to;
  to.push_back(loopback(user_port(kQueueDomain, 24)));
  TransportUnderTest t(table, 64, 4, to);
  ASSERT_TRUE(t.initialised);
  LinkFaultSpec spec;
  spec.reorder_probability = 1.0;
  spec.reorder_delay_ms = 100.0;
  std::string error;
  ASSERT_TRUE(table->set_link(kSourceId, 24, spec, error)) << error;
  ASSERT_TRUE(t.send(0xA, to));
  table->clear_link(kSourceId, 24);
  ASSERT_TRUE(t.send(0xB, to));
  ASSERT_TRUE(t.send(0xC, to));
  std::vector<std::uint64_t> order;
  std::vector<std::uint8_t> datagram;
  for (int k = 0; k < 3 && to24.receive(datagram, 2000) >= 0; ++k) order.push_back(tag_of(datagram));
  EXPECT_EQ(order, (std::vector<std::uint64_t>{0xB, 0xC, 0xA}));
  EXPECT_EQ(table->stats(kSourceId, 24).reordered, 1u);
}

TEST(FaultTransportQueue, FullQueueDropsAndCounts) {
  // GIVEN a queue of 8 small slots and 1 large one, 500 ms delay on 20 -> 25
  // WHEN 2 messages of 4000 bytes and then 20 small ones are sent
  // THEN 1 large and 8 small are queued and later delivered; 1 + 12 are counted as overflow
  auto table = std::make_shared<FaultTable>(kSeed);
  UdpReceiver to25(user_port(kQueueDomain, 25));
  ASSERT_TRUE(to25.bound());
  eprosima::fastdds::rtps::LocatorList to;
  to.push_back(loopback(user_port(kQueueDomain, 25)));
  TransportUnderTest t(table, 8, 1, to);
  ASSERT_TRUE(t.initialised);
  LinkFaultSpec spec;
  spec.delay_ms = 500.0;
  std::string error;
  ASSERT_TRUE(table->set_link(kSourceId, 25, spec, error)) << error;
  for (std::uint64_t k = 100; k < 102; ++k) ASSERT_TRUE(t.send(k, to, 4000));  // large first: small
  for (std::uint64_t k = 0; k < 20; ++k) ASSERT_TRUE(t.send(k, to));            // ones spill into free large slots
  EXPECT_EQ(table->stats(kSourceId, 25).queue_overflow, 13u);
  std::vector<std::uint8_t> datagram;
  int small = 0, large = 0;
  while (to25.receive(datagram, 1000) >= 0) (datagram.size() == 4000 ? large : small)++;
  EXPECT_EQ(small, 8);
  EXPECT_EQ(large, 1);
  EXPECT_EQ(table->stats(kSourceId, 25).sent, 9u);
}

TEST(FaultTransportQueue, SendHookAllocatesNothingPerMessage) {
  // GIVEN 20 -> 26 first with loss and duplication but no delay (copies sent from the hook), then
  // with loss, delay, duplication and reordering (copies into the queue), each after a warm-up
  // WHEN 2000 messages go through the send hook with allocation counting armed on this thread
  // THEN the hook (decision, direct sends, copies into the queue) allocated nothing
  auto table = std::make_shared<FaultTable>(kSeed);
  UdpReceiver to26(user_port(kQueueDomain, 26));
  ASSERT_TRUE(to26.bound());
  eprosima::fastdds::rtps::LocatorList to;
  to.push_back(loopback(user_port(kQueueDomain, 26)));
  TransportUnderTest t(table, 4096, 4, to);
  ASSERT_TRUE(t.initialised);
  std::vector<std::uint8_t> buffer(128, 0);
  const auto send = [&] {
    eprosima::fastdds::rtps::Locators begin(to.begin());
    eprosima::fastdds::rtps::Locators end(to.end());
    return t.senders.front()->send(buffer.data(), 128, &begin, &end,
                                   std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
  };
  LinkFaultSpec direct;
  direct.loss_probability = 0.1;
  direct.duplicate_probability = 0.5;
  LinkFaultSpec queued = direct;
  queued.delay_ms = 1.0;
  queued.jitter_ms = 1.0;
  queued.reorder_probability = 0.1;
  queued.reorder_delay_ms = 2.0;
  std::string error;
  for (const LinkFaultSpec& spec : {direct, queued}) {
    ASSERT_TRUE(table->set_link(kSourceId, 26, spec, error)) << error;
    table->reset_stats();
    for (int k = 0; k < 100; ++k) send();  // warm-up: the new spec is read
    std::uint64_t allocations = 0;
    {
      flotilla::rt::ScopedAllocationCount scope;
      for (int k = 0; k < 2000; ++k) send();
      allocations = scope.counts().allocations;
    }
    EXPECT_EQ(allocations, 0u) << (spec.delay_ms > 0.0 ? "queued" : "direct");
    const LinkStats s = table->stats(kSourceId, 26);
    if (spec.delay_ms > 0.0) {
      EXPECT_GT(s.delayed, 1500u);
    } else {
      EXPECT_EQ(s.delayed, 0u);
      EXPECT_GT(s.duplicated, 800u);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the queue drain
  }
}

// ------------------------------------------------------------------------------------------------
// End to end: two real Fast DDS participants, NavState, faults set at run time
// ------------------------------------------------------------------------------------------------

using namespace eprosima::fastdds::dds;
namespace msg = flotilla::msg;

constexpr std::int32_t kWriterId = flotilla::dds::kFirstToolParticipantId;      // 20
constexpr std::int32_t kReaderId = flotilla::dds::kFirstToolParticipantId + 1;  // 21
constexpr std::size_t kMaxSamples = 4096;

// Takes every NavState on the reader's receive thread; counts copies per seq and latencies.
class Recorder : public DataReaderListener {
 public:
  Recorder() {
    copies_.assign(kMaxSamples, 0);
    latencies_ms_.reserve(kMaxSamples);
  }
  void on_data_available(DataReader* reader) override {
    msg::NavState sample;
    SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const double now_s = static_cast<double>(steady_ns()) * 1e-9;
      const std::lock_guard<std::mutex> lock(mutex_);
      last_receive_ns_ = steady_ns();
      if (sample.seq() < kMaxSamples) ++copies_[sample.seq()];
      latencies_ms_.push_back((now_s - sample.stamp_s()) * 1e3);
    }
  }
  void clear() {
    const std::lock_guard<std::mutex> lock(mutex_);
    copies_.assign(kMaxSamples, 0);
    latencies_ms_.clear();
  }
  // Distinct samples of seq first..last-1 received, and the largest copy count of one seq.
  std::size_t distinct(std::uint64_t first, std::uint64_t last, int* max_copies = nullptr) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::size_t n = 0;
    int most = 0;
    for (std::uint64_t k = first; k < last && k < kMaxSamples; ++k) {
      n += copies_[k] > 0 ? 1 : 0;
      most = std::max(most, copies_[k]);
    }
    if (max_copies) *max_copies = most;
    return n;
  }
  std::vector<double> latencies_ms() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return latencies_ms_;
  }
  std::int64_t last_receive_ns() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_receive_ns_;
  }

 private:
  std::mutex mutex_;
  std::vector<int> copies_;
  std::vector<double> latencies_ms_;
  std::int64_t last_receive_ns_ = 0;
};

class FaultTransportEndToEnd : public ::testing::Test {
 protected:
  // Participants 20 (writer) and 21 (reader) on `domain`, both through the fault transport.
  void start(std::uint32_t domain) {
    table_ = std::make_shared<FaultTable>(kSeed);
    std::string error;
    for (std::int32_t id : {kWriterId, kReaderId}) {
      flotilla::dds::ParticipantOptions options;
      options.domain_id = domain;
      options.transport = flotilla::dds::TransportMode::kBoth;  // the hook must force UDP only
      options.participant_id = id;
      options.name = "fault-test-" + std::to_string(id);
      ASSERT_TRUE(flotilla::dds::faults::enable_fault_injection(options, table_, error)) << error;
      DomainParticipant* p = flotilla::dds::make_participant(options, error);
      ASSERT_NE(p, nullptr) << error;
      (id == kWriterId ? writer_participant_ : reader_participant_) = p;
    }
    Topic* wt = flotilla::dds::make_topic<msg::NavStatePubSubType>(writer_participant_, flotilla::dds::kNavTopic);
    Topic* rt = flotilla::dds::make_topic<msg::NavStatePubSubType>(reader_participant_, flotilla::dds::kNavTopic);
    ASSERT_TRUE(wt && rt);
    Publisher* publisher =
        writer_participant_->create_publisher(flotilla::dds::publisher_qos(flotilla::dds::vessel_partition(1)));
    Subscriber* subscriber =
        reader_participant_->create_subscriber(flotilla::dds::subscriber_qos(flotilla::dds::kAnyVesselPartition));
    ASSERT_TRUE(publisher && subscriber);
    writer_ = publisher->create_datawriter(wt, flotilla::dds::state_writer_qos(false));  // best effort
    reader_ = subscriber->create_datareader(rt, flotilla::dds::state_reader_qos(false), &recorder_,
                                            StatusMask::data_available());
    ASSERT_TRUE(writer_ && reader_);
    // Discovery (not faulted yet): wait until both sides know each other. A reader drops data of
    // a writer it has not discovered yet, even though that writer already sends to it.
    const std::int64_t deadline_ns = steady_ns() + 10'000 * kMsToNs;
    PublicationMatchedStatus writer_status;
    SubscriptionMatchedStatus reader_status;
    while (steady_ns() < deadline_ns) {
      writer_->get_publication_matched_status(writer_status);
      reader_->get_subscription_matched_status(reader_status);
      if (writer_status.current_count > 0 && reader_status.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GT(writer_status.current_count, 0) << "the writer did not match the reader within 10 s";
    ASSERT_GT(reader_status.current_count, 0) << "the reader did not match the writer within 10 s";
  }

  void TearDown() override {
    flotilla::dds::destroy_participant(writer_participant_);
    flotilla::dds::destroy_participant(reader_participant_);
  }

  void set_fault(const LinkFaultSpec& spec) {
    std::string error;
    ASSERT_TRUE(table_->set_link(kWriterId, kReaderId, spec, error)) << error;
    table_->reset_stats();
  }

  // Writes samples seq first..last-1, `period_ms` apart, stamped with the monotonic clock; then
  // waits until nothing has arrived for `quiet_ms`.
  void write(std::uint64_t first, std::uint64_t last, int period_ms = 1, int quiet_ms = 300) {
    msg::NavState sample;
    sample.vessel_id(1);
    for (std::uint64_t k = first; k < last; ++k) {
      sample.seq(k);
      sample.stamp_s(static_cast<double>(steady_ns()) * 1e-9);
      ASSERT_TRUE(writer_->write(&sample));
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    }
    const std::int64_t written_ns = steady_ns();
    while (true) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::int64_t last_ns = std::max(recorder_.last_receive_ns(), written_ns);
      if (steady_ns() - last_ns > quiet_ms * kMsToNs) break;
    }
  }

  LinkStats link_stats() const { return table_->stats(kWriterId, kReaderId); }

  std::shared_ptr<FaultTable> table_;
  DomainParticipant* writer_participant_ = nullptr;
  DomainParticipant* reader_participant_ = nullptr;
  DataWriter* writer_ = nullptr;
  DataReader* reader_ = nullptr;
  Recorder recorder_;
};

TEST_F(FaultTransportEndToEnd, ThirtyPercentLoss) {
  // GIVEN 30% random loss on 20 -> 21 WHEN 2000 samples are written 1 ms apart THEN the reader
  // gets 0.70 +- 0.05 of them (binomial standard error 0.010; the margin also absorbs the loss of
  // discovery messages sharing the link's random stream), and the link's own drop rate is 0.30 +- 0.05
  constexpr std::uint64_t kSamples = 2000;
  constexpr double kTolerance = 0.05;
  start(150);
  LinkFaultSpec spec;
  spec.loss_probability = 0.3;
  set_fault(spec);
  write(0, kSamples);
  const double received = static_cast<double>(recorder_.distinct(0, kSamples)) / kSamples;
  const LinkStats s = link_stats();
  std::printf("30%% loss: received %.3f of %llu; link offered %llu dropped %llu sent %llu\n", received,
              static_cast<unsigned long long>(kSamples), static_cast<unsigned long long>(s.offered),
              static_cast<unsigned long long>(s.dropped), static_cast<unsigned long long>(s.sent));
  EXPECT_NEAR(received, 0.7, kTolerance);
  ASSERT_GE(s.offered, kSamples);
  EXPECT_NEAR(static_cast<double>(s.dropped) / static_cast<double>(s.offered), 0.3, kTolerance);
}

TEST_F(FaultTransportEndToEnd, PartitionThenHeal) {
  // GIVEN 20 -> 21 partitioned WHEN 300 samples are written THEN none arrives; WHEN the partition
  // is lifted and 300 more are written THEN they arrive again (the link was not broken for good)
  start(151);
  LinkFaultSpec spec;
  spec.partition = true;
  set_fault(spec);
  write(0, 300);
  EXPECT_EQ(recorder_.distinct(0, 300), 0u);
  EXPECT_GE(link_stats().dropped, 300u);
  table_->clear_link(kWriterId, kReaderId);
  write(300, 600);
  const std::size_t healed = recorder_.distinct(300, 600);
  std::printf("partition: 0 of 300 received; after healing %zu of 300\n", healed);
  EXPECT_GT(healed, 240u);
}

TEST_F(FaultTransportEndToEnd, TwentyMillisecondDelay) {
  // GIVEN 20 ms delay on 20 -> 21 WHEN 300 samples are written 2 ms apart THEN every one-way
  // latency (stamp in the sample to the reader's take, one monotonic clock) is >= 20 ms and the
  // median is below 60 ms (generous: the delay queue and the reader thread on a loaded 2-core box)
  constexpr double kDelayMs = 20.0;
  constexpr double kMedianBoundMs = 60.0;
  start(152);
  LinkFaultSpec spec;
  spec.delay_ms = kDelayMs;
  set_fault(spec);
  write(0, 300, 2);
  std::vector<double> latencies = recorder_.latencies_ms();
  ASSERT_GT(latencies.size(), 240u);
  std::sort(latencies.begin(), latencies.end());
  const double median = latencies[latencies.size() / 2];
  std::printf("20 ms delay: %zu samples, latency min %.2f median %.2f max %.2f ms\n", latencies.size(),
              latencies.front(), median, latencies.back());
  EXPECT_GE(latencies.front(), kDelayMs);
  EXPECT_GE(median, kDelayMs);
  EXPECT_LT(median, kMedianBoundMs);
  EXPECT_GE(link_stats().delayed, 300u);
}

TEST_F(FaultTransportEndToEnd, FiftyPercentDuplication) {
  // GIVEN 50% duplication on 20 -> 21 WHEN 1000 samples are written THEN the transport sent about
  // half of the messages twice (its own counters: 0.50 +- 0.06), yet the reader took no sample more
  // than once: DDS discards an RTPS sequence number it has already seen from that writer, so
  // duplicates are visible only at the transport, never to the application.
  constexpr std::uint64_t kSamples = 1000;
  start(153);
  LinkFaultSpec spec;
  spec.duplicate_probability = 0.5;
  set_fault(spec);
  write(0, kSamples);
  int max_copies = 0;
  const std::size_t received = recorder_.distinct(0, kSamples, &max_copies);
  const LinkStats s = link_stats();
  std::printf("50%% duplication: received %zu of %llu, max copies %d; link offered %llu duplicated %llu sent %llu\n",
              received, static_cast<unsigned long long>(kSamples), max_copies,
              static_cast<unsigned long long>(s.offered), static_cast<unsigned long long>(s.duplicated),
              static_cast<unsigned long long>(s.sent));
  EXPECT_GT(received, kSamples * 9 / 10);
  EXPECT_EQ(max_copies, 1);
  ASSERT_GE(s.offered, kSamples);
  EXPECT_NEAR(static_cast<double>(s.duplicated) / static_cast<double>(s.offered), 0.5, 0.06);
  // Nothing lost or delayed: every offered message sent once, plus its duplicate (+-2 for the
  // discovery messages in flight when the counters were reset).
  EXPECT_NEAR(static_cast<double>(s.sent), static_cast<double>(s.offered + s.duplicated), 2.0);
}

TEST(FaultTransportEndToEndSetup, RefusesFaultsWithoutParticipantId) {
  flotilla::dds::ParticipantOptions options;
  options.domain_id = 154;
  std::string error;
  EXPECT_FALSE(flotilla::dds::faults::enable_fault_injection(options, std::make_shared<FaultTable>(kSeed), error));
  EXPECT_FALSE(options.wrap_udp);
  EXPECT_NE(error.find("participant id"), std::string::npos) << error;
}

}  // namespace
