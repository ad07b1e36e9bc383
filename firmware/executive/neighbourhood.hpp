// Who a vessel listens to under the local potential: the radii of its neighbourhood, defined
// once for the control law's table (the executive), the lockstep tick gate (harness/) and the
// middleware's filter (firmware/comms). With the local potential a vessel farther than the
// sensing radius R adds exactly nothing to the law, so a vessel needs the states of the vessels
// near it only, and the fleet's traffic grows with the neighbourhood instead of the fleet.
//
//   table  max(R, obstacle radius)   the law's neighbour table takes the vessels within it (a
//                                    silent one within it is an obstacle; beyond it, forgotten)
//   gate   table + margin / 2        lockstep waits for the NavState of the vessels last heard
//                                    within it (one tick moves a vessel centimetres)
//   filter table + margin            the middleware delivers a NavState sent from within this of
//                                    the filter's centre, which follows the vessel: it moves to the
//                                    vessel's position once the vessel is margin / 4 away
//
// So the filter's disk covers the gate's with margin / 4 to spare: a vessel within the gate
// radius is delivered as long as the filter's update reaches the writers before this vessel has
// moved another margin / 4. Pure, no heap.
#pragma once

#include <algorithm>

namespace flotilla {

struct Neighbourhood {
  double table_radius_m = 0.0;  // 0: not limited, every vessel of the mission (the global potential)
  double margin_m = 3.0;

  bool limited() const noexcept { return table_radius_m > 0.0; }
  double gate_radius_m() const noexcept { return table_radius_m + 0.5 * margin_m; }
  double filter_radius_m() const noexcept { return table_radius_m + margin_m; }
  double recentre_distance_m() const noexcept { return 0.25 * margin_m; }

  // Within `radius` of each other (planar), squared to avoid a root: false for NaN.
  static bool within(double dx, double dy, double radius) noexcept { return dx * dx + dy * dy <= radius * radius; }
};

// The neighbourhood a sensing radius and an obstacle radius give; sensing_radius_m 0: not limited.
inline Neighbourhood neighbourhood_for(double sensing_radius_m, double obstacle_radius_m, double margin_m) noexcept {
  Neighbourhood n;
  n.table_radius_m = sensing_radius_m > 0.0 ? std::max(sensing_radius_m, obstacle_radius_m) : 0.0;
  n.margin_m = margin_m;
  return n;
}

}  // namespace flotilla
