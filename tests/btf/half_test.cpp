// float16 conversions (Imath's half behind float_to_half / half_to_float) against an independent
// reference: IEEE 754 binary16, round to nearest, ties to even, computed in double arithmetic.
#include <pelt/btf/pbtf.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace pelt {
namespace {

float bits_float(uint32_t x) {
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

uint32_t float_bits(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  return x;
}

// The float a binary16 pattern stands for (NaN: quiet or not, its payload in the top bits).
float reference_float(uint16_t h) {
  const double sign = (h & 0x8000u) ? -1.0 : 1.0;
  const int e = (h >> 10) & 0x1f, m = h & 0x3ff;
  if (e == 31) {
    return m == 0 ? float(sign) * std::numeric_limits<float>::infinity()
                  : bits_float((uint32_t(h & 0x8000u) << 16) | 0x7f800000u | uint32_t(m) << 13);
  }
  if (e == 0) return float(sign * std::ldexp(double(m), -24));
  return float(sign * std::ldexp(double(1024 + m), e - 25));
}

// The nearest binary16 to a finite float, ties to even (nearbyint in the default rounding mode).
uint16_t reference_half(float f) {
  const uint16_t sign = std::signbit(f) ? 0x8000u : 0u;
  const double a = std::fabs(double(f));
  if (a >= 65520.0) return uint16_t(sign | 0x7c00u);  // half-way past 65504 (odd): to infinity
  int e = 0;
  std::frexp(a, &e);
  int exp = std::max(e - 1, -14);
  double q = std::nearbyint(std::ldexp(a, 10 - exp));
  if (q >= 2048) exp += 1, q /= 2;                    // rounded up into the next binade
  if (q < 1024) return uint16_t(sign | uint16_t(q));  // subnormal or zero
  return uint16_t(sign | uint16_t((exp + 15) << 10) | uint16_t(uint32_t(q) - 1024));
}

TEST(Half, EveryHalfDecodesExactlyAndRoundTrips) {
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const float f = half_to_float(uint16_t(h));
    ASSERT_EQ(float_bits(f), float_bits(reference_float(uint16_t(h)))) << std::hex << h;
    const uint16_t back = float_to_half(f);
    if (std::isnan(f)) {
      // Still a NaN of the same sign (Imath keeps the payload; the old code stored 0x7e00).
      ASSERT_EQ(back & 0xfc00u, h & 0xfc00u) << std::hex << h;
      ASSERT_NE(back & 0x3ffu, 0u) << std::hex << h;
    } else {
      ASSERT_EQ(back, h) << std::hex << h;
    }
  }
}

TEST(Half, FloatSweepRoundsToNearestEven) {
  std::vector<float> probe;
  // A sweep over every float bit pattern with a prime stride (about a million floats).
  for (uint64_t x = 0; x < (uint64_t(1) << 32); x += 4099) probe.push_back(bits_float(uint32_t(x)));
  // Every tie between neighbouring halves (exact in float), and one float ulp either side of it.
  for (uint32_t h = 0; h < 0x7c00; ++h) {
    const float mid =
        float((double(reference_float(uint16_t(h))) + double(reference_float(uint16_t(h + 1)))) / 2);
    for (float v : {mid, std::nextafter(mid, 0.0f), std::nextafter(mid, 1e9f)}) {
      probe.push_back(v);
      probe.push_back(-v);
    }
  }
  // Below the smallest subnormal, the largest finite half and the overflow threshold.
  for (float v : {0.0f, std::ldexp(1.0f, -25), std::ldexp(1.0f, -26), std::ldexp(1.5f, -25), 65504.0f,
                  65519.996f, 65520.0f, 1e10f, std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min()}) {
    probe.push_back(v);
    probe.push_back(-v);
  }
  size_t inexact = 0;
  for (float f : probe) {
    const uint16_t h = float_to_half(f);
    if (std::isnan(f)) {
      ASSERT_EQ(h & 0x7c00u, 0x7c00u) << f;
      ASSERT_NE(h & 0x3ffu, 0u) << f;
      continue;
    }
    ASSERT_EQ(h, reference_half(f)) << std::hexfloat << f << " (bits " << std::hex << float_bits(f) << ")";
    inexact += half_to_float(h) != f;
  }
  EXPECT_GT(inexact, probe.size() / 2);  // the sweep does exercise rounding, not just exact values
  EXPECT_EQ(float_to_half(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(float_to_half(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3c00);      // tie: down to even
  EXPECT_EQ(float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02);  // tie: up to even
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -25)), 0x0000);             // tie below 2^-24: to zero
  EXPECT_EQ(float_to_half(std::ldexp(3.0f, -25)), 0x0002);             // tie at 1.5 x 2^-24: up to 2
}

}  // namespace
}  // namespace pelt
