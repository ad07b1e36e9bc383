// The inter-vessel potential U_ob of control-law.md section 3 as a function of U_ij = 0.5 |g_ij|^2,
// with its first two derivatives with respect to U_ij. Two kinds:
//   global (the paper's): U_ob = 1/U + U / U_l^2, minimum at U = U_l = 0.5 |l_i - l_j|^2,
//                         infinite at contact;
//   local: flat (zero) beyond a sensing radius R, infinite at contact, C2 at R:
//          U_ob = (U_R - U)^3 / (U_R^2 U) for U < U_R = 0.5 R^2, else 0.
// Pure, no heap.
#pragma once

namespace flotilla {

enum class PotentialKind { kGlobal, kLocal };

struct PotentialSpec {
  PotentialKind kind = PotentialKind::kGlobal;
  bool include_heading = false;  // the paper's full-eta form: g_ij = eta_i - eta_j (E = I)
  double sensing_radius_m = 0.0;  // local kind only
};

struct PotentialValue {
  double value = 0.0;   // U_ob
  double first = 0.0;   // dU_ob / dU
  double second = 0.0;  // d2U_ob / dU2
};

// U: 0.5 |g_ij|^2; desired_u: U_ijl = 0.5 |l_i - l_j|^2 (global kind). Requires u > 0.
PotentialValue evaluate_potential(const PotentialSpec& spec, double u, double desired_u) noexcept;

}  // namespace flotilla
