#include "sim_core/integrate.hpp"

#include "sim_core/kernel_clones.hpp"

#if WETBASE_X86_INTRINSICS
#include <immintrin.h>
#endif

namespace wetbase::sim {

namespace {
// Particle i's kick, as every path computes it.
inline void kick_scalar(const KickDriftArrays& a, std::size_t i, double half) {
  a.velocity_m_per_s[i] += (half * a.inv_mass_per_kg[i]) * a.force_N[i];
  a.angular_velocity_rad_per_s[i] += (half * a.inv_inertia_per_kg_m2[i]) * a.torque_N_m[i];
}

// OR-ing every comparison, with no branch: the || of a scalar loop branched on each particle.
// kPerParticle: each particle's filter limit from a.filter_limit_sq, else filter_limit_sq.
template <bool kPerParticle>
DisplacementFlags kick_drift_scalar(const KickDriftArrays& a, std::size_t begin, std::size_t end,
                                    double dt_s, double build_limit_sq, double filter_limit_sq) {
  const double half = 0.5 * dt_s;
  const bool test = a.position_at_build_m != nullptr;
  int moved = 0, moved_active = 0;
  for (std::size_t i = begin; i < end; ++i) {
    kick_scalar(a, i, half);
    a.position_m[i] += dt_s * a.velocity_m_per_s[i];
    if (test) {
      moved |= norm_sq(a.position_m[i] - a.position_at_build_m[i]) > build_limit_sq;
      moved_active |= norm_sq(a.position_m[i] - a.position_at_filter_m[i]) >
                      (kPerParticle ? a.filter_limit_sq[i] : filter_limit_sq);
    }
  }
  return {moved != 0, moved_active != 0};
}

#if WETBASE_X86_INTRINSICS
// Intrinsics, because GCC 12 leaves the fused loop above scalar (the tests' sums of three
// interleaved components), and split into a vectorised kick and a second pass for the tests it
// rereads the positions, which ran slower than this one pass (docs/decisions.md#avx2-kick).

// Four particles' Vec3s are three registers, in memory order: (x0 y0 z0 x1) (y1 z1 x2 y2)
// (z2 x3 y3 z3).
struct Rows3 {
  __m256d r[3];
};
WETBASE_AVX2 inline Rows3 load_rows(const Vec3* p) {
  const double* d = &p->x;
  return {{_mm256_loadu_pd(d), _mm256_loadu_pd(d + 4), _mm256_loadu_pd(d + 8)}};
}
// The same rows from four padded sums (x y z 0), loaded whole and shuffled.
WETBASE_AVX2 inline Rows3 load_rows(const PaddedVec3* p) {
  const __m256d a0 = _mm256_load_pd(&p[0].x), a1 = _mm256_load_pd(&p[1].x);
  const __m256d a2 = _mm256_load_pd(&p[2].x), a3 = _mm256_load_pd(&p[3].x);
  return {{_mm256_blend_pd(a0, _mm256_permute4x64_pd(a1, 0x00), 0b1000),  // x0 y0 z0 x1
           _mm256_blend_pd(_mm256_permute4x64_pd(a1, 0x09), _mm256_permute4x64_pd(a2, 0x40),
                           0b1100),  // y1 z1 x2 y2
           _mm256_blend_pd(_mm256_permute4x64_pd(a3, 0x90), _mm256_permute4x64_pd(a2, 0x02),
                           0b0001)}};  // z2 x3 y3 z3
}
WETBASE_AVX2 inline void store_rows(Vec3* p, const Rows3& v) {
  double* d = &p->x;
  _mm256_storeu_pd(d, v.r[0]);
  _mm256_storeu_pd(d + 4, v.r[1]);
  _mm256_storeu_pd(d + 8, v.r[2]);
}
// Each of the four particles' scalars (s0 s1 s2 s3) repeated over its three components.
WETBASE_AVX2 inline Rows3 spread(__m256d s) {
  return {{_mm256_permute4x64_pd(s, 0x40), _mm256_permute4x64_pd(s, 0xA5),
           _mm256_permute4x64_pd(s, 0xFE)}};
}
// a += c * b, component by component (c spread over the components).
WETBASE_AVX2 inline void add_scaled(Rows3& a, const Rows3& c, const Rows3& b) {
  for (int k = 0; k < 3; ++k)
    a.r[k] = _mm256_add_pd(a.r[k], _mm256_mul_pd(c.r[k], b.r[k]));
}
// (x*x + y*y) + z*z of (a - b) for the four particles, in norm_sq's order, as one register.
WETBASE_AVX2 inline __m256d distance_sq(const Rows3& a, const Rows3& b) {
  __m256d s[3];
  for (int k = 0; k < 3; ++k) {
    const __m256d d = _mm256_sub_pd(a.r[k], b.r[k]);
    s[k] = _mm256_mul_pd(d, d);
  }
  // x: s0[0] s0[3] s1[2] s2[1]; y: s0[1] s1[0] s1[3] s2[2]; z: s0[2] s1[1] s2[0] s2[3].
  const __m256d x = _mm256_permute4x64_pd(
      _mm256_blend_pd(_mm256_blend_pd(s[0], s[1], 0b0100), s[2], 0b0010), 0b01101100);
  const __m256d y = _mm256_permute4x64_pd(
      _mm256_blend_pd(_mm256_blend_pd(s[0], s[1], 0b1001), s[2], 0b0100), 0b10110001);
  const __m256d z = _mm256_permute4x64_pd(
      _mm256_blend_pd(_mm256_blend_pd(s[0], s[1], 0b0010), s[2], 0b1001), 0b11000110);
  return _mm256_add_pd(_mm256_add_pd(x, y), z);
}

// Particles i to i + 3's kick; their new velocities.
[[gnu::always_inline]] WETBASE_AVX2 inline Rows3 kick_avx2(const KickDriftArrays& a, std::size_t i,
                                                           __m256d half) {
  Rows3 velocity = load_rows(a.velocity_m_per_s + i);
  add_scaled(velocity, spread(_mm256_mul_pd(half, _mm256_loadu_pd(a.inv_mass_per_kg + i))),
             load_rows(a.force_N + i));
  store_rows(a.velocity_m_per_s + i, velocity);
  Rows3 spin = load_rows(a.angular_velocity_rad_per_s + i);
  add_scaled(spin, spread(_mm256_mul_pd(half, _mm256_loadu_pd(a.inv_inertia_per_kg_m2 + i))),
             load_rows(a.torque_N_m + i));
  store_rows(a.angular_velocity_rad_per_s + i, spin);
  return velocity;
}

WETBASE_AVX2 void half_kick_avx2(const KickDriftArrays& a, std::size_t begin, std::size_t end,
                                 double dt_s) {
  const __m256d half = _mm256_set1_pd(0.5 * dt_s);
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4)
    kick_avx2(a, i, half);
  for (; i < end; ++i)
    kick_scalar(a, i, 0.5 * dt_s);
}

template <bool kPerParticle>
WETBASE_AVX2 DisplacementFlags kick_drift_avx2(const KickDriftArrays& a, std::size_t begin,
                                               std::size_t end, double dt_s, double build_limit_sq,
                                               double filter_limit_sq) {
  const __m256d half = _mm256_set1_pd(0.5 * dt_s);
  const Rows3 dt{{_mm256_set1_pd(dt_s), _mm256_set1_pd(dt_s), _mm256_set1_pd(dt_s)}};
  const __m256d build_limit = _mm256_set1_pd(build_limit_sq);
  const __m256d filter_limit = _mm256_set1_pd(filter_limit_sq);
  const bool test = a.position_at_build_m != nullptr;
  __m256d moved = _mm256_setzero_pd(), moved_active = _mm256_setzero_pd();
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    const Rows3 velocity = kick_avx2(a, i, half);
    Rows3 position = load_rows(a.position_m + i);
    add_scaled(position, dt, velocity);
    store_rows(a.position_m + i, position);
    if (test) {
      moved = _mm256_or_pd(
          moved, _mm256_cmp_pd(distance_sq(position, load_rows(a.position_at_build_m + i)),
                               build_limit, _CMP_GT_OQ));
      moved_active = _mm256_or_pd(
          moved_active,
          _mm256_cmp_pd(distance_sq(position, load_rows(a.position_at_filter_m + i)),
                        kPerParticle ? _mm256_loadu_pd(a.filter_limit_sq + i) : filter_limit,
                        _CMP_GT_OQ));
    }
  }
  const DisplacementFlags rest =
      kick_drift_scalar<kPerParticle>(a, i, end, dt_s, build_limit_sq, filter_limit_sq);
  return {rest.moved || _mm256_movemask_pd(moved) != 0,
          rest.moved_active || _mm256_movemask_pd(moved_active) != 0};
}
#endif
}  // namespace

DisplacementFlags kick_drift(const KickDriftArrays& a, std::size_t begin, std::size_t end,
                             double dt_s, double build_limit_sq, double filter_limit_sq,
                             KickDriftPath path) {
#if WETBASE_X86_INTRINSICS
  static const bool avx2 = cpu_has_avx2();
  if (path == KickDriftPath::kMachine && avx2) {
    return a.filter_limit_sq != nullptr
               ? kick_drift_avx2<true>(a, begin, end, dt_s, build_limit_sq, filter_limit_sq)
               : kick_drift_avx2<false>(a, begin, end, dt_s, build_limit_sq, filter_limit_sq);
  }
#endif
  (void)path;
  return a.filter_limit_sq != nullptr
             ? kick_drift_scalar<true>(a, begin, end, dt_s, build_limit_sq, filter_limit_sq)
             : kick_drift_scalar<false>(a, begin, end, dt_s, build_limit_sq, filter_limit_sq);
}

void half_kick(const KickDriftArrays& a, std::size_t begin, std::size_t end, double dt_s,
               KickDriftPath path) {
#if WETBASE_X86_INTRINSICS
  static const bool avx2 = cpu_has_avx2();
  if (path == KickDriftPath::kMachine && avx2)
    return half_kick_avx2(a, begin, end, dt_s);
#endif
  (void)path;
  for (std::size_t i = begin; i < end; ++i)
    kick_scalar(a, i, 0.5 * dt_s);
}

}  // namespace wetbase::sim
