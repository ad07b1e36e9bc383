#include "common/results/timing_json.hpp"

#include <cmath>

namespace flotilla {

nlohmann::ordered_json histogram_json(const rt::LatencyHistogram& h) {
  using nlohmann::ordered_json;
  const auto number = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json buckets = ordered_json::array();
  for (int b = 0; b < rt::LatencyHistogram::kBucketCount; ++b) {
    if (h.bucket(b) == 0) continue;
    buckets.push_back({number(rt::LatencyHistogram::lower_edge_us(b)), number(rt::LatencyHistogram::upper_edge_us(b)),
                       h.bucket(b)});
  }
  return ordered_json{{"count", h.count()},
                      {"mean", number(h.mean_us())},
                      {"p50", number(h.percentile_us(0.50))},
                      {"p90", number(h.percentile_us(0.90))},
                      {"p99", number(h.percentile_us(0.99))},
                      {"p999", number(h.percentile_us(0.999))},
                      {"max", number(h.max_us())},
                      {"negative", h.negative_count()},
                      {"buckets", buckets}};
}

}  // namespace flotilla
