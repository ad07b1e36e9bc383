// Cost of one firmware control step (the sampled-data formation controller) against the number
// of neighbours, and of one plant RK4 step, side by side in the same run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "firmware/control/formation_controller.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {
namespace {

void BM_ControllerStep(benchmark::State& state) {
  const int neighbours = static_cast<int>(state.range(0));
  ControllerConfig config;
  config.virtual_control = VirtualControl::kBounded;
  SampledFormationController controller(config, ParameterVector::Zero());
  NeighbourTable table;
  for (int j = 0; j < neighbours; ++j) {
    const double angle = 2.0 * kPi * j / std::max(1, neighbours);
    table.upsert(NeighbourEntry{j + 2, Pose(6.0 * std::cos(angle), 6.0 * std::sin(angle), 0.1),
                                BodyVelocity(0.2, 0.0, 0.01), Vector2(6.0 * std::cos(angle), 6.0 * std::sin(angle)), 0.0});
  }
  const ReferenceSpec reference;
  ControllerInput in;
  in.vessel_id = 1;
  in.eta = Pose(0.3, -0.2, 0.05);
  in.nu = BodyVelocity(0.15, 0.02, 0.01);
  in.neighbours = &table;
  double t = 0.0;
  for (auto _ : state) {
    in.t_s = t;
    in.reference = evaluate_reference(reference, t);
    const ControllerOutput out = controller.step(in, 0.01);
    benchmark::DoNotOptimize(out.tau_n.data());
    t += 0.01;
  }
}
BENCHMARK(BM_ControllerStep)->Arg(1)->Arg(3)->Arg(7)->Arg(15);

void BM_PlantRk4Step(benchmark::State& state) {
  DisturbanceSpec disturbance;
  disturbance.term_count = 1;
  disturbance.earth_force_x_terms[0] = DisturbanceTerm{4.0, 1.5, 0.2};
  const VesselDynamics dynamics(VesselParameters{}, disturbance);
  VesselState s;
  s.nu = BodyVelocity(0.2, 0.01, 0.02);
  double t = 0.0;
  for (auto _ : state) {
    s = dynamics.rk4_step(t, 1e-3, s, Vector3(3.0, 0.1, 0.01));
    benchmark::DoNotOptimize(s.eta.data());
    t += 1e-3;
  }
}
BENCHMARK(BM_PlantRk4Step);

}  // namespace
}  // namespace flotilla

BENCHMARK_MAIN();
