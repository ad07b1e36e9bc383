// Proves that the controller and the model never touch the heap in a step: every allocation
// function (operator new in all its forms, malloc and friends) is replaced in this binary by a
// counting version (common/rt/allocation_counter), and Eigen's own malloc check is armed too.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "common/rt/allocation_counter.hpp"
#include "firmware/control/formation_controller.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {
namespace {

constexpr int kSteps = 10000;

TEST(AllocationCounter, CatchesADeliberateAllocation) {
  // GIVEN counting armed WHEN a loop allocates THEN every allocation and free is counted
  // (results go through a volatile sink so that the compiler cannot elide the allocations)
  static void* volatile sink = nullptr;
  rt::ScopedAllocationCount scope;
  for (int k = 0; k < 10; ++k) {
    auto owned = std::make_unique<double>(k);
    std::vector<int> grown(static_cast<std::size_t>(k + 1));
    sink = owned.get();
    sink = grown.data();
  }
  sink = std::malloc(64);
  std::free(sink);
  EXPECT_EQ(scope.counts().allocations, 21u);
  EXPECT_GE(scope.counts().frees, 21u);
}

TEST(NoHeap, ControllerAndModelStepsAllocateNothing) {
  // GIVEN four vessels with full neighbour tables (set up before counting starts)
  const ControllerConfig config;
  ControllerConfig bounded = config;
  bounded.virtual_control = VirtualControl::kBounded;
  // the firmware's survival of its thrusters: saturation, anti-windup, re-entry ramps
  bounded.output_limits = ActuatorLimits{true, Vector3(20.0, 20.0, 5.0), Vector3::Zero()};
  bounded.adaptation = AdaptationSpec{120.0, true};
  bounded.reentry = ReentrySpec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  const VesselDynamics dynamics(VesselParameters{}, DisturbanceSpec{{DisturbanceTerm{4.0, 1.5, 0.2}}, 1});
  SampledFormationController controller(bounded, ParameterVector::Zero());
  const ReferenceSpec reference;
  const Vector2 offsets[4] = {{3, 2}, {1, -2}, {-3, -2}, {-1, 2}};
  VesselState states[4];
  for (int i = 0; i < 4; ++i) states[i].eta << offsets[i] + Vector2(0.5, -0.2), 0.0;
  NeighbourTable table;

  // WHEN 10,000 control ticks with 10 plant steps each run while allocations are counted
  Eigen::internal::set_is_malloc_allowed(false);
  rt::ScopedAllocationCount scope;
  double checksum = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * 0.01;
    table.clear();
    for (int j = 1; j < 4; ++j) table.upsert(NeighbourEntry{j + 1, states[j].eta, states[j].nu, offsets[j], t});
    ControllerInput in;
    in.t_s = t;
    in.vessel_id = 1;
    in.eta = states[0].eta;
    in.nu = states[0].nu;
    in.offset_m = offsets[0];
    in.reference = reference_for_offset(evaluate_reference(reference, t), offsets[0]);
    in.neighbours = &table;
    if (k % 1000 == 500) controller.request_reentry();
    const ControllerOutput out = controller.step(in, 0.01);
    for (int m = 0; m < 10; ++m) states[0] = dynamics.rk4_step(t + m * 1e-3, 1e-3, states[0], out.tau_n);
    checksum += out.tau_n.sum();
  }
  const rt::AllocationCounts counts = scope.counts();
  Eigen::internal::set_is_malloc_allowed(true);

  // THEN nothing was allocated or freed, and the loop really ran
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.frees, 0u);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_NE(checksum, 0.0);
}

}  // namespace
}  // namespace flotilla
