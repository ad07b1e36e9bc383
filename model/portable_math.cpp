// Portable elementary functions (portable_math.hpp); the methods and the measured accuracy are
// in model/README.md. Coefficients: Chebyshev fits (mpmath.chebyfit, 300-bit arithmetic) rounded
// to double; the constants are pi/2, ln 2, atan(i/16) and 2/pi to the digits shown.
#include "model/portable_math.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace flotilla::pmath {
namespace {

struct DD {  // an unevaluated sum hi + lo, |lo| <= ulp(hi)
  double hi;
  double lo;
};

DD two_sum(double a, double b) noexcept {  // exact: a + b = hi + lo
  const double s = a + b;
  const double bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}

DD fast_two_sum(double a, double b) noexcept {  // exact when |a| >= |b| (or a == 0)
  const double s = a + b;
  return {s, b - (s - a)};
}

DD split(double a) noexcept {  // Veltkamp: a = hi + lo, each with at most 26 significant bits
  const double c = 134217729.0 * a;  // 2^27 + 1
  const double hi = c - (c - a);
  return {hi, a - hi};
}

DD two_prod(double a, double b) noexcept {  // Dekker, exact: a * b = hi + lo (no FMA)
  const double p = a * b;
  const DD as = split(a);
  const DD bs = split(b);
  return {p, ((as.hi * bs.hi - p) + as.hi * bs.lo + as.lo * bs.hi) + as.lo * bs.lo};
}

template <std::size_t N>
double horner(const std::array<double, N>& c, double z) noexcept {
  double p = c[N - 1];
  for (std::size_t i = N - 1; i-- > 0;) p = c[i] + z * p;
  return p;
}

// y 2^k with one rounding, y in [0.5, 2): exact for normal results; a subnormal result is
// rounded once by an IEEE multiply (not left to the library's ldexp).
double scale_pow2(double y, int k) noexcept {
  if (k < -1021) return std::ldexp(y, k + 54) * 0x1p-54;
  return std::ldexp(y, k);
}

constexpr double kPio2Hi = 0x1.921fb54442d18p+0;
constexpr double kPio2Lo = 0x1.1a62633145c07p-54;
constexpr double kPiHi = 0x1.921fb54442d18p+1;
constexpr double kPiLo = 0x1.1a62633145c07p-53;
constexpr double kPio4 = 0x1.921fb54442d18p-1;
constexpr double kThreePio4 = 0x1.2d97c7f3321d2p+1;

// ---------------------------------------------------------------- sin, cos

// (sin r - r) / r^3 and (cos r - 1 + r^2/2) / r^4 in z = r^2, |r| <= 0.7854.
constexpr std::array<double, 7> kSin = {
    -0x1.5555555555555p-3, 0x1.1111111111110p-7,  -0x1.a01a01a019938p-13, 0x1.71de3a5460946p-19,
    -0x1.ae645412c3273p-26, 0x1.61217f09bcb04p-33, -0x1.ab17d2facc8bdp-41};
constexpr std::array<double, 7> kCos = {
    0x1.5555555555555p-5,  -0x1.6c16c16c16c16p-10, 0x1.a01a01a019d0ap-16, -0x1.27e4fb7712d5cp-22,
    0x1.1eed8deb96ac2p-29, -0x1.9394ba0b4568bp-37, 0x1.ab785a140453dp-45};

constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kPio2Part1 = 0x1.921fb544p+0;         // 33 bits: n * part1 exact for n < 2^20
constexpr double kPio2Part2 = 0x1.0b4611a6p-34;        // 33 bits
constexpr double kPio2Part3 = 0x1.3198a2e037073p-69;   // pi/2 - part1 - part2 - part3 ~ 1e-37
constexpr double kCodyWaiteLimit = 0x1p17;

// 2/pi = sum_k kTwoOverPiLimbs[k-1] 2^(-32 k), enough limbs for every finite double.
constexpr std::array<std::uint32_t, 40> kTwoOverPiLimbs = {
    0xA2F9836Eu, 0x4E441529u, 0xFC2757D1u, 0xF534DDC0u, 0xDB629599u, 0x3C439041u, 0xFE5163ABu,
    0xDEBBC561u, 0xB7246E3Au, 0x424DD2E0u, 0x06492EEAu, 0x09D1921Cu, 0xFE1DEB1Cu, 0xB129A73Eu,
    0xE88235F5u, 0x2EBB4484u, 0xE99C7026u, 0xB45F7E41u, 0x3991D639u, 0x835339F4u, 0x9C845F8Bu,
    0xBDF9283Bu, 0x1FF897FFu, 0xDE05980Fu, 0xEF2F118Bu, 0x5A0A6D1Fu, 0x6D367ECFu, 0x27CB09B7u,
    0x4F463F66u, 0x9E5FEA2Du, 0x7527BAC7u, 0xEBE5F17Bu, 0x3D0739F7u, 0x8A5292EAu, 0x6BFB5FB1u,
    0x1F8D5D08u, 0x56033046u, 0xFC7B6BABu, 0xF0CFBC20u, 0x9AF4361Du};

struct Reduced {  // x = quadrant pi/2 + hi + lo (mod 2 pi)
  double hi;
  double lo;
  int quadrant;
};

Reduced reduce_cody_waite(double ax) noexcept {  // 0 <= ax < 2^17
  const double n = std::nearbyint(ax * kTwoOverPi);
  const double a = ax - n * kPio2Part1;  // exact: n * part1 exact, and it cancels ax's top bits
  const DD s = two_sum(a, -(n * kPio2Part2));  // n * part2 exact
  const DD r = two_sum(s.hi, s.lo - n * kPio2Part3);
  return {r.hi, r.lo, static_cast<int>(n) & 3};
}

constexpr int kPayneHanekLimbs = 8;
using PhProduct = std::array<std::uint32_t, kPayneHanekLimbs + 4>;  // m * limbs, room to read

// Bits [pos, pos + 64) of the little-endian multi-limb integer p.
std::uint64_t bits64(const PhProduct& p, int pos) noexcept {
  const auto q = static_cast<std::size_t>(pos / 32);
  const int sh = pos % 32;
  const std::uint64_t low = (static_cast<std::uint64_t>(p[q + 1]) << 32) | p[q];
  if (sh == 0) return low;
  return (low >> sh) | (static_cast<std::uint64_t>(p[q + 2]) << (64 - sh));
}

double u53_to_double(std::uint64_t v) noexcept {  // v < 2^53: exact, without a 64-bit conversion
  return static_cast<double>(static_cast<std::uint32_t>(v >> 32)) * 0x1p32 +
         static_cast<double>(static_cast<std::uint32_t>(v));
}

// ax * 2/pi = P 2^(s - 224) with P = m * (8 limbs of 2/pi from limb k0 on), s = e - 32 k0 <= 1:
// the limbs before k0 only add multiples of 4, those after it less than 2^(s - 171). Takes the
// quadrant (mod 4) and 128 bits of fraction (cancellation in the worst double leaves 66 of
// them), rounds to the nearest quadrant, and multiplies the fraction by pi/2 in double-double.
Reduced reduce_payne_hanek(double ax) noexcept {  // 2^17 <= ax < inf
  int exponent = 0;
  const double f = std::frexp(ax, &exponent);  // ax = f 2^exponent, f in [0.5, 1)
  const double m_hi_d = std::floor(std::ldexp(f, 21));
  const auto m_hi = static_cast<std::uint32_t>(m_hi_d);
  const auto m_lo = static_cast<std::uint32_t>(std::ldexp(f, 53) - m_hi_d * 0x1p32);
  const int e = exponent - 53;  // ax = m 2^e, m = m_hi 2^32 + m_lo
  const int k0 = e < 2 ? 1 : (e - 2) / 32 + 1;
  const int point = 32 * (kPayneHanekLimbs - 1) - (e - 32 * k0);  // the binary point of P

  PhProduct p{};
  const std::array<std::uint32_t, 2> m = {m_lo, m_hi};
  for (std::size_t j = 0; j < static_cast<std::size_t>(kPayneHanekLimbs); ++j) {
    const std::uint64_t g = kTwoOverPiLimbs[static_cast<std::size_t>(k0 + kPayneHanekLimbs - 2) - j];
    std::uint64_t carry = 0;
    for (std::size_t t = 0; t < 2; ++t) {
      const std::uint64_t cur = g * m[t] + p[j + t] + carry;
      p[j + t] = static_cast<std::uint32_t>(cur);
      carry = cur >> 32;
    }
    p[j + 2] = static_cast<std::uint32_t>(carry);
  }
  auto n = static_cast<int>(bits64(p, point) & 3u);
  std::uint64_t f_hi = bits64(p, point - 64);
  std::uint64_t f_lo = bits64(p, point - 128);
  const bool negative = (f_hi >> 63) != 0;  // fraction >= 1/2: round up, keep 1 - fraction
  if (negative) {
    n += 1;
    f_lo = ~f_lo + 1u;
    f_hi = ~f_hi + (f_lo == 0 ? 1u : 0u);
  }
  int z = 0;  // normalise: the top bit of f_hi set
  if (f_hi == 0) {
    f_hi = f_lo;
    f_lo = 0;
    z = 64;
  }
  if (f_hi == 0) return {0.0, 0.0, n & 3};
  while ((f_hi >> 63) == 0) {
    f_hi = (f_hi << 1) | (f_lo >> 63);
    f_lo <<= 1;
    ++z;
  }
  const double frac_hi = std::ldexp(u53_to_double(f_hi >> 11), -53 - z);
  const double frac_lo = std::ldexp(u53_to_double(((f_hi & 0x7FFu) << 42) | (f_lo >> 22)), -106 - z);
  const DD prod = two_prod(frac_hi, kPio2Hi);
  const DD r = fast_two_sum(prod.hi, prod.lo + (frac_hi * kPio2Lo + frac_lo * kPio2Hi));
  return negative ? Reduced{-r.hi, -r.lo, n & 3} : Reduced{r.hi, r.lo, n & 3};
}

Reduced reduce_pio2(double ax) noexcept {  // ax finite, >= 0
  if (ax <= kPio4) return {ax, 0.0, 0};
  if (ax < kCodyWaiteLimit) return reduce_cody_waite(ax);
  return reduce_payne_hanek(ax);
}

double sin_kernel(double r, double r_lo) noexcept {  // sin(r + r_lo), |r| <~ pi/4
  const double z = r * r;
  return r + (r_lo * (1.0 - 0.5 * z) + (z * r) * horner(kSin, z));
}

double cos_kernel(double r, double r_lo) noexcept {  // cos(r + r_lo) = 1 - r^2/2 + r^4 C(r^2) - r r_lo
  const DD z = two_prod(r, r);
  const double hz = 0.5 * z.hi;
  const double w = 1.0 - hz;
  const double tail = ((1.0 - w) - hz) - 0.5 * z.lo;  // the rounding of 1 - hz, exactly
  return w + (tail + (z.hi * z.hi * horner(kCos, z.hi) - r * r_lo));
}

// ---------------------------------------------------------------- exp

// (e^r - 1 - r - r^2/2) / r^3, |r| <= 0.3467.
constexpr std::array<double, 11> kExp = {
    0x1.5555555555555p-3,  0x1.5555555555556p-5,  0x1.1111111111111p-7,  0x1.6c16c16c162cfp-10,
    0x1.a01a01a019b27p-13, 0x1.a01a01a6db488p-16, 0x1.71de3a5906976p-19, 0x1.27e4db5bb725ap-22,
    0x1.ae643440b654bp-26, 0x1.1f7315649f2d7p-29, 0x1.61b2cab08aa6ap-33};
constexpr double kInvLn2 = 0x1.71547652b82fep+0;
constexpr double kLn2Part1 = 0x1.62e42fefa38p-1;  // 42 bits: k * part1 exact for |k| < 2^11
constexpr double kLn2Part2 = 0x1.ef35793c7673p-45;
constexpr double kExpOverflow = 0x1.62e42fefa39efp+9;  // the largest x with e^x finite
constexpr double kExpUnderflow = -746.0;               // e^x < 2^-1075 below: 0

struct ExpParts {  // e^x = (hi + lo) 2^k, hi in [0.7, 1.42]
  DD v;
  int k;
};

ExpParts exp_parts(double x) noexcept {  // |x| <= 746
  const double k = std::nearbyint(x * kInvLn2);
  const double hi = x - k * kLn2Part1;  // exact
  const double lo = k * kLn2Part2;
  const double r = hi - lo;
  const double r_err = (hi - r) - lo;
  const double z = r * r;
  const double small = z * (0.5 + r * horner(kExp, r)) + r_err * (1.0 + r);
  const DD s = fast_two_sum(1.0, r);
  return {fast_two_sum(s.hi, s.lo + small), static_cast<int>(k)};
}

// ---------------------------------------------------------------- tanh

// (tanh x - x) / x^3 in z = x^2, |x| <= 0.625.
constexpr std::array<double, 12> kTanh = {
    -0x1.5555555555555p-2, 0x1.11111111110a8p-3,  -0x1.ba1ba1ba0f126p-5, 0x1.664f487e0a749p-6,
    -0x1.226e3473dce5cp-7, 0x1.d6d39ae3905e2p-9,  -0x1.7d9f6f23e8682p-10, 0x1.3526e9ed54da1p-11,
    -0x1.f243823c8c981p-13, 0x1.8445870f6fe41p-14, -0x1.05bbdae896297p-15, 0x1.b33642a122cddp-18};
constexpr double kTanhPolyLimit = 0.625;
constexpr double kTanhOne = 22.0;  // tanh rounds to 1 beyond

double tanh_large(double ax) noexcept {  // 1 - 2 / (e^{2 ax} + 1), 0.625 <= ax <= 22
  const ExpParts e = exp_parts(2.0 * ax);
  const double e_hi = std::ldexp(e.v.hi, e.k);  // exact, k in [1, 64]
  const double e_lo = std::ldexp(e.v.lo, e.k);
  const DD d = fast_two_sum(e_hi, 1.0);          // e_hi > 3
  const double d_lo = d.lo + e_lo;
  const double q_hi = 2.0 / d.hi;
  const DD m = two_prod(q_hi, d.hi);
  const double q_lo = (((2.0 - m.hi) - m.lo) - q_hi * d_lo) / d.hi;  // 2/d = q_hi + q_lo
  const DD w = fast_two_sum(1.0, -q_hi);
  return w.hi + (w.lo - q_lo);
}

// ---------------------------------------------------------------- atan2

// (atan v - v) / v^3 in z = v^2, |v| <= 1/8.
constexpr std::array<double, 7> kAtan = {
    -0x1.5555555555555p-2, 0x1.999999999983ap-3, -0x1.249249243a5acp-3, 0x1.c71c70beeee43p-4,
    -0x1.745c5a1714aa0p-4, 0x1.3ace00bb6092bp-4, -0x1.0445c632520d8p-4};
// atan(i/16), i = 0..16, as hi + lo.
constexpr std::array<DD, 17> kAtanTable = {{
    {0.0, 0.0},
    {0x1.ff55bb72cfdeap-5, -0x1.c934d86d23f1dp-60}, {0x1.fd5ba9aac2f6ep-4, -0x1.cd37686760c17p-59},
    {0x1.7b97b4bce5b02p-3, 0x1.347b0b4f881cap-58},  {0x1.f5b75f92c80ddp-3, 0x1.8ab6e3cf7afbdp-57},
    {0x1.362773707ebccp-2, -0x1.963a544b672d8p-57}, {0x1.6f61941e4def1p-2, -0x1.c63aae6f6e918p-56},
    {0x1.a64eec3cc23fdp-2, -0x1.24dec1b50b7ffp-56}, {0x1.dac670561bb4fp-2, 0x1.a2b7f222f65e2p-56},
    {0x1.0657e94db30d0p-1, -0x1.d5b495f6349e6p-56}, {0x1.1e00babdefeb4p-1, -0x1.928df287a668fp-58},
    {0x1.345f01cce37bbp-1, 0x1.1021137c71102p-55},  {0x1.4978fa3269ee1p-1, 0x1.2419a87f2a458p-56},
    {0x1.5d58987169b18p-1, 0x1.0028e4bc5e7cap-57},  {0x1.700a7c5784634p-1, -0x1.8c34d25aadef6p-56},
    {0x1.819d0b7158a4dp-1, -0x1.bf76229d3b917p-56}, {0x1.921fb54442d18p-1, 0x1.1a62633145c07p-55},
}};

DD atan_unit(double t, double t_lo) noexcept {  // atan(t + t_lo), 2^-28 <= t <= 1
  std::size_t i = 0;
  double u = t;
  double u_lo = t_lo;
  if (t >= 0.125) {  // u = (t - c) / (1 + t c), c = i/16, |u| <= 1/32
    i = static_cast<std::size_t>(std::nearbyint(16.0 * t));
    const double c = static_cast<double>(i) * 0.0625;
    const DD tc = two_prod(t, c);
    const DD den = fast_two_sum(1.0, tc.hi);
    const double den_lo = den.lo + tc.lo;
    const double num = t - c;  // exact (Sterbenz)
    u = num / den.hi;
    const DD m = two_prod(u, den.hi);
    u_lo = (((num - m.hi) - m.lo) - u * den_lo + t_lo) / den.hi;
  }
  const double z = u * u;
  const DD a = two_sum(kAtanTable[i].hi, u);
  return {a.hi, a.lo + (kAtanTable[i].lo + (u * z * horner(kAtan, z) + u_lo))};
}

double atan2_finite(double ay, double ax, bool x_neg) noexcept {  // ay > 0, both finite
  const bool swap = ay > ax;
  const double num = swap ? ax : ay;
  const double den = swap ? ay : ax;
  const double t = num / den;  // in [0, 1]
  DD a{t, 0.0};
  if (t >= 0x1p-28) {  // t + t_lo = num / den; scaled so that Dekker's product cannot overflow
    int e = 0;
    std::frexp(den, &e);
    const double num_s = std::ldexp(num, -e);
    const double den_s = std::ldexp(den, -e);
    const DD m = two_prod(t, den_s);
    a = atan_unit(t, ((num_s - m.hi) - m.lo) / den_s);
  }
  // theta = K + s atan(t): K = 0 (x > 0, |y| <= |x|), pi/2 (|y| > |x|), pi (x < 0, |y| <= |x|).
  const double s = (swap == x_neg) ? 1.0 : -1.0;
  const double k_hi = swap ? kPio2Hi : (x_neg ? kPiHi : 0.0);
  const double k_lo = swap ? kPio2Lo : (x_neg ? kPiLo : 0.0);
  const DD h = two_sum(k_hi, s * a.hi);
  return h.hi + (h.lo + (k_lo + s * a.lo));
}

}  // namespace

double sin(double x_rad) noexcept {
  if (std::isnan(x_rad)) return x_rad;
  if (std::isinf(x_rad)) return std::numeric_limits<double>::quiet_NaN();
  const Reduced r = reduce_pio2(std::fabs(x_rad));
  double v = 0.0;
  switch (r.quadrant) {
    case 0: v = sin_kernel(r.hi, r.lo); break;
    case 1: v = cos_kernel(r.hi, r.lo); break;
    case 2: v = -sin_kernel(r.hi, r.lo); break;
    default: v = -cos_kernel(r.hi, r.lo); break;
  }
  return std::signbit(x_rad) ? -v : v;  // odd, bit for bit
}

double cos(double x_rad) noexcept {
  if (std::isnan(x_rad)) return x_rad;
  if (std::isinf(x_rad)) return std::numeric_limits<double>::quiet_NaN();
  const Reduced r = reduce_pio2(std::fabs(x_rad));  // even, bit for bit
  switch (r.quadrant) {
    case 0: return cos_kernel(r.hi, r.lo);
    case 1: return -sin_kernel(r.hi, r.lo);
    case 2: return -cos_kernel(r.hi, r.lo);
    default: return sin_kernel(r.hi, r.lo);
  }
}

double exp(double x) noexcept {
  if (std::isnan(x)) return x;
  if (x > kExpOverflow) return std::numeric_limits<double>::infinity();
  if (x < kExpUnderflow) return 0.0;
  const ExpParts e = exp_parts(x);
  return scale_pow2(e.v.hi, e.k);
}

double tanh(double x) noexcept {
  if (std::isnan(x)) return x;
  const double ax = std::fabs(x);
  if (ax < 0x1p-28) return x;  // tanh x = x (1 - x^2/3 ...) rounds to x; keeps -0
  double t = 1.0;
  if (ax < kTanhPolyLimit) {
    const double z = ax * ax;
    t = ax + ax * z * horner(kTanh, z);
  } else if (ax <= kTanhOne) {
    t = tanh_large(ax);
  }
  return std::signbit(x) ? -t : t;  // odd, bit for bit
}

double atan2(double y, double x) noexcept {
  if (std::isnan(x)) return x;
  if (std::isnan(y)) return y;
  const bool x_neg = std::signbit(x);
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  double theta = 0.0;
  if (ay == 0.0) {
    theta = x_neg ? kPiHi : 0.0;  // atan2(+-0, -0 or x < 0) = +-pi; atan2(+-0, +0 or x > 0) = +-0
  } else if (std::isinf(ay)) {
    theta = std::isinf(ax) ? (x_neg ? kThreePio4 : kPio4) : kPio2Hi;
  } else if (std::isinf(ax)) {
    theta = x_neg ? kPiHi : 0.0;
  } else {
    theta = atan2_finite(ay, ax, x_neg);
  }
  return std::signbit(y) ? -theta : theta;  // odd in y, bit for bit
}

double hypot(double x, double y) noexcept {
  if (std::isinf(x) || std::isinf(y)) return std::numeric_limits<double>::infinity();
  if (std::isnan(x)) return x;
  if (std::isnan(y)) return y;
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  const double big = ax < ay ? ay : ax;
  const double small = ax < ay ? ax : ay;
  if (big == 0.0) return 0.0;
  int e = 0;
  std::frexp(big, &e);
  const double b = std::ldexp(big, -e);  // in [0.5, 1)
  const double s = std::ldexp(small, -e);
  const DD b2 = two_prod(b, b);
  const DD s2 = two_prod(s, s);
  const DD sum = fast_two_sum(b2.hi, s2.hi);
  const double sum_lo = sum.lo + (b2.lo + s2.lo);
  double r = std::sqrt(sum.hi);
  const DD rr = two_prod(r, r);
  r += (((sum.hi - rr.hi) - rr.lo) + sum_lo) / (2.0 * r);  // one Newton step on the exact sum
  return scale_pow2(r, e);
}

}  // namespace flotilla::pmath
