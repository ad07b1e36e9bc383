// The continuous reproduction's integrators side by side on the paper's 120 s scenario
// (tools/reproduce/README.md): dopri5 alone (the baseline), the switching integrator (dopri5, then
// the exponential RK4 where the ODE is stiff; the default) and Rosenbrock4: wall time,
// right-hand-side evaluations (those of the finite-difference Jacobians and of L included),
// Jacobians, and the largest position difference of any vessel from the dopri5 run at 10, 60 and
// 120 s. One iteration each; for a JSON file:
//   continuous_integrator_bench --benchmark_out=integrators.json --benchmark_out_format=json
// FLOTILLA_ROSENBROCK_TOL (default 1e-6) sets the Rosenbrock tolerances.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {
namespace {

const Scenario& paper_scenario() {
  static const Scenario scenario = [] {
    auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml", {});
    if (const auto* error = std::get_if<ConfigError>(&loaded)) {
      std::fprintf(stderr, "%s\n", error->message.c_str());
      std::exit(2);
    }
    return std::get<Scenario>(loaded);
  }();
  return scenario;
}

// Every vessel's (x, y) at 10, 60 and 120 s.
std::vector<Vector2> positions_at_checkpoints(const RunRecorder& recorder) {
  std::vector<Vector2> out;
  for (double t_s : {10.0, 60.0, 120.0}) {
    for (const Vector2& p : recorder.positions_at(t_s)) out.push_back(p);
  }
  return out;
}

std::vector<Vector2>& dopri5_positions() {
  static std::vector<Vector2> positions;
  return positions;
}

void BM_ContinuousPaperRun(benchmark::State& state) {
  const Scenario& scenario = paper_scenario();
  ContinuousOptions options;
  const ContinuousIntegrator integrators[3] = {ContinuousIntegrator::kDopri5, ContinuousIntegrator::kSwitching,
                                               ContinuousIntegrator::kRosenbrock4};
  options.integrator = integrators[state.range(0)];
  if (const char* tol = std::getenv("FLOTILLA_ROSENBROCK_TOL")) {
    options.rosenbrock_abs_tolerance = options.rosenbrock_rel_tolerance = std::atof(tol);
  } else {
    options.rosenbrock_abs_tolerance = options.rosenbrock_rel_tolerance = 1e-6;
  }
  OfflineRunStats stats;
  std::vector<Vector2> positions;
  for (auto _ : state) {
    RunRecorder recorder(scenario.formation);
    stats = run_continuous(scenario, options, recorder, nullptr);
    positions = positions_at_checkpoints(recorder);
  }
  if (state.range(0) == 0) dopri5_positions() = positions;
  const std::string labels[3] = {"dopri5 tol 1e-9", "switching: dopri5 1e-9, exponential RK4 3e-7",
                                 "rosenbrock4 tol " + std::to_string(options.rosenbrock_rel_tolerance)};
  state.SetLabel(labels[state.range(0)]);
  state.counters["steps"] = static_cast<double>(stats.steps);
  state.counters["exponential_steps"] = static_cast<double>(stats.switching.exponential_steps);
  state.counters["rhs_evaluations"] = static_cast<double>(stats.rhs_calls);
  state.counters["jacobian_evaluations"] = static_cast<double>(stats.jacobian_calls);
  const std::vector<Vector2>& reference = dopri5_positions();
  if (reference.size() == positions.size() && !positions.empty()) {
    const std::size_t per_time = positions.size() / 3;
    const char* names[3] = {"max_dpos_10s_m", "max_dpos_60s_m", "max_dpos_120s_m"};
    for (std::size_t k = 0; k < 3; ++k) {
      double worst = 0.0;
      for (std::size_t v = k * per_time; v < (k + 1) * per_time; ++v) worst = std::max(worst, (positions[v] - reference[v]).norm());
      state.counters[names[k]] = worst;
    }
  }
}
// Dormand-Prince first: its positions are the reference of the other rows. Rosenbrock4 takes about
// 40 s; --benchmark_filter='BM_ContinuousPaperRun/[01]/' runs the first two alone.
BENCHMARK(BM_ContinuousPaperRun)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace flotilla

BENCHMARK_MAIN();
