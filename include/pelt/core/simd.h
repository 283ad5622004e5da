#pragma once
// Four-lane vectors through the GCC/Clang vector extensions: portable (SSE on x86-64, NEON on
// ARM, plain loops elsewhere), no intrinsics (one builtin where the extensions have no word for
// an instruction, with a portable fallback), and the same IEEE arithmetic lane by lane as the
// scalar code, so a vectorised loop can give its scalar version's results bit for bit.
// Comparisons give -1 (all bits set) in true lanes, 0 in false ones.

#include <cstdint>

namespace pelt {

typedef float F4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));
typedef double D4 __attribute__((vector_size(32)));    // two SSE registers without AVX
typedef uint64_t U2 __attribute__((vector_size(16)));  // two 64-bit lanes
typedef int64_t I2 __attribute__((vector_size(16)));

// The widest vector instruction set this build was compiled for, for `pelt --version`.
constexpr const char* simd_level() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__)
  return "AVX2";
#elif defined(__AVX__)
  return "AVX";
#elif defined(__SSE4_2__)
  return "SSE4.2";
#elif defined(__SSE2__)
  return "SSE2";
#elif defined(__ARM_NEON)
  return "NEON";
#else
  return "none (scalar loops)";
#endif
}

// Bit i set where lane i of the comparison mask `m` is true.
inline int lane_bits(I4 m) {
#if defined(__SSE__)
  return __builtin_ia32_movmskps(F4(m));  // the sign bits: one instruction
#else
  return (m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8);
#endif
}
// The same for two 64-bit lanes.
inline int lane_bits(I2 m) {
#if defined(__SSE2__)
  typedef double V2 __attribute__((vector_size(16)));
  return __builtin_ia32_movmskpd(V2(m));
#else
  return int(m[0] & 1) | int(m[1] & 2);
#endif
}

// isfinite() lane by lane (neither infinite nor NaN: the exponent bits are not all set).
inline I4 finite4(F4 x) {
  return (I4(x) & 0x7fffffff) < 0x7f800000;
}

// Lane indices, for masking the lanes of a partial group: (kLanes < n) is true in the first n.
inline constexpr I4 kLanes = {0, 1, 2, 3};

// Unaligned loads and stores of four lanes.
template <class V, class T>
inline V load4_as(const T* p) {
  static_assert(sizeof(V) == 4 * sizeof(T));
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline F4 load4(const float* p) {
  return load4_as<F4>(p);
}
inline I4 load4(const int32_t* p) {
  return load4_as<I4>(p);
}
inline void store4(float* p, F4 v) {
  __builtin_memcpy(p, &v, sizeof v);
}
inline void store4(int32_t* p, I4 v) {
  __builtin_memcpy(p, &v, sizeof v);
}

}  // namespace pelt
