#include "common/results/run_recorder.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace flotilla {
namespace {

using nlohmann::ordered_json;

// A number, or null when it is not finite (a diverged run must not read as a small number).
ordered_json json_value(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json metric_value(const Metric& metric) {
  if (!metric.is_list) return metric.values.empty() ? ordered_json(nullptr) : json_value(metric.values.front());
  ordered_json list = ordered_json::array();
  for (double v : metric.values) list.push_back(json_value(v));
  return list;
}

// A number in a message: 9 significant digits.
std::string number_text(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

Metric scalar(const std::string& name, double value) { return Metric{name, {value}, false, {}}; }
// A metric over a window: its value, or none (null) when the window held no data.
Metric windowed(const std::string& name, double value, std::size_t count, const std::string& window,
                double window_start_s = 0.0) {
  if (count == 0) return Metric{name, {}, false, "no data in its window (" + window + ")", window_start_s};
  return scalar(name, value);
}

// The larger of two values; NaN (a diverged run) wins, so that it reaches the report.
double worst_max(double current, double candidate) {
  if (std::isnan(current) || std::isnan(candidate)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(current, candidate);
}
double worst_min(double current, double candidate) {
  if (std::isnan(current) || std::isnan(candidate)) return std::numeric_limits<double>::quiet_NaN();
  return std::min(current, candidate);
}

}  // namespace

RunRecorder::RunRecorder(const FormationSchedule& formation) : formation_(formation) {}

void RunRecorder::add_row(const TrajectoryRow& row) { rows_.push_back(row); }

std::vector<Vector2> RunRecorder::positions_at(double t_s) const {
  std::vector<Vector2> positions;
  for (const TrajectoryRow& row : rows_) {
    if (row.t_s == t_s) positions.push_back(row.eta.head<2>());
  }
  return positions;
}

void RunRecorder::track_separation(const std::vector<Vector2>& positions_m) {
  for (std::size_t i = 0; i < positions_m.size(); ++i) {
    for (std::size_t j = i + 1; j < positions_m.size(); ++j) {
      const double d = (positions_m[i] - positions_m[j]).norm();
      min_separation_m_ = separation_seen_ ? worst_min(min_separation_m_, d) : d;
      separation_seen_ = true;
    }
  }
}

void RunRecorder::add_lyapunov(double t_s, double v2) { lyapunov_.emplace_back(t_s, v2); }

std::vector<Metric> RunRecorder::metrics() const {
  // Group rows by sample time (rows of one time are contiguous).
  struct Sample {
    double t_s;
    std::vector<const TrajectoryRow*> rows;
  };
  std::vector<Sample> samples;
  for (const TrajectoryRow& row : rows_) {
    if (samples.empty() || samples.back().t_s != row.t_s) samples.push_back(Sample{row.t_s, {}});
    samples.back().rows.push_back(&row);
  }

  double min_pair = separation_seen_ ? min_separation_m_ : std::numeric_limits<double>::infinity();
  const double thresholds_s[] = {10.0, 30.0, 60.0};
  double max_pos_after[3] = {0.0, 0.0, 0.0};
  std::size_t count_after[3] = {0, 0, 0};  // rows in each window
  std::size_t pairs = 0, pairs_after_10 = 0;
  double max_heading_after_10 = 0.0, max_formation_after_10 = 0.0;
  for (const Sample& sample : samples) {
    for (std::size_t a = 0; a < sample.rows.size(); ++a) {
      const TrajectoryRow& ri = *sample.rows[a];
      const double pos_error = (ri.eta.head<2>() - ri.eta_d.head<2>()).norm();
      const double heading_error = std::abs(wrap_angle_rad(ri.eta(2) - ri.eta_d(2)));
      for (int k = 0; k < 3; ++k) {
        if (sample.t_s >= thresholds_s[k]) {
          max_pos_after[k] = worst_max(max_pos_after[k], pos_error);
          ++count_after[k];
        }
      }
      if (sample.t_s >= 10.0) max_heading_after_10 = worst_max(max_heading_after_10, heading_error);
      for (std::size_t b = a + 1; b < sample.rows.size(); ++b) {
        const TrajectoryRow& rj = *sample.rows[b];
        const Vector2 relative = ri.eta.head<2>() - rj.eta.head<2>();
        min_pair = worst_min(min_pair, relative.norm());
        ++pairs;
        if (sample.t_s >= 10.0) {
          ++pairs_after_10;
          const Vector2 desired = formation_.offset(ri.vessel, sample.t_s) - formation_.offset(rj.vessel, sample.t_s);
          max_formation_after_10 = worst_max(max_formation_after_10, (relative - desired).norm());
        }
      }
    }
  }

  double final_pos_error = 0.0;
  std::vector<double> final_distances;
  if (!samples.empty()) {
    const Sample& last = samples.back();
    const TrajectoryRow* first_vessel = nullptr;
    for (const TrajectoryRow* row : last.rows) {
      final_pos_error = worst_max(final_pos_error, (row->eta.head<2>() - row->eta_d.head<2>()).norm());
      if (row->vessel == 1) first_vessel = row;
    }
    for (const TrajectoryRow* row : last.rows) {
      if (first_vessel != nullptr && row != first_vessel) {
        final_distances.push_back((row->eta.head<2>() - first_vessel->eta.head<2>()).norm());
      }
    }
  }

  std::vector<Metric> out;
  out.push_back(windowed("min_pairwise_distance_m", min_pair, pairs + (separation_seen_ ? 1 : 0),
                         "no two vessels at one sample time"));
  out.push_back(windowed("max_pos_error_after_10s_m", max_pos_after[0], count_after[0], "no sample at or after 10 s", 10.0));
  out.push_back(windowed("max_pos_error_after_30s_m", max_pos_after[1], count_after[1], "no sample at or after 30 s", 30.0));
  out.push_back(windowed("max_pos_error_after_60s_m", max_pos_after[2], count_after[2], "no sample at or after 60 s", 60.0));
  out.push_back(windowed("max_heading_error_after_10s_rad", max_heading_after_10, count_after[0],
                         "no sample at or after 10 s", 10.0));
  out.push_back(windowed("final_pos_error_m", final_pos_error, samples.size(), "no sample"));
  out.push_back(windowed("max_formation_error_after_10s_m", max_formation_after_10, pairs_after_10,
                         "no two vessels at one sample time at or after 10 s", 10.0));
  out.push_back(Metric{"final_distances_from_vessel1_m", final_distances, true,
                       final_distances.empty() ? "no last sample with vessel 1 and another vessel" : ""});
  if (!lyapunov_.empty()) {
    double max_increase = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < lyapunov_.size(); ++k) {
      max_increase = worst_max(max_increase, lyapunov_[k].second - lyapunov_[k - 1].second);
    }
    out.push_back(scalar("lyapunov_initial", lyapunov_.front().second));
    out.push_back(windowed("lyapunov_max_increase", max_increase, lyapunov_.size() - 1, "fewer than two Lyapunov samples"));
    out.push_back(windowed("lyapunov_max_increase_relative", max_increase / lyapunov_.front().second,
                           lyapunov_.size() - 1, "fewer than two Lyapunov samples"));
  }
  if (!samples.empty()) out.push_back(scalar("sim_time_s", samples.back().t_s));
  return out;
}

bool RunRecorder::write_trajectory_csv(const std::string& path, std::string& error) const {
  std::ofstream file(path);
  if (!file) {
    error = path + ": cannot open for writing";
    return false;
  }
  file << kTrajectoryHeader << '\n';
  char line[512];
  for (const TrajectoryRow& r : rows_) {
    std::snprintf(line, sizeof(line),
                  "%.6f,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r.t_s,
                  r.vessel, r.eta(0), r.eta(1), r.eta(2), r.nu(0), r.nu(1), r.nu(2), r.eta_d(0), r.eta_d(1),
                  r.eta_d(2), r.tau_n(0), r.tau_n(1), r.tau_n(2));
    file << line;
  }
  if (!file) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

bool RunRecorder::write_lyapunov_csv(const std::string& path, std::string& error) const {
  std::ofstream file(path);
  if (!file) {
    error = path + ": cannot open for writing";
    return false;
  }
  file << "t_s,v2\n";
  char line[64];
  for (const auto& [t_s, v2] : lyapunov_) {
    std::snprintf(line, sizeof(line), "%.6f,%.12g\n", t_s, v2);
    file << line;
  }
  return static_cast<bool>(file);
}

std::vector<CheckResult> evaluate_checks(const std::vector<Metric>& metrics,
                                         const std::vector<MetricCheck>& checks, double planned_duration_s) {
  std::vector<CheckResult> results;
  for (const MetricCheck& check : checks) {
    CheckResult result;
    result.metric = check.metric;
    const auto found = std::find_if(metrics.begin(), metrics.end(),
                                    [&](const Metric& m) { return m.name == check.metric; });
    std::ostringstream bound;
    bool pass = found != metrics.end() && !found->values.empty();
    if (pass) result.value = *found;
    if (found == metrics.end()) result.note = "the metric is missing";
    else if (found->values.empty())
      result.note = "no value: " + (found->empty_window.empty() ? std::string("its window was empty") : found->empty_window);
    if (found != metrics.end() && found->values.empty() && found->window_start_s > planned_duration_s) {
      result.applicable = false;
      result.note = "not applicable: the run was planned to end (" + number_text(planned_duration_s) +
                    " s) before its window starts (" + number_text(found->window_start_s) + " s)";
    }
    if (!check.target.empty()) {
      bound << "within " << check.tolerance << " of [";
      for (std::size_t k = 0; k < check.target.size(); ++k) bound << (k ? ", " : "") << check.target[k];
      bound << "]";
      pass = pass && found->values.size() == check.target.size();
      for (std::size_t k = 0; pass && k < check.target.size(); ++k) {
        pass = std::abs(found->values[k] - check.target[k]) <= check.tolerance;
      }
    }
    if (check.min) {
      bound << (bound.tellp() > 0 ? " and " : "") << ">= " << *check.min;
      for (std::size_t k = 0; pass && k < found->values.size(); ++k) pass = found->values[k] >= *check.min;
    }
    if (check.max) {
      bound << (bound.tellp() > 0 ? " and " : "") << "<= " << *check.max;
      for (std::size_t k = 0; pass && k < found->values.size(); ++k) pass = found->values[k] <= *check.max;
    }
    // NaN compares false above only for >=/<=; make it explicit.
    for (std::size_t k = 0; pass && k < found->values.size(); ++k) pass = std::isfinite(found->values[k]);
    result.pass = pass || !result.applicable;  // not applicable: counts against nothing (pass null in the JSON)
    result.bound = bound.str();
    results.push_back(result);
  }
  return results;
}

bool write_metrics_json(const std::string& path, const std::string& scenario_name,
                        const std::vector<std::pair<std::string, std::string>>& info,
                        const std::vector<Metric>& metrics, const std::vector<CheckResult>& checks,
                        std::string& error, const std::vector<std::pair<std::string, std::string>>& json_values) {
  std::ofstream file(path);
  if (!file) {
    error = path + ": cannot open for writing";
    return false;
  }
  bool all_pass = true;
  for (const CheckResult& c : checks) all_pass = all_pass && c.pass;
  ordered_json doc = {{"scenario", scenario_name}, {"info", ordered_json::object()}};
  for (const auto& [key, value] : info) doc["info"][key] = value;
  for (const Metric& m : metrics) doc[m.name] = metric_value(m);
  for (const auto& [name, text] : json_values) doc[name] = ordered_json::parse(text);
  ordered_json list = ordered_json::array();
  for (const CheckResult& c : checks) {
    ordered_json check = {{"metric", c.metric},
                          {"pass", c.applicable ? ordered_json(c.pass) : ordered_json(nullptr)},
                          {"value", c.value.values.empty() ? ordered_json(nullptr) : metric_value(c.value)},
                          {"bound", c.bound}};
    if (!c.applicable) check["applicable"] = false;
    if (!c.note.empty()) check["note"] = c.note;
    list.push_back(check);
  }
  doc["checks"] = list;
  doc["pass"] = all_pass;
  file << doc.dump(2) << '\n';
  if (!file) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace flotilla
