// Tests of model/portable_math: accuracy against the host's C library (glibc) in units in the
// last place over the ranges the law sees and beyond, C99 Annex F special values, and the
// symmetries bit for bit. Prints the measured maximum ulp error of each function.
#include "model/portable_math.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace flotilla {
namespace {

constexpr double kMaxUlp = 2.0;  // the bound the brief sets; the README gives the measured values
constexpr int kRandomPoints = 200000;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Doubles in order as integers: the distance is the number of doubles between a and b.
std::int64_t ordered(double v) {
  const auto b = static_cast<std::int64_t>(bits(v));
  return b < 0 ? std::numeric_limits<std::int64_t>::min() - b : b;
}

double ulp_distance(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return (std::isnan(a) && std::isnan(b)) ? 0.0 : kInf;
  if (a == b) return 0.0;  // also +0 == -0; the sign of zero is tested separately
  const std::int64_t d = ordered(a) - ordered(b);
  return static_cast<double>(d < 0 ? -d : d);
}

// SplitMix64: a reproducible stream of points, independent of the standard library.
class Points {
 public:
  explicit Points(std::uint64_t seed) : state_(seed) {}
  double unit() {  // [0, 1)
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1p-53;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double log_uniform(double lo_exp10, double hi_exp10) { return std::pow(10.0, uniform(lo_exp10, hi_exp10)); }
  double sign() { return unit() < 0.5 ? -1.0 : 1.0; }

 private:
  std::uint64_t state_;
};

struct Worst {
  double ulp = 0.0;
  double x = 0.0;
  double y = 0.0;
  void see(double d, double at_x, double at_y = 0.0) {
    if (d > ulp) {
      ulp = d;
      x = at_x;
      y = at_y;
    }
  }
};

Worst check_unary(const char* name, double (*ours)(double) noexcept, double (*theirs)(double),
                  const std::vector<double>& xs) {
  Worst w;
  for (const double x : xs) w.see(ulp_distance(ours(x), theirs(x)), x);
  std::printf("[ portable ] %-5s max %.0f ulp over %zu points (at x = %.17g)\n", name, w.ulp, xs.size(), w.x);
  return w;
}

double libc_sin(double x) { return std::sin(x); }
double libc_cos(double x) { return std::cos(x); }
double libc_exp(double x) { return std::exp(x); }
double libc_tanh(double x) { return std::tanh(x); }

std::vector<double> sin_cos_points() {
  // GIVEN uniform points over the law's range, small magnitudes, and near multiples of pi/2
  Points p(1);
  std::vector<double> xs;
  for (int i = 0; i < kRandomPoints; ++i) xs.push_back(p.uniform(-1e4, 1e4));
  for (int i = 0; i < kRandomPoints / 4; ++i) xs.push_back(p.sign() * p.log_uniform(-300.0, 4.0));
  for (int k = -2000; k <= 2000; ++k) {
    const double m = k * (kPi / 2.0);
    for (const double dx : {0.0, 1e-15, -1e-15, 1e-9, -1e-9}) xs.push_back(std::nextafter(m + dx, kInf));
  }
  for (const double x : {0.7853981633974483, 0.78539816339744839, 1e-310, 1e5, 131071.99999999999, 131072.0})
    xs.push_back(x);
  return xs;
}

TEST(PortableMath, SinAndCosWithinTwoUlpOfTheCLibrary) {
  const std::vector<double> xs = sin_cos_points();
  // WHEN both are evaluated by pmath and by the C library
  // THEN they differ by at most 2 ulp
  EXPECT_LE(check_unary("sin", pmath::sin, libc_sin, xs).ulp, kMaxUlp);
  EXPECT_LE(check_unary("cos", pmath::cos, libc_cos, xs).ulp, kMaxUlp);
}

TEST(PortableMath, SinAndCosOfLargeArgumentsUseTheExactReduction) {
  // GIVEN arguments beyond the Cody-Waite range, up to the largest double
  Points p(2);
  std::vector<double> xs;
  for (int i = 0; i < kRandomPoints / 4; ++i) xs.push_back(p.sign() * p.log_uniform(5.0, 308.0));
  xs.push_back(std::numeric_limits<double>::max());
  xs.push_back(1e22);
  // THEN sin and cos stay within 2 ulp there too
  EXPECT_LE(check_unary("sin>", pmath::sin, libc_sin, xs).ulp, kMaxUlp);
  EXPECT_LE(check_unary("cos>", pmath::cos, libc_cos, xs).ulp, kMaxUlp);
}

TEST(PortableMath, TheHardestReductionIsCorrectlyRounded) {
  // GIVEN the double closest to a multiple of pi/2 (Muller, "Elementary Functions"), where
  // x 2/pi is within 2^-61.5 of an integer (glibc's cos is 8 ulp off there)
  const double x = 0x1.6ac5b262ca1ffp+849;
  // THEN cos is the correctly rounded value (mpmath, 4000 bits) and sin rounds to 1
  EXPECT_EQ(pmath::cos(x), -0x1.14ae72e6ba22fp-61);
  EXPECT_EQ(pmath::sin(x), 1.0);
  EXPECT_EQ(pmath::cos(-x), -0x1.14ae72e6ba22fp-61);
}

TEST(PortableMath, ExpWithinTwoUlpOfTheCLibrary) {
  // GIVEN points over [-700, 700], the subnormal results, small magnitudes and the edges
  Points p(3);
  std::vector<double> xs;
  for (int i = 0; i < kRandomPoints; ++i) xs.push_back(p.uniform(-700.0, 700.0));
  for (int i = 0; i < kRandomPoints / 10; ++i) xs.push_back(p.uniform(-745.2, -700.0));
  for (int i = 0; i < kRandomPoints / 4; ++i) xs.push_back(p.sign() * p.log_uniform(-300.0, 0.0));
  for (const double x : {0.0, -0.0, 1.0, -1.0, 0x1.62e42fefa39efp+9, 709.0, -708.39, -745.13321910194110,
                         -745.1332191019412, 0.34657359027997264, -0.34657359027997264})
    xs.push_back(x);
  EXPECT_LE(check_unary("exp", pmath::exp, libc_exp, xs).ulp, kMaxUlp);
}

TEST(PortableMath, TanhWithinTwoUlpOfTheCLibrary) {
  // GIVEN points over [-30, 30], small magnitudes and both sides of the method's switches
  Points p(4);
  std::vector<double> xs;
  for (int i = 0; i < kRandomPoints; ++i) xs.push_back(p.uniform(-30.0, 30.0));
  for (int i = 0; i < kRandomPoints / 4; ++i) xs.push_back(p.sign() * p.log_uniform(-300.0, 0.5));
  for (int i = 0; i < kRandomPoints / 10; ++i) xs.push_back(p.uniform(0.55, 0.7));
  for (const double x : {0.625, std::nextafter(0.625, 0.0), 22.0, std::nextafter(22.0, kInf), 0x1p-28,
                         std::nextafter(0x1p-28, 0.0), 19.0, 1e-310})
    xs.push_back(x);
  EXPECT_LE(check_unary("tanh", pmath::tanh, libc_tanh, xs).ulp, kMaxUlp);
}

TEST(PortableMath, Atan2WithinTwoUlpOfTheCLibraryInAllQuadrants) {
  // GIVEN (y, x) with random signs over many magnitudes, the unit square, and ratios near the
  // reduction's breakpoints i/16 and near 1
  Points p(5);
  std::vector<std::pair<double, double>> yx;
  for (int i = 0; i < kRandomPoints; ++i) yx.emplace_back(p.uniform(-1.0, 1.0), p.uniform(-1.0, 1.0));
  for (int i = 0; i < kRandomPoints / 2; ++i)
    yx.emplace_back(p.sign() * p.log_uniform(-20.0, 20.0), p.sign() * p.log_uniform(-20.0, 20.0));
  for (int i = 0; i < kRandomPoints / 10; ++i)
    yx.emplace_back(p.sign() * p.log_uniform(-310.0, 308.0), p.sign() * p.log_uniform(-310.0, 308.0));
  for (int i = 0; i <= 64; ++i) {
    const double t = i / 64.0;
    for (const double d : {0.0, 1e-16, -1e-16, 1e-12}) yx.emplace_back(t + d, 1.0), yx.emplace_back(-1.0, t + d);
  }
  Worst w;
  for (const auto& [y, x] : yx) w.see(ulp_distance(pmath::atan2(y, x), std::atan2(y, x)), y, x);
  std::printf("[ portable ] atan2 max %.0f ulp over %zu points (at y = %.17g, x = %.17g)\n", w.ulp, yx.size(), w.x,
              w.y);
  EXPECT_LE(w.ulp, kMaxUlp);
}

TEST(PortableMath, HypotWithinTwoUlpOfTheCLibrary) {
  Points p(6);
  Worst w;
  int n = 0;
  for (int i = 0; i < kRandomPoints; ++i, ++n) {
    const double x = p.sign() * p.log_uniform(-320.0, 308.0);
    const double y = i % 2 ? p.sign() * p.log_uniform(-320.0, 308.0) : x * p.uniform(0.1, 10.0);
    w.see(ulp_distance(pmath::hypot(x, y), std::hypot(x, y)), x, y);
  }
  for (int i = 0; i < kRandomPoints; ++i, ++n) {
    const double x = p.uniform(-3.0, 3.0);
    const double y = p.uniform(-3.0, 3.0);
    w.see(ulp_distance(pmath::hypot(x, y), std::hypot(x, y)), x, y);
  }
  std::printf("[ portable ] hypot max %.0f ulp over %d points\n", w.ulp, n);
  EXPECT_LE(w.ulp, kMaxUlp);
  EXPECT_EQ(pmath::hypot(1.5e308, 1.5e308), kInf);  // overflows like the C library
  EXPECT_EQ(pmath::hypot(3e-320, 4e-320), std::hypot(3e-320, 4e-320));
}

// Bitwise equality with the C library on special values, the sign of zero included.
void expect_same_bits(double ours, double theirs, const char* what) {
  if (std::isnan(theirs)) {
    EXPECT_TRUE(std::isnan(ours)) << what;
  } else {
    EXPECT_EQ(bits(ours), bits(theirs)) << what << ": " << ours << " vs " << theirs;
  }
}

TEST(PortableMath, SpecialValuesAsTheCLibrary) {
  const double specials[] = {0.0, -0.0, kInf, -kInf, kNaN, -kNaN, 1e-320, -1e-320,
                             std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                             750.0, -750.0, 710.0, 1.0, -1.0};
  char what[96];
  for (const double x : specials) {
    std::snprintf(what, sizeof what, "f(%g)", x);
    expect_same_bits(pmath::sin(x), std::sin(x), what);
    expect_same_bits(pmath::cos(x), std::cos(x), what);
    expect_same_bits(pmath::exp(x), std::exp(x), what);
    expect_same_bits(pmath::tanh(x), std::tanh(x), what);
    for (const double y : specials) {
      std::snprintf(what, sizeof what, "f(%g, %g)", y, x);
      expect_same_bits(pmath::atan2(y, x), std::atan2(y, x), what);
      expect_same_bits(pmath::hypot(y, x), std::hypot(y, x), what);
    }
  }
  // C99 Annex F spelled out for the cases the law can meet
  EXPECT_EQ(bits(pmath::atan2(-0.0, -0.0)), bits(-kPi));
  EXPECT_EQ(bits(pmath::atan2(0.0, -1.0)), bits(kPi));
  EXPECT_EQ(bits(pmath::atan2(-0.0, 1.0)), bits(-0.0));
  EXPECT_EQ(pmath::atan2(1.0, -0.0), kPi / 2.0);
  EXPECT_EQ(pmath::atan2(-kInf, -kInf), -3.0 * kPi / 4.0);
  EXPECT_EQ(pmath::hypot(kInf, kNaN), kInf);
  EXPECT_EQ(pmath::hypot(kNaN, -kInf), kInf);
  EXPECT_TRUE(std::isnan(pmath::sin(kInf)));
  EXPECT_EQ(pmath::tanh(-kInf), -1.0);
  EXPECT_EQ(pmath::exp(-kInf), 0.0);
}

TEST(PortableMath, SymmetriesHoldBitForBit) {
  // GIVEN random arguments of every magnitude
  Points p(7);
  for (int i = 0; i < kRandomPoints / 4; ++i) {
    const double x = p.log_uniform(-310.0, 308.0);
    const double y = p.log_uniform(-310.0, 308.0);
    // THEN sin and tanh are odd, cos is even, atan2 is odd in y, hypot ignores signs and order
    ASSERT_EQ(bits(pmath::sin(-x)), bits(-pmath::sin(x))) << x;
    ASSERT_EQ(bits(pmath::cos(-x)), bits(pmath::cos(x))) << x;
    ASSERT_EQ(bits(pmath::tanh(-x)), bits(-pmath::tanh(x))) << x;
    ASSERT_EQ(bits(pmath::atan2(-y, x)), bits(-pmath::atan2(y, x))) << y << ", " << x;
    ASSERT_EQ(bits(pmath::atan2(-y, -x)), bits(-pmath::atan2(y, -x))) << y << ", " << x;
    ASSERT_EQ(bits(pmath::hypot(x, y)), bits(pmath::hypot(-y, x))) << x << ", " << y;
    ASSERT_EQ(bits(pmath::hypot(-x, -y)), bits(pmath::hypot(y, x))) << x << ", " << y;
  }
  // and the identities a quadrant away hold to the rounding: sin(x + pi/2) ~ cos(x) is not
  // asserted (x + pi/2 rounds); sin^2 + cos^2 = 1 is
  for (int i = 0; i < 1000; ++i) {
    const double x = p.uniform(-1e4, 1e4);
    const double s = pmath::sin(x);
    const double c = pmath::cos(x);
    EXPECT_NEAR(s * s + c * c, 1.0, 4e-16) << x;
  }
}

// The output bits over a fixed point set, hashed (FNV-1a over each result's 8 bytes, any NaN
// as 0x7FF8000000000000). The points come from integer arithmetic and exact conversions only,
// so the same set is generated on any platform.
struct PortablePoints {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
  }
  double unit() {
    const auto hi = static_cast<std::uint32_t>(next() >> 40);
    const auto lo = static_cast<std::uint32_t>(next() >> 35);
    return static_cast<double>(hi) * 0x1p-24 + static_cast<double>(lo) * 0x1p-53;
  }
  double uni(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double mag(int lo_e, int hi_e) {
    const int e = lo_e + static_cast<int>(next() % static_cast<std::uint64_t>(hi_e - lo_e + 1));
    const double m = 1.0 + unit();
    const double sign = (next() & 1) ? -1.0 : 1.0;
    return std::ldexp(m, e) * sign;
  }
};

void mix(std::uint64_t& h, double v) {
  std::uint64_t b = std::isnan(v) ? 0x7FF8000000000000u : bits(v);
  for (int i = 0; i < 8; ++i) {
    h ^= (b >> (8 * i)) & 0xFFu;
    h *= 0x100000001B3u;
  }
}

std::array<std::uint64_t, 6> output_hashes(int n) {
  std::array<std::uint64_t, 6> h{};
  h.fill(0xCBF29CE484222325u);
  PortablePoints g{2026};
  for (int i = 0; i < n; ++i) {  // the evaluation order below is part of the point set
    const double a = g.uni(-1e4, 1e4), b = g.mag(-40, 1020), c = g.uni(-745, 710), d = g.uni(-30, 30);
    const double y = g.mag(-1070, 1020), x = g.mag(-1070, 1020), u = g.uni(-1, 1), w = g.uni(-1, 1);
    mix(h[0], pmath::sin(a)), mix(h[0], pmath::sin(b));
    mix(h[1], pmath::cos(a)), mix(h[1], pmath::cos(b));
    mix(h[2], pmath::exp(c)), mix(h[2], pmath::exp(u));
    mix(h[3], pmath::tanh(d)), mix(h[3], pmath::tanh(u * 0.7));
    mix(h[4], pmath::atan2(y, x)), mix(h[4], pmath::atan2(u, w));
    mix(h[5], pmath::hypot(y, x)), mix(h[5], pmath::hypot(u, w));
  }
  return h;
}

TEST(PortableMath, HostGivesTheBitsTheCortexM7Gave) {
  // GIVEN the hashes of 2 x 20000 outputs per function as computed on a Cortex-M7 (QEMU
  // mps2-an500, arm-none-eabi-gcc 12.2 -O2 -mfpu=fpv5-d16 -mfloat-abi=hard -ffp-contract=off,
  // newlib), the same code as output_hashes() (the C libraries differ there on 5 of the 6:
  // only exp agreed)
  const std::array<std::uint64_t, 6> cortex_m7 = {0xc1a8ccbc747516e7u, 0x31a0cdd293e440ffu, 0x0e9f7fa866bb97dcu,
                                                  0xf953c0c518da4bf4u, 0xd16167ba125857b6u, 0x692b6ba5a3f4d936u};
  // WHEN the host computes them
  const std::array<std::uint64_t, 6> host = output_hashes(20000);
  // THEN every bit is the same (a change of coefficients, order or flags must be measured again)
  const char* names[] = {"sin", "cos", "exp", "tanh", "atan2", "hypot"};
  for (std::size_t f = 0; f < host.size(); ++f) EXPECT_EQ(host[f], cortex_m7[f]) << names[f];
}

}  // namespace
}  // namespace flotilla
