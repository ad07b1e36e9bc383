// A synthetic tick record for the Cortex-M7 port's replay, until the vessels' own records come:
// vessel 1 of a three-vessel fleet with the paper's gains (configs/paper.yaml: K1 25, W 50,
// K_sigma 0.5, Gamma 10, bounded virtual control, thrusters 20/20/5, projection 120, re-entry
// ramp), flying in closed loop on the vessel model (RK4 at 1 kHz, the paper's disturbance),
// with two neighbours moving along their slots. Along the way: waiting before the mission,
// its start (re-entry ramp), a formation change, an own-sensor dropout (failsafe and recovery),
// a repeated sample, and a neighbour silent for 1.5 s (degraded, kept as an obstacle).
//   make_record OUT.flrc [--ticks N]
// The executive's outputs of every tick are in the record (kTicks), as the vessel writes them.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "file_stream.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla::port_tools {
namespace {

constexpr double kPeriodS = 0.01;
constexpr std::int64_t kPeriodNs = 10'000'000;
constexpr std::int64_t kEpochNs = 5'000'000'000'000;  // the vessel's monotonic clock at tick 0
constexpr std::uint64_t kMissionStartTick = 50;
constexpr int kFleet = 3;
const Vector2 kOffsets[kFleet] = {{3.0, 2.0}, {1.0, -2.0}, {-3.0, -2.0}};
const Vector2 kOffsetsLater[kFleet] = {{2.0, 3.0}, {2.0, -3.0}, {-2.0, 0.0}};
const Vector2 kInitial[kFleet] = {{1.0, 1.0}, {2.0, -3.0}, {-2.0, -4.0}};

ExecutiveConfig paper_vessel_1() {
  ExecutiveConfig c;
  c.vessel_id = 1;
  ControllerConfig& k = c.controller;
  k.gains.k1_per_s = Vector3::Constant(25.0);
  k.gains.w_n_s_per_m = Vector3::Constant(50.0);
  k.gains.k_sigma_n = Vector3::Constant(0.5);
  k.gains.gamma = ParameterVector::Constant(10.0);
  k.gains.delta_per_s = 1.0;
  k.virtual_control = VirtualControl::kBounded;
  k.virtual_speed_limit = Vector3::Constant(0.5);
  k.output_limits.enabled = true;
  k.output_limits.max_abs = Vector3(20.0, 20.0, 5.0);
  k.adaptation.theta_hat_max_norm = 120.0;
  k.adaptation.freeze_when_saturated = true;
  k.reentry = ReentrySpec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  c.control_period_s = kPeriodS;
  c.sensor_timeout_ns = 50'000'000;
  c.nav_timeout_ns = 100'000'000;
  c.sensor_recovery_ns = 200'000'000;
  c.nav_recovery_ns = 500'000'000;
  return c;
}

MissionSnapshot mission_at(std::uint64_t tick) {
  MissionSnapshot m;
  m.valid = tick >= kMissionStartTick - 20;  // the command arrives a little before the start
  m.epoch = 7;
  m.state = tick >= kMissionStartTick ? 1 : 0;
  m.vessel_count = kFleet;
  m.duration_s = 120.0;
  m.formation.vessel_count = kFleet;
  m.formation.phase_count = 2;
  m.formation.phases[1].effective_from_s = 12.0;
  for (int i = 0; i < kFleet; ++i) {
    m.formation.phases[0].offsets_m[static_cast<std::size_t>(i)] = kOffsets[i];
    m.formation.phases[1].offsets_m[static_cast<std::size_t>(i)] = kOffsetsLater[i];
  }
  return m;
}

// Vessel id's slot at mission time 0.
Vector2 first_slot(const MissionSnapshot& m, int id) {
  return reference_for_offset(evaluate_reference(m.reference, 0.0), m.formation.offset(id, 0.0)).eta_d.head<2>();
}

double mission_time_s(std::uint64_t tick) {
  return tick < kMissionStartTick ? 0.0 : static_cast<double>(tick - kMissionStartTick) * kPeriodS;
}

// A neighbour near its slot, with a slow wobble (so the formation term is never exactly zero).
NeighbourSample neighbour_at(int id, std::uint64_t tick, const MissionSnapshot& m, std::int64_t received_ns) {
  const double t = mission_time_s(tick);
  const Vector2 offset = m.formation.offset(id, t);
  const ReferenceState r = reference_for_offset(evaluate_reference(m.reference, t), offset);
  NeighbourSample n;
  n.vessel_id = id;
  n.seq = tick;
  n.stamp_s = t;
  n.received_ns = received_ns;
  // From its initial position (configs/paper.yaml) towards its slot over 20 s, as the fleet's
  // start-up ramp does, with a small wobble.
  const double fade = t < 20.0 ? 0.5 * (1.0 + std::cos(M_PI * t / 20.0)) : 0.0;
  const double fade_dot = t < 20.0 ? -0.5 * M_PI / 20.0 * std::sin(M_PI * t / 20.0) : 0.0;
  const Vector2 gap = kInitial[id - 1] - first_slot(m, id);
  n.eta = r.eta_d;
  n.eta.head<2>() += fade * gap + Vector2(0.05 * std::sin(0.7 * t + id), 0.03 * std::cos(0.5 * t));
  Vector3 eta_dot = r.eta_d_dot;
  eta_dot.head<2>() += fade_dot * gap;
  n.nu = rotation_body_to_earth(r.eta_d(2)).transpose() * eta_dot;
  return n;
}

struct World {
  VesselDynamics plant{VesselParameters{}, [] {
    DisturbanceSpec d;
    d.earth_force_x_terms[0] = DisturbanceTerm{4.0, 1.5, 0.2};
    d.term_count = 1;
    return d;
  }()};
  VesselState own;
  Vector3 tau = Vector3::Zero();
  SensorSample sensor;
  NeighbourSnapshot neighbours;
  std::array<NeighbourSample, kFleet> last_heard{};
};

void update_inputs(World& w, std::uint64_t tick, const MissionSnapshot& m, std::int64_t now_ns) {
  const bool dropout = tick >= 900 && tick < 940;   // own sensor silent 0.4 s: failsafe
  const bool repeated = tick == 1500;               // the same sample again: hold
  if (!dropout && !repeated) {
    w.sensor.valid = true;
    w.sensor.mission_running = tick >= kMissionStartTick;
    w.sensor.seq = tick;
    w.sensor.tick = tick;
    w.sensor.stamp_s = mission_time_s(tick);
    w.sensor.plant_send_ns = now_ns - 400'000;
    w.sensor.received_ns = now_ns - 300'000;
    w.sensor.eta = w.own.eta;
    w.sensor.nu = w.own.nu;
  }
  w.neighbours.count = kFleet - 1;
  for (int id = 2; id <= kFleet; ++id) {
    const bool silent = id == 3 && tick >= 1200 && tick < 1350;  // vessel 3 silent 1.5 s
    NeighbourSample& heard = w.last_heard[static_cast<std::size_t>(id - 1)];
    if (!silent && tick >= 5) heard = neighbour_at(id, tick - 1, m, now_ns - 2'000'000);
    w.neighbours.entries[static_cast<std::size_t>(id - 2)] = heard;
  }
}

void advance_plant(World& w, std::uint64_t tick) {
  const double t0 = mission_time_s(tick);
  for (int k = 0; k < 10; ++k) w.own = w.plant.rk4_step(t0 + 0.001 * k, 0.001, w.own, w.tau);
}

int run(const char* path, std::uint64_t ticks) {
  std::FILE* file = std::fopen(path, "wb");
  if (file == nullptr) {
    std::perror(path);
    return 2;
  }
  FileSink sink(file);
  record::RecordWriter writer(sink);
  const ExecutiveConfig config = paper_vessel_1();
  VesselExecutive executive(config);
  bool ok = writer.begin(record::StreamKind::kTicks, config);
  World w;
  w.own.eta << 1.0, 1.0, 0.0;
  int modes[4] = {0, 0, 0, 0};
  for (std::uint64_t tick = 1; tick <= ticks && ok; ++tick) {
    const std::int64_t now_ns = kEpochNs + static_cast<std::int64_t>(tick) * kPeriodNs;
    const MissionSnapshot mission = mission_at(tick);
    update_inputs(w, tick, mission, now_ns);
    const StepReport report = executive.step(w.sensor, w.neighbours, mission, now_ns);
    record::TickEntry entry;
    entry.tick_index = report.step;
    entry.inputs = record::TickInputs{now_ns, w.sensor, w.neighbours, mission};
    entry.outputs = record::tick_outputs(report);
    ok = writer.write_tick(entry);
    w.tau = report.publish_command ? report.tau_n : Vector3::Zero();
    ++modes[static_cast<int>(report.mode)];
    advance_plant(w, tick);
  }
  ok = std::fclose(file) == 0 && ok;
  std::printf("%s: %llu ticks; steps waiting %d, nominal %d, degraded %d, failsafe %d; saturated %llu, "
              "re-entries %llu; final position (%.3f, %.3f), |Theta_hat| %.4f\n",
              path, static_cast<unsigned long long>(ticks), modes[0], modes[1], modes[2], modes[3],
              static_cast<unsigned long long>(executive.saturated_steps()),
              static_cast<unsigned long long>(executive.controller().reentries()), w.own.eta(0), w.own.eta(1),
              executive.controller().theta_hat().norm());
  return ok ? 0 : 2;
}

}  // namespace
}  // namespace flotilla::port_tools

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: make_record OUT.flrc [--ticks N]\n");
    return 2;
  }
  std::uint64_t ticks = 2000;
  if (argc >= 4 && std::strcmp(argv[2], "--ticks") == 0) ticks = std::strtoull(argv[3], nullptr, 10);
  return flotilla::port_tools::run(argv[1], ticks);
}
