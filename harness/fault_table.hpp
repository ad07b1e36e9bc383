// The faults of every directed link between DDS participants of one domain, and what each link
// did. Shared by the fault-injecting transports of the participants (one per participant, see
// fault_transport.hpp) and whoever changes the faults at run time (a test, a fault timeline).
// Pure: no Fast DDS. Thread-safe: set and read from any thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "common/fleet_capacity.hpp"
#include "harness/link_faults.hpp"

namespace flotilla::dds::faults {

// Participant ids 0..kFaultTableIds-1 (Flotilla uses 0..kMaxParticipants-1, see participant.hpp).
inline constexpr std::int32_t kFaultTableIds = static_cast<std::int32_t>(::flotilla::kMaxParticipants);

// What one directed link did since the last reset_stats(). Each field is read on its own, so a
// snapshot taken while messages flow is not one consistent cut.
struct LinkStats {
  std::uint64_t offered = 0;         // messages the source's DDS handed to the link
  std::uint64_t sent = 0;            // copies handed to the socket (now or from the queue; duplicates too)
  std::uint64_t dropped = 0;         // messages lost to a fault (partition, random or bursty loss)
  std::uint64_t delayed = 0;         // messages with at least one copy through the delay queue
  std::uint64_t duplicated = 0;      // messages sent twice
  std::uint64_t reordered = 0;       // messages held back by reorder_delay_ms
  std::uint64_t queue_overflow = 0;  // copies lost because the delay queue was full or too small
  std::uint64_t send_errors = 0;     // copies the socket refused
};

enum class LinkCounter : std::uint8_t {
  kOffered,
  kSent,
  kDropped,
  kDelayed,
  kDuplicated,
  kReordered,
  kQueueOverflow,
  kSendErrors,
  kCount,
};

class FaultTable {
 public:
  // `seed`: the run seed; every link's random stream is derived from it and the two ids.
  explicit FaultTable(std::uint64_t seed = 1) noexcept;
  FaultTable(const FaultTable&) = delete;
  FaultTable& operator=(const FaultTable&) = delete;

  std::uint64_t seed() const noexcept { return seed_; }
  static bool valid_id(std::int32_t id) noexcept { return id >= 0 && id < kFaultTableIds; }

  // Sets the faults of source -> destination, effective for the next message on that link.
  // False, with the reason in `error`, on an id outside 0..kFaultTableIds-1 or a spec out of range
  // (the link keeps its previous spec).
  bool set_link(std::int32_t source_id, std::int32_t destination_id, const LinkFaultSpec& spec, std::string& error);
  bool set_link_both_ways(std::int32_t a_id, std::int32_t b_id, const LinkFaultSpec& spec, std::string& error);
  void clear_link(std::int32_t source_id, std::int32_t destination_id);  // back to no fault
  void clear_all();

  // The spec in force (a default, inactive spec for an invalid id).
  LinkFaultSpec link(std::int32_t source_id, std::int32_t destination_id) const;
  LinkStats stats(std::int32_t source_id, std::int32_t destination_id) const noexcept;  // zeros for an invalid id
  void reset_stats() noexcept;

  // For the transports, on the writers' threads. Ids must be valid (checked by the caller).
  // version() changes whenever the link's spec is set or cleared; it is 0 before the first set.
  std::uint64_t version(std::int32_t source_id, std::int32_t destination_id) const noexcept {
    return versions_[index(source_id, destination_id)].load(std::memory_order_acquire);
  }
  // Copies the spec and returns the version that goes with it (takes the table's short mutex).
  std::uint64_t read(std::int32_t source_id, std::int32_t destination_id, LinkFaultSpec& out) const;
  void count(std::int32_t source_id, std::int32_t destination_id, LinkCounter counter,
             std::uint64_t n = 1) noexcept {
    counters_[index(source_id, destination_id)][static_cast<std::size_t>(counter)].fetch_add(
        n, std::memory_order_relaxed);
  }

 private:
  static constexpr std::size_t kLinks = static_cast<std::size_t>(kFaultTableIds) * kFaultTableIds;
  static std::size_t index(std::int32_t source_id, std::int32_t destination_id) noexcept {
    return static_cast<std::size_t>(source_id) * kFaultTableIds + static_cast<std::size_t>(destination_id);
  }
  void store(std::size_t link, const LinkFaultSpec& spec);  // caller holds mutex_

  const std::uint64_t seed_;
  mutable std::mutex mutex_;
  std::uint64_t last_version_ = 0;
  std::array<LinkFaultSpec, kLinks> specs_{};
  std::array<std::atomic<std::uint64_t>, kLinks> versions_{};
  std::array<std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(LinkCounter::kCount)>, kLinks>
      counters_{};
};

}  // namespace flotilla::dds::faults
