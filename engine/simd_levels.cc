#include "engine/simd_levels.h"

#include "engine/internal/cpu_clones.h"

namespace flowarrest {

SimdLevels simd_levels() {
#if defined(FLOWARREST_HAS_CPU_CLONES)
  SimdLevels levels{{"x86-64-v4 (AVX-512)", "x86-64-v3 (AVX2)", "x86-64 (SSE2)"}, ""};
  // The widest level whose defining features this CPU has: the clones' resolver checks the whole
  // feature set of a level, of which these are the ones a CPU could lack alone.
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl")) {
    levels.running = levels.compiled[0];
  } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("fma")) {
    levels.running = levels.compiled[1];
  } else {
    levels.running = levels.compiled[2];
  }
  return levels;
#elif defined(FLOWARREST_NATIVE_BUILD)
  return {{"this build machine's (-march=native)"}, "this build machine's (-march=native)"};
#else
  return {{"the compiler's baseline for this CPU family"}, "the compiler's baseline for this CPU family"};
#endif
}

}  // namespace flowarrest
