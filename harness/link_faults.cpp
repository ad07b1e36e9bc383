#include "harness/link_faults.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace flotilla::dds::faults {
namespace {

constexpr double kMaxDelayMs = 10000.0;

// Always-on invariant check: file:line, then abort.
void require(bool condition, const char* what, const char* file, int line) noexcept {
  if (condition) return;
  std::fprintf(stderr, "%s:%d: invariant broken: %s\n", file, line, what);
  std::abort();
}
#define FLOTILLA_FAULTS_REQUIRE(cond) require((cond), #cond, __FILE__, __LINE__)

bool in_range(double value, double low, double high) { return std::isfinite(value) && value >= low && value <= high; }

bool check(bool ok, const char* field, double value, const char* range, std::string& error) {
  if (ok) return true;
  error = std::string("link fault ") + field + " = " + std::to_string(value) + " is outside " + range;
  return false;
}

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

bool LinkFaultSpec::active() const noexcept {
  return partition || loss_probability > 0.0 || (gilbert_elliott && (loss_in_good > 0.0 || loss_in_bad > 0.0)) ||
         delay_ms > 0.0 || jitter_ms > 0.0 || reorder_probability > 0.0 || duplicate_probability > 0.0;
}

bool validate(const LinkFaultSpec& s, std::string& error) {
  return check(in_range(s.loss_probability, 0.0, 1.0), "loss_probability", s.loss_probability, "[0, 1]", error) &&
         check(in_range(s.p_good_to_bad, 0.0, 1.0), "p_good_to_bad", s.p_good_to_bad, "[0, 1]", error) &&
         check(in_range(s.p_bad_to_good, 0.0, 1.0) && s.p_bad_to_good > 0.0, "p_bad_to_good", s.p_bad_to_good,
               "(0, 1]", error) &&
         check(in_range(s.loss_in_good, 0.0, 1.0), "loss_in_good", s.loss_in_good, "[0, 1]", error) &&
         check(in_range(s.loss_in_bad, 0.0, 1.0), "loss_in_bad", s.loss_in_bad, "[0, 1]", error) &&
         check(in_range(s.delay_ms, 0.0, kMaxDelayMs), "delay_ms", s.delay_ms, "[0, 10000] ms", error) &&
         check(in_range(s.jitter_ms, 0.0, s.delay_ms), "jitter_ms", s.jitter_ms, "[0, delay_ms] ms", error) &&
         check(in_range(s.reorder_probability, 0.0, 1.0), "reorder_probability", s.reorder_probability, "[0, 1]",
               error) &&
         check(in_range(s.reorder_delay_ms, 0.0, kMaxDelayMs), "reorder_delay_ms", s.reorder_delay_ms,
               "[0, 10000] ms", error) &&
         check(s.reorder_probability == 0.0 || s.reorder_delay_ms > 0.0, "reorder_delay_ms", s.reorder_delay_ms,
               "(0, 10000] ms when reorder_probability > 0", error) &&
         check(in_range(s.duplicate_probability, 0.0, 1.0), "duplicate_probability", s.duplicate_probability,
               "[0, 1]", error);
}

LinkFaultModel::LinkFaultModel(std::uint64_t seed) noexcept : rng_(seed) {}

void LinkFaultModel::configure(const LinkFaultSpec& spec) noexcept {
  std::string error;  // only filled (allocates) when the spec is invalid, and then we abort
  FLOTILLA_FAULTS_REQUIRE(validate(spec, error));
  spec_ = spec;
  bad_ = false;
}

void LinkFaultModel::reseed(std::uint64_t seed) noexcept {
  rng_.seed(seed);
  bad_ = false;
}

double LinkFaultModel::uniform() noexcept {
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

std::int64_t LinkFaultModel::draw_delay_ns() noexcept {
  double ms = spec_.delay_ms;
  if (spec_.jitter_ms > 0.0) ms += (2.0 * uniform() - 1.0) * spec_.jitter_ms;
  return ms > 0.0 ? ms_to_ns(ms) : 0;
}

LinkDecision LinkFaultModel::decide(std::int64_t now_ns) noexcept {
  LinkDecision d;
  d.release_ns[0] = now_ns;
  d.release_ns[1] = now_ns;
  if (spec_.partition) {
    d.copies = 0;
    d.loss = LossCause::kPartition;
    return d;
  }
  if (spec_.loss_probability > 0.0 && uniform() < spec_.loss_probability) {
    d.copies = 0;
    d.loss = LossCause::kRandom;
  }
  if (spec_.gilbert_elliott) {
    // The chain steps on every message, also on one already lost at random, so that the burst
    // structure does not depend on the independent loss.
    const double loss = bad_ ? spec_.loss_in_bad : spec_.loss_in_good;
    const bool lost = loss > 0.0 && uniform() < loss;
    if (lost && d.copies != 0) {
      d.copies = 0;
      d.loss = LossCause::kBurst;
    }
    const double move = bad_ ? spec_.p_bad_to_good : spec_.p_good_to_bad;
    if (move > 0.0 && uniform() < move) bad_ = !bad_;
  }
  if (d.copies == 0) return d;

  const std::int64_t first_delay_ns = draw_delay_ns();
  std::int64_t hold_ns = 0;
  if (spec_.reorder_probability > 0.0 && uniform() < spec_.reorder_probability) {
    d.reordered = true;
    hold_ns = ms_to_ns(spec_.reorder_delay_ms);
  }
  d.release_ns[0] = now_ns + first_delay_ns + hold_ns;
  if (spec_.duplicate_probability > 0.0 && uniform() < spec_.duplicate_probability) {
    d.copies = 2;
    d.duplicated = true;
    d.release_ns[1] = now_ns + draw_delay_ns();
  }
  d.delayed = d.release_ns[0] > now_ns || (d.copies == 2 && d.release_ns[1] > now_ns);
  return d;
}

std::uint64_t link_seed(std::uint64_t run_seed, std::int32_t source_id, std::int32_t destination_id) noexcept {
  const std::uint64_t link = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(source_id)) << 32) |
                             static_cast<std::uint32_t>(destination_id);
  return splitmix64(splitmix64(run_seed) ^ link);
}

}  // namespace flotilla::dds::faults
