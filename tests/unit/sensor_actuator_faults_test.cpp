// Tests of the plant's sensor and actuator faults (harness/sensor_actuator_faults):
// each kind on its vessel and window only.
#include <gtest/gtest.h>

#include "harness/sensor_actuator_faults.hpp"

namespace flotilla {
namespace {

FaultSpec fault(FaultKind kind, std::int32_t vessel, double start_s, double end_s) {
  FaultSpec f;
  f.kind = kind;
  f.vessel = vessel;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

VesselState state(double x) {
  VesselState s;
  s.eta << x, 2.0, 0.1;
  s.nu << 0.5, 0.0, 0.01;
  return s;
}

TEST(SensorActuatorFaults, EachKindActsOnItsVesselInItsWindowOnly) {
  FaultTimeline t;
  t.faults[0] = fault(FaultKind::kSensorDropout, 1, 10.0, 11.0);
  t.faults[1] = fault(FaultKind::kSensorFreeze, 2, 10.0, 12.0);
  t.faults[2] = fault(FaultKind::kSensorBias, 3, 10.0, 12.0);
  t.faults[2].bias = SensorBias{0.5, -0.25, 0.1};
  t.faults[3] = fault(FaultKind::kThrusterLost, 1, 20.0, 30.0);
  t.faults[3].axis = ThrusterAxis::kSway;
  t.faults[4] = fault(FaultKind::kThrusterLimit, 2, 20.0, 30.0);
  t.faults[4].axis = ThrusterAxis::kYaw;
  t.faults[4].max_abs_n_or_nm = 0.5;
  t.count = 5;
  SensorActuatorFaults f(t, 60.0, 1);

  EXPECT_FALSE(f.dropped(1, 9.99));
  EXPECT_TRUE(f.dropped(1, 10.0));
  EXPECT_FALSE(f.dropped(1, 11.0));
  EXPECT_FALSE(f.dropped(2, 10.5));

  EXPECT_DOUBLE_EQ(f.corrupt(2, 9.0, state(1.0)).eta(0), 1.0);
  EXPECT_DOUBLE_EQ(f.corrupt(2, 10.0, state(2.0)).eta(0), 2.0);  // the value at the freeze's start ...
  EXPECT_DOUBLE_EQ(f.corrupt(2, 11.0, state(3.0)).eta(0), 2.0);  // ... held
  EXPECT_DOUBLE_EQ(f.corrupt(2, 12.0, state(4.0)).eta(0), 4.0);  // and released

  const VesselState biased = f.corrupt(3, 11.0, state(1.0));
  EXPECT_DOUBLE_EQ(biased.eta(0), 1.5);
  EXPECT_DOUBLE_EQ(biased.eta(1), 1.75);
  EXPECT_DOUBLE_EQ(biased.eta(2), 0.2);
  EXPECT_DOUBLE_EQ(f.corrupt(4, 11.0, state(1.0)).eta(0), 1.0);

  const Vector3 tau(3.0, -4.0, 2.0);
  EXPECT_EQ(f.deliver(1, 25.0, tau), Vector3(3.0, 0.0, 2.0));
  EXPECT_EQ(f.deliver(2, 25.0, tau), Vector3(3.0, -4.0, 0.5));
  EXPECT_EQ(f.deliver(2, 25.0, -tau), Vector3(-3.0, 4.0, -0.5));
  EXPECT_EQ(f.deliver(1, 19.0, tau), tau);
  EXPECT_EQ(f.deliver(3, 25.0, tau), tau);
}

TEST(SensorActuatorFaults, ANoiseBurstIsSeededAndOnlyInItsWindow) {
  FaultTimeline t;
  t.faults[0] = fault(FaultKind::kSensorNoiseBurst, 1, 5.0, 6.0);
  t.faults[0].noise.position_std_m = 0.1;
  t.count = 1;
  SensorActuatorFaults a(t, 60.0, 42), b(t, 60.0, 42);
  EXPECT_EQ(a.corrupt(1, 4.0, state(1.0)).eta, state(1.0).eta);
  const VesselState na = a.corrupt(1, 5.5, state(1.0)), nb = b.corrupt(1, 5.5, state(1.0));
  EXPECT_NE(na.eta(0), 1.0);
  EXPECT_EQ(na.eta, nb.eta);  // same seed, same draw
  EXPECT_EQ(na.nu, state(1.0).nu);  // only position noise was asked for
}

}  // namespace
}  // namespace flotilla
