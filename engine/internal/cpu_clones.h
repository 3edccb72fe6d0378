#pragma once
// FLOWARREST_CPU_CLONES before a hot loop's function compiles it three times, for x86-64-v4
// (AVX-512), x86-64-v3 (AVX2) and the x86-64 baseline, and the loader picks the one this CPU
// runs (GCC's target_clones, an ifunc), so that a portable build vectorises as wide as the
// machine allows. The clones agree to the last bit: the engine is built without contraction
// into fused multiply-adds, and add, multiply, divide and square root round the same in
// every lane width. A -march=native build, or a build for another CPU family, has one
// version only.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(FLOWARREST_NATIVE_BUILD)
#define FLOWARREST_CPU_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define FLOWARREST_HAS_CPU_CLONES 1
#else
#define FLOWARREST_CPU_CLONES
#endif
