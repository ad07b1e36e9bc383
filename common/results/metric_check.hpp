// What metrics.json is checked against (the scenario's checks: section; common/config fills them).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace flotilla {

// One acceptance bound on a metric of metrics.json: min and/or max for a scalar metric, or
// target (one value per element) and tolerance for a list metric.
struct MetricCheck {
  std::string metric;
  std::optional<double> min;
  std::optional<double> max;
  std::vector<double> target;
  double tolerance = 0.0;
};

}  // namespace flotilla
