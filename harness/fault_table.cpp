#include "harness/fault_table.hpp"

namespace flotilla::dds::faults {

FaultTable::FaultTable(std::uint64_t seed) noexcept : seed_(seed) {}

void FaultTable::store(std::size_t link, const LinkFaultSpec& spec) {
  specs_[link] = spec;
  versions_[link].store(++last_version_, std::memory_order_release);
}

bool FaultTable::set_link(std::int32_t source_id, std::int32_t destination_id, const LinkFaultSpec& spec,
                          std::string& error) {
  if (!valid_id(source_id) || !valid_id(destination_id)) {
    error = "link " + std::to_string(source_id) + " -> " + std::to_string(destination_id) +
            ": participant ids must be 0.." + std::to_string(kFaultTableIds - 1);
    return false;
  }
  if (!validate(spec, error)) {
    error = "link " + std::to_string(source_id) + " -> " + std::to_string(destination_id) + ": " + error;
    return false;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  store(index(source_id, destination_id), spec);
  return true;
}

bool FaultTable::set_link_both_ways(std::int32_t a_id, std::int32_t b_id, const LinkFaultSpec& spec,
                                    std::string& error) {
  // set_link's checks fill `error`; once they pass, both directions change under one lock.
  if (!valid_id(a_id) || !valid_id(b_id) || !validate(spec, error)) return set_link(a_id, b_id, spec, error);
  const std::lock_guard<std::mutex> lock(mutex_);
  store(index(a_id, b_id), spec);
  store(index(b_id, a_id), spec);
  return true;
}

void FaultTable::clear_link(std::int32_t source_id, std::int32_t destination_id) {
  if (!valid_id(source_id) || !valid_id(destination_id)) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  store(index(source_id, destination_id), LinkFaultSpec{});
}

void FaultTable::clear_all() {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t link = 0; link < kLinks; ++link) {
    if (specs_[link].active()) store(link, LinkFaultSpec{});
  }
}

LinkFaultSpec FaultTable::link(std::int32_t source_id, std::int32_t destination_id) const {
  if (!valid_id(source_id) || !valid_id(destination_id)) return LinkFaultSpec{};
  const std::lock_guard<std::mutex> lock(mutex_);
  return specs_[index(source_id, destination_id)];
}

std::uint64_t FaultTable::read(std::int32_t source_id, std::int32_t destination_id, LinkFaultSpec& out) const {
  const std::size_t link = index(source_id, destination_id);
  const std::lock_guard<std::mutex> lock(mutex_);
  out = specs_[link];
  return versions_[link].load(std::memory_order_relaxed);
}

LinkStats FaultTable::stats(std::int32_t source_id, std::int32_t destination_id) const noexcept {
  LinkStats s;
  if (!valid_id(source_id) || !valid_id(destination_id)) return s;
  const auto& c = counters_[index(source_id, destination_id)];
  const auto get = [&c](LinkCounter counter) {
    return c[static_cast<std::size_t>(counter)].load(std::memory_order_relaxed);
  };
  s.offered = get(LinkCounter::kOffered);
  s.sent = get(LinkCounter::kSent);
  s.dropped = get(LinkCounter::kDropped);
  s.delayed = get(LinkCounter::kDelayed);
  s.duplicated = get(LinkCounter::kDuplicated);
  s.reordered = get(LinkCounter::kReordered);
  s.queue_overflow = get(LinkCounter::kQueueOverflow);
  s.send_errors = get(LinkCounter::kSendErrors);
  return s;
}

void FaultTable::reset_stats() noexcept {
  for (auto& link : counters_) {
    for (auto& counter : link) counter.store(0, std::memory_order_relaxed);
  }
}

}  // namespace flotilla::dds::faults
