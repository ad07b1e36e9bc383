#include "harness/fault_transport.hpp"

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/rtps/common/PortParameters.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>


namespace flotilla::dds::faults {
namespace {

using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::LocatorsIterator;
using eprosima::fastrtps::rtps::octet;
using eprosima::fastrtps::rtps::SenderResource;

static_assert(static_cast<std::int32_t>(kMaxParticipants) <= kFaultTableIds,
              "the fault table must cover every participant id of Flotilla");

// How long the queue thread lets a delayed send block in the socket.
constexpr auto kQueueSendTimeout = std::chrono::milliseconds(100);

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A range of exactly one locator, for handing one destination of a multi-destination send to
// the UDP transport. Fast DDS's LocatorsIterator has no virtual destructor (its own adapters
// neither); instances live on the stack and are never deleted through the base, so the warning
// is silenced for this class alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class OneLocator final : public LocatorsIterator {
 public:
  explicit OneLocator(const Locator_t* locator) noexcept : locator_(locator) {}

  LocatorsIterator& operator++() override {
    locator_ = nullptr;
    return *this;
  }
  bool operator==(const LocatorsIterator& other) const override {
    return locator_ == static_cast<const OneLocator&>(other).locator_;  // only ever compared to one of ours
  }
  bool operator!=(const LocatorsIterator& other) const override { return !(*this == other); }
  const Locator_t& operator*() const override { return *locator_; }

 private:
  const Locator_t* locator_;
};
#pragma GCC diagnostic pop

bool send_one(SenderResource& sender, const octet* buffer, std::uint32_t size, const Locator_t& destination,
              const std::chrono::steady_clock::time_point& timeout) {
  OneLocator begin(&destination);
  OneLocator end(nullptr);
  return sender.send(buffer, size, &begin, &end, timeout);
}

void require(bool condition, const char* what, const char* file, int line) noexcept {
  if (condition) return;
  std::fprintf(stderr, "%s:%d: invariant broken: %s\n", file, line, what);
  std::abort();
}
#define FLOTILLA_FAULTS_REQUIRE(cond) require((cond), #cond, __FILE__, __LINE__)

}  // namespace

bool decode_rtps_unicast_port(std::uint32_t port, RtpsPort& out) noexcept {
  static const eprosima::fastrtps::rtps::PortParameters params;
  if (port < params.portBase) return false;
  const std::uint32_t relative = port - params.portBase;
  const std::uint32_t offset = relative % params.domainIDGain;
  if (offset < params.offsetd1) return false;  // multicast (d0, d2)
  const std::uint32_t from_d1 = offset - params.offsetd1;
  out.domain_id = relative / params.domainIDGain;
  out.participant_id = static_cast<std::int32_t>(from_d1 / params.participantIDGain);
  // d3 = d1 + 1 with a participant gain of 2: even distance from d1 is metatraffic, odd user data.
  out.metatraffic = (from_d1 % params.participantIDGain) == 0;
  return true;
}

FaultInjectionTransportDescriptor::FaultInjectionTransportDescriptor(
    std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp, std::shared_ptr<FaultTable> table,
    std::int32_t local_participant_id_in)
    : ChainingTransportDescriptor(std::move(udp)),
      faults(std::move(table)),
      local_participant_id(local_participant_id_in),
      seed(faults ? faults->seed() : 1) {}

eprosima::fastdds::rtps::TransportInterface* FaultInjectionTransportDescriptor::create_transport() const {
  if (!faults || !FaultTable::valid_id(local_participant_id)) return nullptr;  // DDS reports the failure
  return new FaultInjectionTransport(*this);
}

FaultInjectionTransport::FaultInjectionTransport(const FaultInjectionTransportDescriptor& descriptor)
    : ChainingTransport(descriptor),
      descriptor_(descriptor),
      table_(*descriptor.faults),
      source_id_(descriptor.local_participant_id) {
  FLOTILLA_FAULTS_REQUIRE(FaultTable::valid_id(source_id_));
  for (std::int32_t destination = 0; destination < kFaultTableIds; ++destination) {
    links_[static_cast<std::size_t>(destination)].model.reseed(
        link_seed(descriptor_.seed, source_id_, destination));
  }
  // All memory of the queue, once: no allocation per message afterwards.
  const std::size_t small = descriptor_.small_slots;
  const std::size_t large = descriptor_.large_slots;
  storage_.reset(new octet[small * kSmallSlotBytes + large * kLargeSlotBytes]);
  slots_.resize(small + large);
  free_small_.reserve(small);
  free_large_.reserve(large);
  heap_.reserve(small + large);
  octet* next = storage_.get();
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    Slot& slot = slots_[k];
    slot.capacity = k < small ? kSmallSlotBytes : kLargeSlotBytes;
    slot.data = next;
    next += slot.capacity;
  }
  // Stacks: pushed in reverse so that low indices are used first.
  for (std::size_t k = small; k-- > 0;) free_small_.push_back(static_cast<std::uint32_t>(k));
  for (std::size_t k = small + large; k-- > small;) free_large_.push_back(static_cast<std::uint32_t>(k));
}

FaultInjectionTransport::~FaultInjectionTransport() {
  shutdown();
  queue_senders_.clear();  // closes the queue's socket while its UDP transport still exists
  queue_transport_.reset();
}

bool FaultInjectionTransport::init(const eprosima::fastrtps::rtps::PropertyPolicy* properties) {
  if (!ChainingTransport::init(properties)) return false;
  // The queue sends through a UDPv4 transport of its own, configured as the participant's: the
  // participant's transport opens its output sockets only on the first OpenOutputChannel call
  // (later ones just return true), so it must not be opened here.
  queue_transport_.reset(descriptor_.low_level_descriptor->create_transport());
  if (!queue_transport_ || !queue_transport_->init(properties)) return false;
  Locator_t any_loopback;
  any_loopback.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(any_loopback, 127, 0, 0, 1);
  any_loopback.port = 7400;  // any unicast port: UDPv4 opens one socket per allowed interface
  if (!queue_transport_->OpenOutputChannel(queue_senders_, any_loopback) || queue_senders_.empty()) {
    return false;
  }
  queue_thread_ = std::thread([this] { serve_queue(); });
  pthread_setname_np(queue_thread_.native_handle(), "dds-fault-queue");
  return true;
}

void FaultInjectionTransport::shutdown() {
  {
    const std::lock_guard<std::mutex> lock(queue_mutex_);
    if (stop_) return;  // DDS's shutdown, then the destructor's
    stop_ = true;
  }
  queue_wake_.notify_all();
  if (queue_thread_.joinable()) queue_thread_.join();
  if (queue_transport_) queue_transport_->shutdown();
  low_level_transport_->shutdown();
}

void FaultInjectionTransport::receive(eprosima::fastdds::rtps::TransportReceiverInterface* next_receiver,
                                      const octet* receive_buffer, std::uint32_t receive_buffer_size,
                                      const Locator_t& local_locator, const Locator_t& remote_locator) {
  next_receiver->OnDataReceived(receive_buffer, receive_buffer_size, local_locator, remote_locator);
}

bool FaultInjectionTransport::send(SenderResource* low_sender_resource, const octet* send_buffer,
                                   std::uint32_t send_buffer_size, LocatorsIterator* destination_locators_begin,
                                   LocatorsIterator* destination_locators_end,
                                   const std::chrono::steady_clock::time_point& timeout) {
  // One call may name several destinations (one per matched reader locator): each is its own link.
  // The iterators are the caller's copies, advanced here as the UDP transport itself would.
  const std::int64_t now_ns = steady_now_ns();
  bool ok = true;
  LocatorsIterator& it = *destination_locators_begin;
  while (it != *destination_locators_end) {
    const Locator_t& destination = *it;
    if (IsLocatorSupported(destination)) {
      ok = send_to_one(low_sender_resource, send_buffer, send_buffer_size, destination, now_ns, timeout) && ok;
    }
    ++it;
  }
  return ok;
}

bool FaultInjectionTransport::send_to_one(SenderResource* low_sender_resource, const octet* buffer,
                                          std::uint32_t size, const Locator_t& destination, std::int64_t now_ns,
                                          const std::chrono::steady_clock::time_point& timeout) {
  RtpsPort port;
  if (!decode_rtps_unicast_port(destination.port, port) || !FaultTable::valid_id(port.participant_id)) {
    return send_one(*low_sender_resource, buffer, size, destination, timeout);  // not a link of the table
  }
  const std::int32_t destination_id = port.participant_id;
  table_.count(source_id_, destination_id, LinkCounter::kOffered);

  LinkDecision decision;
  {
    const std::lock_guard<std::mutex> lock(links_mutex_);
    Link& link = links_[static_cast<std::size_t>(destination_id)];
    if (table_.version(source_id_, destination_id) != link.version) {
      LinkFaultSpec spec;
      link.version = table_.read(source_id_, destination_id, spec);
      link.model.configure(spec);
      link.active = spec.active();
    }
    if (link.active) {
      decision = link.model.decide(now_ns);
    } else {
      decision.release_ns[0] = now_ns;  // pass through: one copy, now
    }
  }

  if (decision.copies == 0) {
    table_.count(source_id_, destination_id, LinkCounter::kDropped);
    return true;  // as if sent: a lost datagram is not a send error
  }
  if (decision.delayed) table_.count(source_id_, destination_id, LinkCounter::kDelayed);
  if (decision.duplicated) table_.count(source_id_, destination_id, LinkCounter::kDuplicated);
  if (decision.reordered) table_.count(source_id_, destination_id, LinkCounter::kReordered);

  bool ok = true;
  for (std::size_t k = 0; k < decision.copies; ++k) {
    if (decision.release_ns[k] > now_ns) {
      enqueue(buffer, size, destination, destination_id, decision.release_ns[k]);
    } else if (send_one(*low_sender_resource, buffer, size, destination, timeout)) {
      table_.count(source_id_, destination_id, LinkCounter::kSent);
    } else {
      table_.count(source_id_, destination_id, LinkCounter::kSendErrors);
      ok = false;
    }
  }
  return ok;
}

bool FaultInjectionTransport::later(std::uint32_t a, std::uint32_t b) const noexcept {
  const Slot& x = slots_[a];
  const Slot& y = slots_[b];
  return x.release_ns != y.release_ns ? x.release_ns > y.release_ns : x.order > y.order;
}

void FaultInjectionTransport::enqueue(const octet* buffer, std::uint32_t size, const Locator_t& destination,
                                      std::int32_t destination_id, std::int64_t release_ns) {
  bool earliest = false;
  {
    const std::lock_guard<std::mutex> lock(queue_mutex_);
    std::vector<std::uint32_t>* pool = nullptr;
    if (size <= kSmallSlotBytes && !free_small_.empty()) pool = &free_small_;
    else if (size <= kLargeSlotBytes && !free_large_.empty()) pool = &free_large_;
    if (pool == nullptr || stop_) {
      table_.count(source_id_, destination_id, LinkCounter::kQueueOverflow);
      return;
    }
    const std::uint32_t index = pool->back();
    pool->pop_back();
    Slot& slot = slots_[index];
    std::memcpy(slot.data, buffer, size);
    slot.size = size;
    slot.destination = destination;
    slot.destination_id = destination_id;
    slot.release_ns = release_ns;
    slot.order = next_order_++;
    heap_.push_back(index);  // within the reserved capacity: never reallocates
    std::push_heap(heap_.begin(), heap_.end(), [this](std::uint32_t a, std::uint32_t b) { return later(a, b); });
    earliest = heap_.front() == index;
  }
  if (earliest) queue_wake_.notify_one();  // the thread sleeps until the earliest release
}

void FaultInjectionTransport::serve_queue() {
  const auto heap_order = [this](std::uint32_t a, std::uint32_t b) { return later(a, b); };
  std::unique_lock<std::mutex> lock(queue_mutex_);
  while (!stop_) {
    if (heap_.empty()) {
      queue_wake_.wait(lock);
      continue;
    }
    const std::int64_t release_ns = slots_[heap_.front()].release_ns;
    if (release_ns > steady_now_ns()) {
      queue_wake_.wait_until(lock, std::chrono::steady_clock::time_point(std::chrono::nanoseconds(release_ns)));
      continue;
    }
    std::pop_heap(heap_.begin(), heap_.end(), heap_order);
    const std::uint32_t index = heap_.back();
    heap_.pop_back();
    // The slot belongs to no list while it is sent, so the lock can go meanwhile.
    lock.unlock();
    const Slot& slot = slots_[index];
    // Registers the destination with the queue's transport (Fast DDS's traffic statistics insist
    // on every destination having been opened); a no-op but for a list search after the first time.
    bool sent = queue_transport_->OpenOutputChannel(queue_senders_, slot.destination);
    const auto timeout = std::chrono::steady_clock::now() + kQueueSendTimeout;
    for (auto& sender : queue_senders_) {
      sent = send_one(*sender, slot.data, slot.size, slot.destination, timeout) && sent;
    }
    table_.count(source_id_, slot.destination_id, sent ? LinkCounter::kSent : LinkCounter::kSendErrors);
    lock.lock();
    (slot.capacity == kSmallSlotBytes ? free_small_ : free_large_).push_back(index);
  }
}

void disable_intraprocess_delivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings =
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

bool enable_fault_injection(ParticipantOptions& options, std::shared_ptr<FaultTable> table, std::string& error) {
  if (!FaultTable::valid_id(options.participant_id)) {
    error = "fault injection needs a participant id of 0.." + std::to_string(kFaultTableIds - 1) + " (got " +
            std::to_string(options.participant_id) + ")";
    return false;
  }
  disable_intraprocess_delivery();
  const std::int32_t id = options.participant_id;
  options.wrap_udp = [table = std::move(table), id](std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp) {
    return std::static_pointer_cast<eprosima::fastdds::rtps::TransportDescriptorInterface>(
        std::make_shared<FaultInjectionTransportDescriptor>(std::move(udp), table, id));
  };
  return true;
}

}  // namespace flotilla::dds::faults
