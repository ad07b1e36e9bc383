// The fault model of one directed network link (source participant -> destination participant):
// what happens to one message. Pure: no transport, no clock, no allocation per message; seeded,
// so that the same seed and the same sequence of calls give the same decisions.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>

namespace flotilla::dds::faults {

// Every field says its unit and valid range; validate() checks them once, when a spec is set.
// Effects are applied in this order: partition, then random loss, then bursty loss (a message is
// lost if any of them says so), then delay, reorder hold-back and duplication of what survives.
struct LinkFaultSpec {
  bool partition = false;          // drop every message of the link
  double loss_probability = 0.0;   // [0, 1] independent loss per message

  // Gilbert-Elliott bursty loss: a two-state Markov chain (good, bad) stepped once per message.
  // The loss of a message is drawn with the loss probability of the state the chain is in; then
  // the chain moves. Stationary P(bad) = p_good_to_bad / (p_good_to_bad + p_bad_to_good); the mean
  // run of consecutive messages in the bad state is 1 / p_bad_to_good messages.
  bool gilbert_elliott = false;
  double p_good_to_bad = 0.0;      // [0, 1] per message
  double p_bad_to_good = 1.0;      // (0, 1] per message (0 would be a permanent partition)
  double loss_in_good = 0.0;       // [0, 1]
  double loss_in_bad = 1.0;        // [0, 1]

  // One-way delay added to every surviving copy: uniform in [delay_ms - jitter_ms, delay_ms +
  // jitter_ms] (so mean delay_ms, standard deviation jitter_ms / sqrt(3)). Jitter alone reorders
  // messages that are closer together than the jitter, as a real network with jitter would.
  double delay_ms = 0.0;           // [0, 10000]
  double jitter_ms = 0.0;          // [0, delay_ms]

  // A reordered message is held back by reorder_delay_ms on top of its delay, so that messages
  // sent after it overtake it.
  double reorder_probability = 0.0;  // [0, 1]
  double reorder_delay_ms = 0.0;     // [0, 10000]; > 0 when reorder_probability > 0

  // A duplicated message is delivered twice; the second copy takes its own draw of the delay (so
  // with jitter the two copies may arrive in either order) and is never held back for reordering.
  double duplicate_probability = 0.0;  // [0, 1]

  // True if the spec changes anything at all (a link with an inactive spec is passed through).
  bool active() const noexcept;
};

// False, with the field, its value and the allowed range in `error`, on a spec out of range.
bool validate(const LinkFaultSpec& spec, std::string& error);

enum class LossCause : std::uint8_t { kNone, kPartition, kRandom, kBurst };

// What to do with one message: copies == 0 means drop it; otherwise send `copies` copies, copy k
// at release_ns[k] (equal to now_ns when that copy is not delayed).
struct LinkDecision {
  static constexpr std::size_t kMaxCopies = 2;
  std::uint8_t copies = 1;
  LossCause loss = LossCause::kNone;
  bool delayed = false;     // at least one copy is released later than now_ns
  bool duplicated = false;  // copies == 2
  bool reordered = false;   // the first copy is held back by reorder_delay_ms
  std::array<std::int64_t, kMaxCopies> release_ns{};
};

class LinkFaultModel {
 public:
  explicit LinkFaultModel(std::uint64_t seed = 1) noexcept;

  // The spec must have passed validate() (an invalid one is a programmer error: aborts). Resets
  // the Gilbert-Elliott chain to the good state; the random stream continues.
  void configure(const LinkFaultSpec& spec) noexcept;
  void reseed(std::uint64_t seed) noexcept;
  const LinkFaultSpec& spec() const noexcept { return spec_; }
  bool in_bad_state() const noexcept { return bad_; }

  // The decision for one message handed to the link at now_ns (any monotonic time base).
  // Random numbers are drawn only for the effects that are on, in a fixed order.
  LinkDecision decide(std::int64_t now_ns) noexcept;

 private:
  double uniform() noexcept;  // [0, 1), 53 random bits: the same on every platform
  std::int64_t draw_delay_ns() noexcept;

  LinkFaultSpec spec_{};
  std::mt19937_64 rng_;
  bool bad_ = false;
};

// A well-mixed 64-bit seed for the link source -> destination derived from one run seed
// (splitmix64), so that every link has its own independent, repeatable stream.
std::uint64_t link_seed(std::uint64_t run_seed, std::int32_t source_id, std::int32_t destination_id) noexcept;

}  // namespace flotilla::dds::faults
