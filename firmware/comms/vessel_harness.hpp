// The one door through which the simulation harness (harness/README.md) reaches a vessel's
// comms. A vessel built for a ship (-DFLOTILLA_HARNESS=OFF) has none: real time, no injected
// faults, every sample as it arrives. With the harness, the comms hands it what it accepted and
// asks it three things: how to build the participant (the fault-injecting transport), at which
// mission time a sample reached the vessel (lockstep, link faults at simulated time), and when
// a lockstep tick's inputs are complete.
#pragma once

#include <cstdint>
#include <string>

#include "common/dds/participant.hpp"
#include "firmware/executive/mailboxes.hpp"

namespace flotilla {

class VesselHarness {
 public:
  virtual ~VesselHarness() = default;

  // Before the participant is created (e.g. routes its UDP through the fault transport).
  virtual bool prepare_participant(dds::ParticipantOptions& options, std::string& error) = 0;
  // True: the plant's ticks drive the vessel (lockstep); the methods below are then used.
  virtual bool lockstep() const = 0;

  // Every own SensorState accepted by validation (new_tick: a sequence not seen before). In
  // real time this is the harness's clock for the link fault schedule.
  virtual void on_sensor(const SensorSample& sample, bool new_tick) = 0;
  // Lockstep: the mission time (ns) at which a neighbour's NavState `seq` reached this vessel.
  virtual std::int64_t neighbour_arrival_ns(std::int32_t vessel_id, std::uint64_t seq) = 0;
  // Lockstep: every neighbour NavState accepted (received_ns from neighbour_arrival_ns).
  virtual void on_neighbour(const NeighbourSample& sample) = 0;
  // Lockstep: true when the pending tick's inputs are in (or the lockstep timeout passed); then
  // `sensor` and `neighbours` are what the control law may use at that tick.
  virtual bool release_tick(const MissionSnapshot& mission, SensorSample& sensor, NeighbourSnapshot& neighbours) = 0;
  // Lockstep ticks released without every input (the wait ran out) or never stepped (overtaken).
  virtual std::uint64_t lockstep_timeouts() const = 0;

  // At shutdown: what the harness did (logged by the caller).
  virtual std::string summary() const = 0;
};

}  // namespace flotilla
