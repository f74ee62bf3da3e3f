#pragma once

// Kernels over arrays of lanes are compiled for several x86-64 levels (AVX-512, AVX2, and the
// baseline) and chosen at run time, so that one portable binary runs the widest vectors the
// machine has. The build turns off contraction into fused multiply-add
// (-ffp-contract=off, sim_core/CMakeLists.txt), so every clone rounds as the scalar code does.
// AddressSanitizer and ThreadSanitizer builds and other compilers get the one default version
// (GCC's TSan instruments the clones' resolvers, which run before it is initialised).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define WETBASE_KERNEL_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define WETBASE_KERNEL_CLONES
#endif

// Hand-written x86 paths, intrinsics in functions compiled for AVX2 (WETBASE_AVX2) or AVX-512
// and taken where the machine has them (cpu_has_avx2(), cpu_has_avx512()), the portable code
// elsewhere: the batch fill and the pair pass's emit (contact_batch.cpp) and the kick and drift
// (integrate.cpp). Not under AddressSanitizer, whose builds check the portable paths.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__)
#define WETBASE_X86_INTRINSICS 1
#define WETBASE_AVX2 __attribute__((target("avx2")))
namespace wetbase::sim {
inline bool cpu_has_avx2() {
  return __builtin_cpu_supports("avx2");
}
// What the AVX-512 paths' target ("avx512f,avx512vl") needs.
inline bool cpu_has_avx512() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}
}  // namespace wetbase::sim
#else
// 0, not undefined: the files that test it use #if, and the engine builds with -Wundef, so a
// file that forgot this header fails to compile instead of silently taking the portable path.
#define WETBASE_X86_INTRINSICS 0
#endif
