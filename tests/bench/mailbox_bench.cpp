// Cost of the real-time boundary: a latest-value mailbox write and read of the vessel's real
// mailbox types, and an event ring push/pop, beside a plain copy of the same value (the baseline).
#include <benchmark/benchmark.h>

#include "firmware/executive/mailboxes.hpp"

namespace flotilla {
namespace {

template <typename T>
void BM_PlainCopy(benchmark::State& state) {
  T source{}, target{};
  for (auto _ : state) {
    target = source;
    benchmark::DoNotOptimize(&target);
    benchmark::ClobberMemory();
  }
}

template <typename T>
void BM_LatestValueWriteRead(benchmark::State& state) {
  rt::LatestValue<T> mailbox;
  T value{}, out{};
  for (auto _ : state) {
    mailbox.write(value);
    benchmark::DoNotOptimize(mailbox.read(out));
    benchmark::ClobberMemory();
  }
}

void BM_EventRingPushPop(benchmark::State& state) {
  TransitionRing ring;
  ModeTransitionEvent event, out;
  for (auto _ : state) {
    ring.push(event);
    benchmark::DoNotOptimize(ring.pop(out));
  }
}

BENCHMARK_TEMPLATE(BM_PlainCopy, SensorSample);
BENCHMARK_TEMPLATE(BM_LatestValueWriteRead, SensorSample);
BENCHMARK_TEMPLATE(BM_PlainCopy, NeighbourSnapshot);
BENCHMARK_TEMPLATE(BM_LatestValueWriteRead, NeighbourSnapshot);
BENCHMARK_TEMPLATE(BM_PlainCopy, StepReport);
BENCHMARK_TEMPLATE(BM_LatestValueWriteRead, StepReport);
BENCHMARK(BM_EventRingPushPop);

}  // namespace
}  // namespace flotilla

BENCHMARK_MAIN();
