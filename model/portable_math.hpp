// Portable elementary functions: the same bits on a Linux host (glibc) and on a bare-metal
// Cortex-M7 (newlib), where the C libraries' sin, cos, exp, tanh, atan2 and hypot may differ in
// the last bit. Plain IEEE-754 double arithmetic only (+ - * /, sqrt), exact helpers (ldexp,
// frexp, floor, nearbyint, fabs) and integer arithmetic; no long double, no FMA (the
// project builds with -ffp-contract=off), no platform tables. Round-to-nearest, subnormals kept
// (the M7 must run with FPSCR.FZ = 0, the reset default).
//
// Accuracy against glibc, measured by tests/unit/portable_math_test.cpp: see model/README.md.
// Special values follow C99 Annex F: a NaN argument is returned as it came (no arithmetic on it,
// so its bits do not depend on the platform's NaN propagation); a NaN made from a non-NaN
// argument (sin(inf)) is std::numeric_limits<double>::quiet_NaN().
// Pure, noexcept, no heap, no state.
#pragma once

namespace flotilla::pmath {

double sin(double x_rad) noexcept;
double cos(double x_rad) noexcept;
double exp(double x) noexcept;
double tanh(double x) noexcept;
double atan2(double y, double x) noexcept;  // in [-pi, pi], quadrant and signed zeros as C99
double hypot(double x, double y) noexcept;  // sqrt(x^2 + y^2) without overflow; inf wins over NaN

}  // namespace flotilla::pmath
