// A vectorisable single-precision exp for the E-step (eq. 9's log-sum-exp).
//
// std::exp does not vectorise without -ffast-math (glibc's libmvec variants are
// only called under __FAST_MATH__), so the E-step evaluated one scalar expf per
// (point, component) pair. This is Cephes' expf written as straight-line float
// arithmetic that GCC vectorises under `#pragma omp simd`:
//   x = n ln2 + r,  n = round(x / ln2),  |r| ≤ ln2 / 2   (Cody–Waite: ln2 = C1 + C2)
//   exp(r) ≈ 1 + r + r² P(r),  P of degree 5 (minimax, Cephes)
//   exp(x) = 2ⁿ exp(r),  2ⁿ built in the exponent bits.
// The argument is clamped to [kExpMin, kExpMax]: below −80 the result is
// exp(−80) ≈ 1.8e−35 (a responsibility that small is zero for every statistic),
// which keeps 2ⁿ a normal float and avoids the slow denormal / underflow paths;
// above 88 expf would overflow. Maximum relative error against exp in double,
// over the whole clamped range: 8.3e−8 (< 1 ulp; fast_exp_test.cpp bounds it).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace kcgmm {

constexpr float kExpMin = -80.f;
constexpr float kExpMax = 88.f;

// exp(clamp(x, kExpMin, kExpMax)). Inline so that it vectorises inside the
// caller's `omp simd` loop; needs -fno-trapping-math on x86-64-v2 (SSE) so that
// GCC if-converts the clamp (src/fit/CMakeLists.txt sets it for the E-step).
inline float fast_exp(float x) {
  x = x < kExpMin ? kExpMin : x;
  x = x > kExpMax ? kExpMax : x;
  constexpr float shifter = 12582912.f;  // 1.5·2²³: adding it rounds to an integer
  const float n = (x * 1.44269504088896341f + shifter) - shifter;
  const float r = (x - n * 0.693359375f) - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * (r * r) + r + 1.f;
  const std::int32_t exponent = (static_cast<std::int32_t>(n) + 127) << 23;
  return p * std::bit_cast<float>(exponent);
}

// out[k] = fast_exp(in[k]) for k < n (in == out allowed), compiled like the
// E-step: one clone per instruction set (AVX-512, AVX2+FMA, x86-64-v2), picked
// at load time for the running CPU.
void fast_exp(const float* in, float* out, std::size_t n);

// The instruction set the E-step's clones run with on this CPU:
// "avx512" (x86-64-v4), "avx2" (x86-64-v3) or "sse4.2" (x86-64-v2).
const char* e_step_instruction_set();

}  // namespace kcgmm
