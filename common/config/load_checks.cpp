// The acceptance checks (checks: continuous, sampled, fleet): metric name (kKnownMetrics,
// scenario_loader.hpp) to bound, in file order as they will be reported.
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "common/config/section_readers.hpp"

namespace flotilla::scenario_yaml {
namespace {

constexpr Range kBound = symmetric(1e12);  // acceptance bounds on metrics

MetricCheck read_check(const Field& field, const KnownMetric& metric, std::size_t vessel_count) {
  std::vector<std::string> keys = {"min", "max"};
  if (metric.is_list) keys.insert(keys.end(), {"target", "tolerance"});
  const Section section(field, keys);
  MetricCheck check;
  check.metric = std::string(metric.name);
  if (section.has("min")) check.min = section["min"].number(kBound);
  if (section.has("max")) check.max = section["max"].number(kBound);
  if (check.min && check.max && *check.max < *check.min) {
    fail(section.child_path("max"), format_number(*check.max) + " is below min " + format_number(*check.min),
         "max >= min");
  }
  if (metric.is_list && (section.has("target") || section.has("tolerance"))) {
    if (vessel_count < 2)
      fail(field.path(), "the scenario has a single vessel", "a scenario of 2 or more vessels");
    const std::size_t count = vessel_count - 1;
    const std::vector<Field> target = section["target"].items(
        count, count,
        "a list of " + std::to_string(count) + " numbers (vessels 2.." + std::to_string(vessel_count) + ")");
    for (const Field& item : target) check.target.push_back(item.number(kBound));
    check.tolerance = section["tolerance"].number(closed(0.0, 1e12));
  }
  if (!check.min && !check.max && check.target.empty()) {
    fail(field.path(), "no bound given",
         metric.is_list ? "min and/or max, or target with tolerance" : "min and/or max");
  }
  return check;
}

std::vector<MetricCheck> read_checks_of_mode(const Field& field, std::size_t vessel_count) {
  std::vector<std::string> names;
  for (const KnownMetric& metric : kKnownMetrics) names.emplace_back(metric.name);
  const Section section(field, names);
  std::vector<MetricCheck> checks;
  // In file order, as they will be reported.
  for (auto it = field.node().begin(); it != field.node().end(); ++it) {
    const std::string name = it->first.Scalar();
    const auto metric = std::find_if(kKnownMetrics.begin(), kKnownMetrics.end(),
                                     [&](const KnownMetric& m) { return m.name == name; });
    checks.push_back(read_check(section[name], *metric, vessel_count));
  }
  return checks;
}

}  // namespace

void read_checks(const Field& field, std::size_t vessel_count, Scenario& scenario) {
  const Section checks(field, {"continuous", "sampled", "fleet"});
  if (checks.has("fleet")) scenario.fleet_checks = read_checks_of_mode(checks["fleet"], vessel_count);
  if (checks.has("continuous"))
    scenario.continuous_checks = read_checks_of_mode(checks["continuous"], vessel_count);
  if (checks.has("sampled"))
    scenario.sampled_checks = read_checks_of_mode(checks["sampled"], vessel_count);
}

}  // namespace flotilla::scenario_yaml
