#include "harness/vessel_harness.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

#include "common/rt/mono_clock.hpp"
#include "harness/fault_record.hpp"
#include "harness/fault_transport.hpp"
#include "harness/lockstep_gate.hpp"
#include "harness/network_fault_schedule.hpp"

namespace flotilla {
namespace {

class SimulationVesselHarness final : public VesselHarness {
 public:
  // The fault schedules hold a reference to the timeline: config_'s, which lives as long as they do.
  explicit SimulationVesselHarness(const VesselHarnessConfig& given)
      : config_(given),
        outgoing_(config_.faults, fault_endpoint_of_vessel(config_.vessel_id), config_.duration_s),
        record_(config_.faults, "vessel-" + std::to_string(config_.vessel_id), config_.fault_record_path) {
    const VesselHarnessConfig& config = config_;
    const std::int32_t endpoint = fault_endpoint_of_vessel(config.vessel_id);
    if (config.lockstep) {
      std::unique_ptr<LockstepLinkFaults> faults;
      if (!config.faults.empty()) {  // at simulated time, on what this vessel takes in
        faults = std::make_unique<LockstepLinkFaults>(config.faults, endpoint, config.duration_s, config.control_rate_hz,
                                                      config.fault_seed);
        if (has_network_faults(config.faults))
          spdlog::info("network faults in the scenario: applied at simulated time to the samples this vessel takes in (lockstep)");
      }
      // Half the plant's wait (LockstepGate's comment says why).
      gate_ = std::make_unique<LockstepGate>(config.vessel_id, config.period_ns,
                                             std::llround(config.lockstep_timeout_ms * 0.5e6), std::move(faults),
                                             config.neighbourhood,
                                             static_cast<std::uint64_t>(std::llround(config.nav_timeout_ms * 1e6 / static_cast<double>(config.period_ns))));
    } else if (has_network_faults(config.faults) && !config.network_namespaces) {  // namespaces: nftables applies them
      table_ = std::make_shared<dds::faults::FaultTable>(config.fault_seed);
      schedule_ = std::make_unique<NetworkFaultSchedule>(config.faults, endpoint, config.duration_s);
    }
  }

  bool prepare_participant(dds::ParticipantOptions& options, std::string& error) override {
    if (!table_) return true;
    spdlog::info("network faults in the scenario: UDP only, through the fault-injecting transport");
    return dds::faults::enable_fault_injection(options, table_, error);
  }

  bool lockstep() const override { return gate_ != nullptr; }

  void on_sensor(const SensorSample& sample, bool new_tick) override {
    if (schedule_ && sample.mission_running) schedule_->apply(sample.stamp_s, *table_);
    // When this vessel's outgoing links are faulted, at its mission time: in real time the transport
    // applies the faults from this sample on; in lockstep the receivers judge its samples sent from
    // this tick on (namespaces: nftables applies them, on the launcher's clock).
    if (sample.mission_running && (new_tick || !lockstep()) && !config_.network_namespaces)
      record_.update(outgoing_.active_mask(sample.stamp_s), sample.stamp_s);
    if (gate_) gate_->on_sensor(sample, new_tick, sample.received_ns);
  }

  std::int64_t neighbour_arrival_ns(std::int32_t vessel_id, std::uint64_t seq) override {
    return gate_->arrival_ns(fault_endpoint_of_vessel(vessel_id), seq);
  }

  void on_neighbour(const NeighbourSample& sample) override { gate_->on_neighbour(sample); }

  bool release_tick(const MissionSnapshot& mission, SensorSample& sensor, NeighbourSnapshot& neighbours) override {
    return gate_->release(mission, rt::monotonic_now_ns(), sensor, neighbours);
  }

  std::uint64_t lockstep_timeouts() const override { return gate_ ? gate_->timeouts() + gate_->overtaken() : 0; }

  std::string summary() const override {
    if (gate_ && gate_->faults()) {
      return "faults on the links into this vessel (lockstep): " + std::to_string(gate_->faults()->lost()) +
             " samples lost, " + std::to_string(gate_->faults()->delayed()) + " late";
    }
    return {};
  }

 private:
  VesselHarnessConfig config_;
  NetworkFaultSchedule outgoing_;  // for the record only
  FaultRecord record_;
  std::unique_ptr<LockstepGate> gate_;
  std::shared_ptr<dds::faults::FaultTable> table_;
  std::unique_ptr<NetworkFaultSchedule> schedule_;
};

}  // namespace

std::unique_ptr<VesselHarness> make_vessel_harness(const VesselHarnessConfig& config) {
  return std::make_unique<SimulationVesselHarness>(config);
}

}  // namespace flotilla
