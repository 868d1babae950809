#include "fit/fast_exp.hpp"

namespace kcgmm {

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void fast_exp(const float* in, float* out,
                                                                                            std::size_t n) {
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) out[k] = fast_exp(in[k]);
}

const char* e_step_instruction_set() {
  __builtin_cpu_init();
  // The resolver of target_clones picks the first clone whose features the CPU has.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl"))
    return "avx512";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2")) return "avx2";
  return "sse4.2";
}

}  // namespace kcgmm
