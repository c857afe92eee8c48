// Eight floats in one SIMD register where the CPU has AVX, two SSE registers elsewhere (GCC's
// vector extension, with its element-wise ?: on vectors), and the few operations the tracker's
// per-particle loops need: functions built for both (util/target_clones.h) run them eight
// lanes wide.
//
// The helpers take and return vectors by value and are always inlined, so that no call passes
// one: GCC's note that such calls' ABI depends on AVX does not apply (libcore builds with
// -Wno-psabi).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#define MOCAP_LANES_INLINE inline __attribute__((always_inline))
/// The same for a lambda, placed after its parameter list.
#define MOCAP_LANES_INLINE_LAMBDA __attribute__((always_inline))

namespace mocap {

typedef float Lanes __attribute__((vector_size(32)));
typedef std::int32_t IntLanes __attribute__((vector_size(32)));
inline constexpr int kLanes = 8;

/// Eight floats from p (no alignment needed).
MOCAP_LANES_INLINE Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
MOCAP_LANES_INLINE Lanes broadcast(float x) { return Lanes{x, x, x, x, x, x, x, x}; }
MOCAP_LANES_INLINE Lanes absolute(Lanes v) {
  return reinterpret_cast<Lanes>(reinterpret_cast<IntLanes>(v) & 0x7fffffff);
}
MOCAP_LANES_INLINE Lanes minimum(Lanes a, Lanes b) { return a < b ? a : b; }
MOCAP_LANES_INLINE Lanes maximum(Lanes a, Lanes b) { return a < b ? b : a; }

/// Whether every lane of a comparison's result is true.
MOCAP_LANES_INLINE bool allTrue(IntLanes mask) {
  std::int64_t quarters[4];
  std::memcpy(quarters, &mask, sizeof quarters);
  return (quarters[0] & quarters[1] & quarters[2] & quarters[3]) == -1;
}

/// e^x for x ≤ 0, within 2 ulp of the exact value; 0 below −87 and for −∞. As 2^n·e^r with
/// |r| ≤ ½·ln 2 (ln 2 in two parts) and Cephes' degree-7 polynomial for e^r.
MOCAP_LANES_INLINE Lanes exponential(Lanes x) {
  const Lanes shifter = broadcast(12582912.0f);  // 1.5·2^23: adding it rounds to an integer
  const Lanes n = (x * 1.44269504f + shifter) - shifter;
  const Lanes r = (x - n * 0.693359375f) + n * 2.12194440e-4f;
  Lanes p = broadcast(1.9875691500e-4f);
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const Lanes e = (p * r) * r + r + 1.0f;
  const IntLanes scale = (__builtin_convertvector(n, IntLanes) + 127) << 23;
  const Lanes result = e * reinterpret_cast<Lanes>(scale);
  return x < -87.0f ? broadcast(0.0f) : result;
}

/// ln x for positive normal x, within 2 ulp of the exact value: x = 2^e·m with m in
/// [√½, √2), and Cephes' degree-8 polynomial for ln m. (No zero, negative, subnormal or infinite
/// x: the callers' sums of exponentials are at least 1.)
MOCAP_LANES_INLINE Lanes logarithm(Lanes x) {
  const IntLanes bits = reinterpret_cast<IntLanes>(x);
  IntLanes e = (bits >> 23) - 127;
  Lanes m = reinterpret_cast<Lanes>((bits & 0x007fffff) | 0x3f800000);  // in [1, 2)
  const IntLanes high = m > 1.41421356f;                                 // then halve it
  e -= high;
  m = high ? m * 0.5f : m;
  const Lanes f = m - 1.0f;
  Lanes p = broadcast(7.0376836292e-2f);
  p = p * f - 1.1514610310e-1f;
  p = p * f + 1.1676998740e-1f;
  p = p * f - 1.2420140846e-1f;
  p = p * f + 1.4249322787e-1f;
  p = p * f - 1.6668057665e-1f;
  p = p * f + 2.0000714765e-1f;
  p = p * f - 2.4999993993e-1f;
  p = p * f + 3.3333331174e-1f;
  const Lanes f2 = f * f;
  const Lanes n = __builtin_convertvector(e, Lanes);
  Lanes r = f2 * f * p + n * -2.12194440e-4f;
  r = r - 0.5f * f2;
  return (f + r) + n * 0.693359375f;
}

/// log Σ e^terms[k] over k < count, the sum in float and its logarithm in Real (float or
/// double): the terms are read eight at a time up to the next multiple of eight, and the lanes
/// beyond `count` must be −∞. count ≥ 1.
template <class Real>
MOCAP_LANES_INLINE Real logSumExp(const float* terms, int count) {
  Lanes top_lanes = load(terms);
  for (int k = kLanes; k < count; k += kLanes) top_lanes = maximum(top_lanes, load(terms + k));
  float top = top_lanes[0];
  for (int l = 1; l < kLanes; ++l) top = top < top_lanes[l] ? top_lanes[l] : top;
  Lanes sum_lanes = broadcast(0.0f);
  for (int k = 0; k < count; k += kLanes) sum_lanes += exponential(load(terms + k) - top);
  float sum = 0.0f;
  for (int l = 0; l < kLanes; ++l) sum += sum_lanes[l];
  return static_cast<Real>(top) + std::log(static_cast<Real>(sum));
}

}  // namespace mocap
