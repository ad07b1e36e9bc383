// The record of one run, in the formats every Flotilla run writes:
//   trajectory.csv  one row per vessel at every sample time (header kTrajectoryHeader)
//   lyapunov.csv    t_s,v2 (runs that can evaluate the Lyapunov function)
//   metrics.json    the metrics of the run and the verdict of the scenario's checks
// Used by the offline reproduction and by the gateway, so both report alike.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/results/metric_check.hpp"
#include "firmware/control/formation_schedule.hpp"
#include "model/kinematics.hpp"

namespace flotilla {

inline constexpr const char* kTrajectoryHeader =
    "t_s,vessel,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,x_d_m,y_d_m,psi_d_rad,tau_x_n,tau_y_n,tau_n_nm";

struct TrajectoryRow {
  double t_s = 0.0;
  std::int32_t vessel = 0;  // 1..N
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  Pose eta_d = Pose::Zero();
  Vector3 tau_n = Vector3::Zero();
};

// One named metric: a number, or a list of numbers. A metric over a window with no data has no
// value (null in metrics.json, and every check on it fails); `empty_window` says which window.
struct Metric {
  std::string name;
  std::vector<double> values;
  bool is_list = false;
  std::string empty_window;  // set when values is empty: e.g. "no sample at or after 30 s"
  double window_start_s = 0.0;  // a window "at or after t": t (a run planned shorter cannot fill it)
};

struct CheckResult {
  std::string metric;
  bool pass = false;
  std::string bound;  // e.g. "<= 0.1", ">= 3.5", "within 0.05 of [4.472, 7.211, 4]"
  Metric value;
  std::string note;  // why a check failed without a comparison: the metric missing, or its window empty
  // false: the metric's window starts after the run's planned end (a run planned shorter than the
  // check's window): neither passed nor failed, shown as such (pass null in metrics.json)
  bool applicable = true;
};

class RunRecorder {
 public:
  // The formation (offsets over time) that the formation error is measured against.
  explicit RunRecorder(const FormationSchedule& formation);

  // A row of trajectory.csv. Rows of one sample time are added together, vessel 1 first.
  void add_row(const TrajectoryRow& row);

  // The separation of the fleet at a (finer) instant, for min_pairwise_distance_m.
  void track_separation(const std::vector<Vector2>& positions_m);

  void add_lyapunov(double t_s, double v2);

  // The metrics of the rows, separations and Lyapunov values recorded so far.
  std::vector<Metric> metrics() const;

  bool write_trajectory_csv(const std::string& path, std::string& error) const;
  bool write_lyapunov_csv(const std::string& path, std::string& error) const;

  const std::vector<TrajectoryRow>& rows() const { return rows_; }
  // Every vessel's (x, y) in the rows of sample time t_s (exactly), vessel 1 first.
  std::vector<Vector2> positions_at(double t_s) const;

 private:
  FormationSchedule formation_;
  std::vector<TrajectoryRow> rows_;
  std::vector<std::pair<double, double>> lyapunov_;
  double min_separation_m_ = 0.0;
  bool separation_seen_ = false;
};

// Checks each bound of `checks` against `metrics`. A check whose metric is missing, or has no
// value (its window was empty), fails, with a note that says so; but one whose window starts after
// planned_duration_s (the run was planned to end before it) is not applicable, and says so.
std::vector<CheckResult> evaluate_checks(const std::vector<Metric>& metrics,
                                         const std::vector<MetricCheck>& checks,
                                         double planned_duration_s = std::numeric_limits<double>::infinity());

// Writes metrics.json: {"scenario": ..., "info": {...}, <metrics...>, "checks": [...], "pass": bool}.
bool write_metrics_json(const std::string& path, const std::string& scenario_name,
                        const std::vector<std::pair<std::string, std::string>>& info,
                        const std::vector<Metric>& metrics, const std::vector<CheckResult>& checks,
                        std::string& error,
                        const std::vector<std::pair<std::string, std::string>>& json_values = {});

}  // namespace flotilla
