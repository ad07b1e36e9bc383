#include "common/results/timing_json.hpp"

#include <cmath>

#include "common/results/json_text.hpp"

namespace flotilla {

std::string histogram_json(const rt::LatencyHistogram& h) {
  std::string out = "{\"count\": " + std::to_string(h.count()) + ", \"mean\": " + json_number(h.mean_us()) +
                    ", \"p50\": " + json_number(h.percentile_us(0.50)) + ", \"p90\": " + json_number(h.percentile_us(0.90)) +
                    ", \"p99\": " + json_number(h.percentile_us(0.99)) + ", \"p999\": " + json_number(h.percentile_us(0.999)) +
                    ", \"max\": " + json_number(h.max_us()) + ", \"negative\": " + std::to_string(h.negative_count()) +
                    ", \"buckets\": [";
  bool first = true;
  for (int b = 0; b < rt::LatencyHistogram::kBucketCount; ++b) {
    if (h.bucket(b) == 0) continue;
    const double upper = rt::LatencyHistogram::upper_edge_us(b);
    out += (first ? "[" : ", [") + json_number(rt::LatencyHistogram::lower_edge_us(b)) + ", " +
           (std::isfinite(upper) ? json_number(upper) : std::string("null")) + ", " + std::to_string(h.bucket(b)) + "]";
    first = false;
  }
  return out + "]}";
}

}  // namespace flotilla
