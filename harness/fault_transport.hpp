// A Fast DDS 2.9 transport that injects network faults into what one participant sends: a
// ChainingTransport over UDPv4. Its send hook (on the writers' threads) finds the directed link
// from the destination port, asks that link's LinkFaultModel what to do, and drops the message,
// sends it now, or copies it into a fixed-capacity delay queue served by its own thread.
// README.md in this folder: how links are identified, the queue, the counters, the limits.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/participant.hpp"
#include "harness/fault_table.hpp"
#include "harness/link_faults.hpp"

namespace flotilla::dds::faults {

// Where a UDP port of Fast DDS's default port mapping (PortParameters: base 7400, domain gain 250,
// participant gain 2, offsets d0 = 0, d1 = 10, d2 = 1, d3 = 11) leads:
//   metatraffic unicast = 7400 + 250 * domain + 10 + 2 * participant_id
//   user unicast        = 7400 + 250 * domain + 11 + 2 * participant_id
struct RtpsPort {
  std::uint32_t domain_id = 0;
  std::int32_t participant_id = -1;
  bool metatraffic = false;  // discovery (d1) rather than user data (d3)
};
// False for a multicast port (d0, d2) or a port below the mapping.
bool decode_rtps_unicast_port(std::uint32_t port, RtpsPort& out) noexcept;

struct FaultInjectionTransportDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
  // `udp` is the low-level transport, configured exactly as without faults (interface whitelist,
  // peers range); `table` is shared with whoever sets the faults; `local_participant_id` is the
  // source of every link of this participant and must be 0..kFaultTableIds-1.
  FaultInjectionTransportDescriptor(std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp,
                                    std::shared_ptr<FaultTable> table, std::int32_t local_participant_id);

  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;

  std::shared_ptr<FaultTable> faults;
  std::int32_t local_participant_id = -1;
  std::uint64_t seed = 1;  // the run seed; set from faults->seed()
  // The delay queue, allocated once when the transport is made: small slots hold a message of up
  // to kSmallSlotBytes (every Flotilla sample and discovery message), large slots one of up to
  // kLargeSlotBytes (fragments of large samples); a small message takes a free large slot when
  // the small ones are all in use. 4096 * 2 KiB + 32 * 64 KiB = 10 MiB.
  std::uint32_t small_slots = 4096;
  std::uint32_t large_slots = 32;
};

class FaultInjectionTransport final : public eprosima::fastdds::rtps::ChainingTransport {
 public:
  static constexpr std::uint32_t kSmallSlotBytes = 2048;
  static constexpr std::uint32_t kLargeSlotBytes = 65536;  // > UDPv4's 65500-byte maximum message

  explicit FaultInjectionTransport(const FaultInjectionTransportDescriptor& descriptor);
  ~FaultInjectionTransport() override;

  // Initialises the UDPv4 transport and a second one for the delay queue with its own output
  // socket (so that a queued message never refers to a sender resource DDS may close meanwhile),
  // and starts the queue thread.
  bool init(const eprosima::fastrtps::rtps::PropertyPolicy* properties = nullptr) override;
  void shutdown() override;  // stops the queue thread; queued messages are discarded
  eprosima::fastdds::rtps::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low_sender_resource,
            const eprosima::fastrtps::rtps::octet* send_buffer, std::uint32_t send_buffer_size,
            eprosima::fastrtps::rtps::LocatorsIterator* destination_locators_begin,
            eprosima::fastrtps::rtps::LocatorsIterator* destination_locators_end,
            const std::chrono::steady_clock::time_point& timeout) override;

  void receive(eprosima::fastdds::rtps::TransportReceiverInterface* next_receiver,
               const eprosima::fastrtps::rtps::octet* receive_buffer, std::uint32_t receive_buffer_size,
               const eprosima::fastrtps::rtps::Locator_t& local_locator,
               const eprosima::fastrtps::rtps::Locator_t& remote_locator) override;

 private:
  struct Slot {
    std::int64_t release_ns = 0;
    std::uint64_t order = 0;  // ties in release_ns leave in the order they came
    eprosima::fastrtps::rtps::Locator_t destination;
    std::int32_t destination_id = -1;
    std::uint32_t size = 0;
    std::uint32_t capacity = 0;
    eprosima::fastrtps::rtps::octet* data = nullptr;
  };
  struct Link {  // this participant -> one destination
    LinkFaultModel model;
    std::uint64_t version = 0;
    bool active = false;
  };

  bool send_to_one(eprosima::fastrtps::rtps::SenderResource* low_sender_resource,
                   const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
                   const eprosima::fastrtps::rtps::Locator_t& destination, std::int64_t now_ns,
                   const std::chrono::steady_clock::time_point& timeout);
  void enqueue(const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
               const eprosima::fastrtps::rtps::Locator_t& destination, std::int32_t destination_id,
               std::int64_t release_ns);
  void serve_queue();
  bool later(std::uint32_t a, std::uint32_t b) const noexcept;  // heap order: a leaves after b

  FaultInjectionTransportDescriptor descriptor_;
  FaultTable& table_;
  const std::int32_t source_id_;

  std::mutex links_mutex_;  // the links' random streams and chain states; held only to decide
  std::array<Link, kFaultTableIds> links_;

  std::mutex queue_mutex_;
  std::condition_variable queue_wake_;
  std::unique_ptr<eprosima::fastrtps::rtps::octet[]> storage_;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_small_;  // stacks of free slot indices
  std::vector<std::uint32_t> free_large_;
  std::vector<std::uint32_t> heap_;        // queued slot indices, earliest release on top
  std::uint64_t next_order_ = 0;
  bool stop_ = false;       // set once, by shutdown()
  std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> queue_transport_;  // UDPv4, for the queue
  eprosima::fastdds::rtps::SendResourceList queue_senders_;  // the queue thread's own socket
  std::thread queue_thread_;
};

// Fast DDS delivers between participants of one process without any transport (intraprocess
// delivery), which no network fault could touch. Switches that off for the whole process.
void disable_intraprocess_delivery();

// Routes a participant's UDP through the fault-injecting transport driven by `table`: checks its
// participant id (it names the links' source), switches off intraprocess delivery and sets the
// participant's UDP wrapper hook. False, with the reason in `error`, if the id cannot be used.
bool enable_fault_injection(ParticipantOptions& options, std::shared_ptr<FaultTable> table, std::string& error);

}  // namespace flotilla::dds::faults
