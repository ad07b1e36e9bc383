// A latency histogram as JSON, as the timing report reads it:
//   {"count": N, "mean": us, "p50": us, "p90": us, "p99": us, "p999": us, "max": us,
//    "negative": N, "buckets": [[lower_us, upper_us, count], ...]}   (non-empty buckets only)
#pragma once

#include <nlohmann/json.hpp>

#include "common/rt/latency_histogram.hpp"

namespace flotilla {

nlohmann::ordered_json histogram_json(const rt::LatencyHistogram& histogram);

}  // namespace flotilla
