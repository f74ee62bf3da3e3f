#include "sim_core/contact_batch.hpp"

#include "sim_core/kernel_clones.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace wetbase::sim {

// Each line mirrors a line of the scalar path (World::compute_forces_with before batching, and
// hertz_mindlin_contact); keep them in step: tests/sim_core/test_contact_batch.cpp compares
// the two bit for bit.

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(PairCoefficients) == 4 * sizeof(double),
              "the gathers index Vec3 and PairCoefficients arrays as arrays of doubles");

// The arrays as doubles; a ghost record's fields start at these offsets.
struct PairInputs {
  const double* position;
  const double* velocity;
  const double* spin;
  const double* radius;
  const double* ghost;
  const double* coefficients;
  const double* history;
};
constexpr int kGhostPosition = 0, kGhostVelocity = 3, kGhostSpin = 6, kGhostRadius = 9;
constexpr int kGhostStride = static_cast<int>(kGhostRecordDoubles);

// Where a lane's particle p keeps its position, velocity, spin and radius: in the particle
// arrays, or in its ghost record g where another block owns it (kNoGhost: the caller passes it
// wherever there are no records, since then no lane names a ghost).
struct ParticleFields {
  const double *position, *velocity, *spin, *radius;
};
inline ParticleFields particle_fields(const PairInputs& in, unsigned p, unsigned g) {
  if (g != kNoGhost) {
    const double* record = in.ghost + std::size_t{g} * kGhostRecordDoubles;
    return {record + kGhostPosition, record + kGhostVelocity, record + kGhostSpin,
            record + kGhostRadius};
  }
  const std::size_t at = 3 * std::size_t{p};
  return {in.position + at, in.velocity + at, in.spin + at, in.radius + p};
}

// Lanes [begin, end); kMotion false: delta and the radii alone.
template <bool kMotion>
void gather_portable(ContactBatch& b, std::size_t begin, std::size_t end, const PairInputs& in) {
  const bool ghosts = in.ghost != nullptr;
  for (std::size_t l = begin; l < end; ++l) {
    const ParticleFields first =
        particle_fields(in, b.first[l], ghosts ? b.first_ghost[l] : kNoGhost);
    const ParticleFields second =
        particle_fields(in, b.second[l], ghosts ? b.second_ghost[l] : kNoGhost);
    b.delta_x[l] = second.position[0] - first.position[0];
    b.delta_y[l] = second.position[1] - first.position[1];
    b.delta_z[l] = second.position[2] - first.position[2];
    b.radius_first_m[l] = *first.radius;
    b.radius_second_m[l] = *second.radius;
    if constexpr (!kMotion)
      continue;
    const std::size_t c = 4 * std::size_t{b.pair[l]}, h = 3 * std::size_t{b.history_slot[l]};
    b.set_motion(l, {first.velocity[0], first.velocity[1], first.velocity[2]},
                 {first.spin[0], first.spin[1], first.spin[2]},
                 {second.velocity[0], second.velocity[1], second.velocity[2]},
                 {second.spin[0], second.spin[1], second.spin[2]});
    b.normal_stiffness[l] = in.coefficients[c];
    b.tangential_stiffness[l] = in.coefficients[c + 1];
    b.normal_damping[l] = in.coefficients[c + 2];
    b.tangential_damping[l] = in.coefficients[c + 3];
    b.history_x[l] = in.history[h];
    b.history_y[l] = in.history[h + 1];
    b.history_z[l] = in.history[h + 2];
  }
}

#if WETBASE_X86_INTRINSICS
// The lanes' arrays the gathers write, field by field; motion[side][0 velocity, 1 spin][d].
struct LaneFields {
  double* delta[3];
  double* motion[2][2][3];
  double* history[3];
  double* coefficient[4];
  explicit LaneFields(ContactBatch& b)
      : delta{b.delta_x, b.delta_y, b.delta_z},
        motion{{{b.velocity_first_x, b.velocity_first_y, b.velocity_first_z},
                {b.spin_first_x, b.spin_first_y, b.spin_first_z}},
               {{b.velocity_second_x, b.velocity_second_y, b.velocity_second_z},
                {b.spin_second_x, b.spin_second_y, b.spin_second_z}}},
        history{b.history_x, b.history_y, b.history_z},
        coefficient{b.normal_stiffness, b.tangential_stiffness, b.normal_damping,
                    b.tangential_damping} {}
};
// Where a ghost record holds the velocity and the spin.
constexpr int kGhostMotion[2] = {kGhostVelocity, kGhostSpin};

// Helpers, not lambdas: a lambda would not carry the target and could not hold the intrinsics.
#define WETBASE_AVX512 __attribute__((target("avx512f,avx512vl")))

// Eight lanes: indices of the lanes in mask m, times scale.
WETBASE_AVX512 inline __m256i lane_index_avx512(const unsigned* a, __mmask8 m, int scale) {
  const __m256i index = _mm256_maskz_loadu_epi32(m, reinterpret_cast<const int*>(a));
  return _mm256_mullo_epi32(index, _mm256_set1_epi32(scale));
}
// One particle of eight lanes: which lanes read their particle, which their ghost record.
struct Side512 {
  __mmask8 real, ghost;
  __m256i index, index3, ghost10;
};
template <bool kGhosts>
WETBASE_AVX512 inline Side512 side_avx512(const unsigned* particle, const unsigned* ghost,
                                          __mmask8 m) {
  if constexpr (!kGhosts)
    return {m, __mmask8(0), lane_index_avx512(particle, m, 1), lane_index_avx512(particle, m, 3),
            _mm256_setzero_si256()};
  const __m256i g = _mm256_maskz_loadu_epi32(m, reinterpret_cast<const int*>(ghost));
  const __mmask8 is_ghost = _mm256_mask_cmpneq_epu32_mask(m, g, _mm256_set1_epi32(-1));
  return {static_cast<__mmask8>(m & ~is_ghost), is_ghost, lane_index_avx512(particle, m, 1),
          lane_index_avx512(particle, m, 3),
          _mm256_mullo_epi32(g, _mm256_set1_epi32(kGhostStride))};
}
// A field of one side: from the particles' array (stride 3, or 1 for the radius) or the ghost
// records; each lane loads from one of them only.
template <bool kGhosts>
WETBASE_AVX512 inline __m512d side_field_avx512(const Side512& s, bool stride3, const double* array,
                                                const double* ghost_field) {
  __m512d v =
      _mm512_mask_i32gather_pd(_mm512_setzero_pd(), s.real, stride3 ? s.index3 : s.index, array, 8);
  if (kGhosts && s.ghost)
    v = _mm512_mask_i32gather_pd(v, s.ghost, s.ghost10, ghost_field, 8);
  return v;
}
// kGhosts false: no lane names a ghost (one block), so none is looked for. kMotion false:
// delta and the radii alone.
template <bool kGhosts, bool kMotion>
WETBASE_AVX512 void gather_avx512(ContactBatch& b, std::size_t count, const PairInputs& in) {
  const LaneFields f(b);
  const __m512d zero = _mm512_setzero_pd();
  for (std::size_t l = 0; l < count; l += 8) {
    const std::size_t left = count - l;
    const __mmask8 m = left >= 8 ? __mmask8(0xff) : __mmask8((1u << left) - 1u);
    const Side512 i = side_avx512<kGhosts>(b.first + l, b.first_ghost + l, m);
    const Side512 j = side_avx512<kGhosts>(b.second + l, b.second_ghost + l, m);
    const __m256i c4 = lane_index_avx512(b.pair + l, m, 4);
    const __m256i h3 = lane_index_avx512(b.history_slot + l, m, 3);
    for (int d = 0; d < 3; ++d) {
      const __m512d xi =
          side_field_avx512<kGhosts>(i, true, in.position + d, in.ghost + kGhostPosition + d);
      const __m512d xj =
          side_field_avx512<kGhosts>(j, true, in.position + d, in.ghost + kGhostPosition + d);
      _mm512_mask_storeu_pd(f.delta[d] + l, m, _mm512_sub_pd(xj, xi));
      if constexpr (!kMotion)
        continue;
      const double* const motion[2] = {in.velocity, in.spin};
      const Side512* const side[2] = {&i, &j};
      for (int p = 0; p < 2; ++p) {
        for (int q = 0; q < 2; ++q) {
          _mm512_mask_storeu_pd(f.motion[p][q][d] + l, m,
                                side_field_avx512<kGhosts>(*side[p], true, motion[q] + d,
                                                           in.ghost + kGhostMotion[q] + d));
        }
      }
      _mm512_mask_storeu_pd(f.history[d] + l, m,
                            _mm512_mask_i32gather_pd(zero, m, h3, in.history + d, 8));
    }
    _mm512_mask_storeu_pd(b.radius_first_m + l, m,
                          side_field_avx512<kGhosts>(i, false, in.radius, in.ghost + kGhostRadius));
    _mm512_mask_storeu_pd(b.radius_second_m + l, m,
                          side_field_avx512<kGhosts>(j, false, in.radius, in.ghost + kGhostRadius));
    if constexpr (!kMotion)
      continue;
    for (int d = 0; d < 4; ++d) {
      _mm512_mask_storeu_pd(f.coefficient[d] + l, m,
                            _mm512_mask_i32gather_pd(zero, m, c4, in.coefficients + d, 8));
    }
  }
}

// Four lanes. The masked form with a zero source throughout: the plain _mm256_i32gather_pd
// reads an uninitialised register in GCC 12's header (-Wmaybe-uninitialized).
WETBASE_AVX2 inline __m128i lane_index_avx2(const unsigned* a, int scale) {
  const __m128i index = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
  return _mm_mullo_epi32(index, _mm_set1_epi32(scale));
}
WETBASE_AVX2 inline __m256d gather_avx2_pd(__m256d source, const double* base, __m128i at,
                                           __m256d mask) {
  return _mm256_mask_i32gather_pd(source, base, at, mask, 8);
}
struct Side2 {
  __m256d real, ghost;
  bool any_ghost;
  __m128i index, index3, ghost10;
};
template <bool kGhosts>
WETBASE_AVX2 inline Side2 side_avx2(const unsigned* particle, const unsigned* ghost) {
  if constexpr (!kGhosts) {
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return {all,
            _mm256_setzero_pd(),
            false,
            lane_index_avx2(particle, 1),
            lane_index_avx2(particle, 3),
            _mm_setzero_si128()};
  }
  const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ghost));
  const __m128i not_ghost = _mm_cmpeq_epi32(g, _mm_set1_epi32(-1));
  const __m128i is_ghost = _mm_xor_si128(not_ghost, _mm_set1_epi32(-1));
  return {_mm256_castsi256_pd(_mm256_cvtepi32_epi64(not_ghost)),
          _mm256_castsi256_pd(_mm256_cvtepi32_epi64(is_ghost)),
          _mm_movemask_epi8(is_ghost) != 0,
          lane_index_avx2(particle, 1),
          lane_index_avx2(particle, 3),
          _mm_mullo_epi32(g, _mm_set1_epi32(kGhostStride))};
}
template <bool kGhosts>
WETBASE_AVX2 inline __m256d side_field_avx2(const Side2& s, bool stride3, const double* array,
                                            const double* ghost_field) {
  __m256d v = gather_avx2_pd(_mm256_setzero_pd(), array, stride3 ? s.index3 : s.index, s.real);
  if (kGhosts && s.any_ghost)
    v = gather_avx2_pd(v, ghost_field, s.ghost10, s.ghost);
  return v;
}
// Whole groups of four; the last few lanes by the portable copy.
template <bool kGhosts, bool kMotion>
WETBASE_AVX2 void gather_avx2(ContactBatch& b, std::size_t count, const PairInputs& in) {
  const LaneFields f(b);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d zero = _mm256_setzero_pd();
  const std::size_t whole = count / 4 * 4;
  for (std::size_t l = 0; l < whole; l += 4) {
    const Side2 i = side_avx2<kGhosts>(b.first + l, b.first_ghost + l);
    const Side2 j = side_avx2<kGhosts>(b.second + l, b.second_ghost + l);
    const __m128i c4 = lane_index_avx2(b.pair + l, 4);
    const __m128i h3 = lane_index_avx2(b.history_slot + l, 3);
    for (int d = 0; d < 3; ++d) {
      const __m256d xi =
          side_field_avx2<kGhosts>(i, true, in.position + d, in.ghost + kGhostPosition + d);
      const __m256d xj =
          side_field_avx2<kGhosts>(j, true, in.position + d, in.ghost + kGhostPosition + d);
      _mm256_storeu_pd(f.delta[d] + l, _mm256_sub_pd(xj, xi));
      if constexpr (!kMotion)
        continue;
      const double* const motion[2] = {in.velocity, in.spin};
      const Side2* const side[2] = {&i, &j};
      for (int p = 0; p < 2; ++p) {
        for (int q = 0; q < 2; ++q) {
          _mm256_storeu_pd(f.motion[p][q][d] + l,
                           side_field_avx2<kGhosts>(*side[p], true, motion[q] + d,
                                                    in.ghost + kGhostMotion[q] + d));
        }
      }
      _mm256_storeu_pd(f.history[d] + l, gather_avx2_pd(zero, in.history + d, h3, all));
    }
    _mm256_storeu_pd(b.radius_first_m + l,
                     side_field_avx2<kGhosts>(i, false, in.radius, in.ghost + kGhostRadius));
    _mm256_storeu_pd(b.radius_second_m + l,
                     side_field_avx2<kGhosts>(j, false, in.radius, in.ghost + kGhostRadius));
    if constexpr (!kMotion)
      continue;
    for (int d = 0; d < 4; ++d)
      _mm256_storeu_pd(f.coefficient[d] + l, gather_avx2_pd(zero, in.coefficients + d, c4, all));
  }
  gather_portable<kMotion>(b, whole, count, in);
}

// AVX2 without the hardware gathers: each lane's vector (three components, or the four
// coefficients) is one load, and four lanes are transposed in registers into the lane arrays.
// The four-double load of a Vec3 would read past the last particle's, so it is masked.
WETBASE_AVX2 inline __m256d load_three(const double* p) {
  return _mm256_maskload_pd(p, _mm256_setr_epi64x(-1, -1, -1, 0));
}
// Rows (x, y, z, w) of lanes 0..3 into columns: x of the four lanes, then y, z and w.
struct Columns4 {
  __m256d c[4];
};
WETBASE_AVX2 inline Columns4 transpose4(__m256d r0, __m256d r1, __m256d r2, __m256d r3) {
  const __m256d xz01 = _mm256_unpacklo_pd(r0, r1), yw01 = _mm256_unpackhi_pd(r0, r1);
  const __m256d xz23 = _mm256_unpacklo_pd(r2, r3), yw23 = _mm256_unpackhi_pd(r2, r3);
  return {{_mm256_permute2f128_pd(xz01, xz23, 0x20), _mm256_permute2f128_pd(yw01, yw23, 0x20),
           _mm256_permute2f128_pd(xz01, xz23, 0x31), _mm256_permute2f128_pd(yw01, yw23, 0x31)}};
}
WETBASE_AVX2 inline Columns4 load_threes(const double* const (&at)[4]) {
  return transpose4(load_three(at[0]), load_three(at[1]), load_three(at[2]), load_three(at[3]));
}
// The particle_fields of four lanes, field by field (what load_threes reads).
struct Side4 {
  const double* position[4];
  const double* velocity[4];
  const double* spin[4];
  const double* radius[4];
};
template <bool kGhosts>
inline Side4 side_four(const PairInputs& in, const unsigned* particle, const unsigned* ghost) {
  Side4 s;
  for (int k = 0; k < 4; ++k) {
    const ParticleFields p = particle_fields(in, particle[k], kGhosts ? ghost[k] : kNoGhost);
    s.position[k] = p.position;
    s.velocity[k] = p.velocity;
    s.spin[k] = p.spin;
    s.radius[k] = p.radius;
  }
  return s;
}
WETBASE_AVX2 inline void store_columns3(double* const (&to)[3], std::size_t l, const Columns4& c) {
  for (int d = 0; d < 3; ++d)
    _mm256_storeu_pd(to[d] + l, c.c[d]);
}
WETBASE_AVX2 inline __m256d load_radii(const Side4& s) {
  return _mm256_setr_pd(*s.radius[0], *s.radius[1], *s.radius[2], *s.radius[3]);
}
// Whole groups of four; the last few lanes by the portable copy.
template <bool kGhosts, bool kMotion>
WETBASE_AVX2 void gather_transposed(ContactBatch& b, std::size_t count, const PairInputs& in) {
  const LaneFields f(b);
  const std::size_t whole = count / 4 * 4;
  // (The pair pass asked for the coefficient and history lines as it listed the lanes.)
  for (std::size_t l = 0; l < whole; l += 4) {
    const Side4 i = side_four<kGhosts>(in, b.first + l, b.first_ghost + l);
    const Side4 j = side_four<kGhosts>(in, b.second + l, b.second_ghost + l);
    const Columns4 xi = load_threes(i.position), xj = load_threes(j.position);
    for (int d = 0; d < 3; ++d)
      _mm256_storeu_pd(f.delta[d] + l, _mm256_sub_pd(xj.c[d], xi.c[d]));
    _mm256_storeu_pd(b.radius_first_m + l, load_radii(i));
    _mm256_storeu_pd(b.radius_second_m + l, load_radii(j));
    if constexpr (!kMotion)
      continue;
    const Side4* const side[2] = {&i, &j};
    for (int p = 0; p < 2; ++p) {
      store_columns3(f.motion[p][0], l, load_threes(side[p]->velocity));
      store_columns3(f.motion[p][1], l, load_threes(side[p]->spin));
    }
    const double* history[4];
    const double* coefficients[4];
    for (int k = 0; k < 4; ++k) {
      history[k] = in.history + 3 * std::size_t{b.history_slot[l + k]};
      coefficients[k] = in.coefficients + 4 * std::size_t{b.pair[l + k]};
    }
    store_columns3(f.history, l, load_threes(history));
    const Columns4 c =
        transpose4(_mm256_loadu_pd(coefficients[0]), _mm256_loadu_pd(coefficients[1]),
                   _mm256_loadu_pd(coefficients[2]), _mm256_loadu_pd(coefficients[3]));
    for (int d = 0; d < 4; ++d)
      _mm256_storeu_pd(f.coefficient[d] + l, c.c[d]);
  }
  gather_portable<kMotion>(b, whole, count, in);
}
#endif

// Which fill the machine runs. AMD's hardware gathers are microcoded: on Zen 3 (EPYC, family
// 0x19) the AVX2 gathers were the dense bed's largest cost, the portable copy ran it faster and
// the transposed loads faster still; so AMD machines fill without the gathers. On Intel the
// AVX-512 gathers beat the copy (docs/decisions.md#fill-per-machine).
PairGather machine_gather() {
#if WETBASE_X86_INTRINSICS
  if (__builtin_cpu_is("amd"))
    return pair_gather_supported(PairGather::kAvx2Transposed) ? PairGather::kAvx2Transposed
                                                              : PairGather::kPortable;
  if (pair_gather_supported(PairGather::kAvx512))
    return PairGather::kAvx512;
  return pair_gather_supported(PairGather::kAvx2) ? PairGather::kAvx2 : PairGather::kPortable;
#else
  return PairGather::kPortable;
#endif
}

PairGather resolved(PairGather path) {
  static const PairGather machine = machine_gather();
  return path == PairGather::kMachine ? machine : path;
}

template <bool kMotion>
void gather_lanes(ContactBatch& batch, std::size_t count, const PairSources& from,
                  PairGather path) {
  if (count == 0)
    return;
  const PairInputs in{&from.position_m[0].x,
                      &from.velocity_m_per_s[0].x,
                      &from.angular_velocity_rad_per_s[0].x,
                      from.radius_m,
                      from.ghost_records,
                      &from.coefficients[0].normal_stiffness,
                      &from.tangential_history_m[0].x};
#if WETBASE_X86_INTRINSICS
  const bool ghosts = from.ghost_records != nullptr;
  switch (resolved(path)) {
    case PairGather::kAvx512:
      return ghosts ? gather_avx512<true, kMotion>(batch, count, in)
                    : gather_avx512<false, kMotion>(batch, count, in);
    case PairGather::kAvx2:
      return ghosts ? gather_avx2<true, kMotion>(batch, count, in)
                    : gather_avx2<false, kMotion>(batch, count, in);
    case PairGather::kAvx2Transposed:
      return ghosts ? gather_transposed<true, kMotion>(batch, count, in)
                    : gather_transposed<false, kMotion>(batch, count, in);
    default:
      break;
  }
#else
  (void)path;
#endif
  gather_portable<kMotion>(batch, 0, count, in);
}

}  // namespace

void gather_pair_inputs_batch(ContactBatch& batch, std::size_t count, const PairSources& from,
                              PairGather path) {
  gather_lanes<true>(batch, count, from, path);
}

void gather_pair_positions_batch(ContactBatch& batch, std::size_t count, const PairSources& from,
                                 PairGather path) {
  gather_lanes<false>(batch, count, from, path);
}

bool pair_gather_supported(PairGather path) {
  switch (path) {
    case PairGather::kMachine:
    case PairGather::kPortable:
      return true;
#if WETBASE_X86_INTRINSICS
    case PairGather::kAvx2:
    case PairGather::kAvx2Transposed:
      return cpu_has_avx2();
    case PairGather::kAvx512:
      return cpu_has_avx512();
#else
    default:
      return false;
#endif
  }
  return false;
}

const char* pair_gather_path() {
  switch (resolved(PairGather::kMachine)) {
    case PairGather::kAvx512:
      return "avx512";
    case PairGather::kAvx2:
      return "avx2";
    case PairGather::kAvx2Transposed:
      return "avx2-transposed";
    default:
      return "portable";
  }
}

namespace {
struct LaneNormal {
  double x, y, z, overlap_m;
};
// Lane l's unit normal (i -> j) and overlap, shared by both geometry kernels so that they give
// the same values. Coincident centres have no normal: the lane counts as apart (the dry pass
// lists every pair), with a zero normal so that nothing after is undefined. Inlined into each
// kernel's loop, which stays one vector loop.
[[gnu::always_inline]] inline LaneNormal lane_normal(const ContactBatch& b, std::size_t l) {
  const double dx = b.delta_x[l], dy = b.delta_y[l], dz = b.delta_z[l];
  const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
  const bool apart = dist > 0.0;
  const double inv = 1.0 / (apart ? dist : 1.0);
  return {inv * dx, inv * dy, inv * dz,
          apart ? b.radius_first_m[l] + b.radius_second_m[l] - dist : -1.0};
}
}  // namespace

WETBASE_KERNEL_CLONES
void contact_geometry_batch(ContactBatch& b, std::size_t count) {
  for (std::size_t l = 0; l < count; ++l) {
    const LaneNormal n = lane_normal(b, l);
    const double nx = n.x, ny = n.y, nz = n.z, overlap = n.overlap_m;
    const double lever_first = b.radius_first_m[l] - 0.5 * overlap;
    const double lever_second = -(b.radius_second_m[l] - 0.5 * overlap);
    const double ix = lever_first * nx, iy = lever_first * ny, iz = lever_first * nz;
    const double jx = lever_second * nx, jy = lever_second * ny, jz = lever_second * nz;
    const double wix = b.spin_first_x[l], wiy = b.spin_first_y[l], wiz = b.spin_first_z[l];
    const double wjx = b.spin_second_x[l], wjy = b.spin_second_y[l], wjz = b.spin_second_z[l];
    // (v_j + w_j x lever_j) - (v_i + w_i x lever_i)
    const double ax = b.velocity_second_x[l] + (wjy * jz - wjz * jy);
    const double ay = b.velocity_second_y[l] + (wjz * jx - wjx * jz);
    const double az = b.velocity_second_z[l] + (wjx * jy - wjy * jx);
    const double cx = b.velocity_first_x[l] + (wiy * iz - wiz * iy);
    const double cy = b.velocity_first_y[l] + (wiz * ix - wix * iz);
    const double cz = b.velocity_first_z[l] + (wix * iy - wiy * ix);
    b.normal_x[l] = nx;
    b.normal_y[l] = ny;
    b.normal_z[l] = nz;
    b.overlap_m[l] = overlap;
    b.lever_first_m[l] = lever_first;
    b.lever_second_m[l] = lever_second;
    b.velocity_x[l] = ax - cx;
    b.velocity_y[l] = ay - cy;
    b.velocity_z[l] = az - cz;
    b.normal_spin_rad_per_s[l] = 0.5 * ((wix + wjx) * nx + (wiy + wjy) * ny + (wiz + wjz) * nz);
  }
}

WETBASE_KERNEL_CLONES
void contact_normal_batch(ContactBatch& b, std::size_t count) {
  for (std::size_t l = 0; l < count; ++l) {
    const LaneNormal n = lane_normal(b, l);
    b.normal_x[l] = n.x;
    b.normal_y[l] = n.y;
    b.normal_z[l] = n.z;
    b.overlap_m[l] = n.overlap_m;
  }
}

namespace {
template <class ContactOf>
[[gnu::always_inline]] inline void wall_lane(ContactBatch& b, std::size_t l,
                                             const ContactOf& contact_of) {
  const double radius = b.radius_first_m[l];
  const SurfaceContact sc = contact_of(Vec3{b.delta_x[l], b.delta_y[l], b.delta_z[l]}, radius);
  const SurfaceMotion motion = surface_motion(
      sc, radius, Vec3{b.velocity_first_x[l], b.velocity_first_y[l], b.velocity_first_z[l]},
      Vec3{b.spin_first_x[l], b.spin_first_y[l], b.spin_first_z[l]}, Vec3{});
  b.set_surface_geometry(l, sc, motion);
}
}  // namespace

WETBASE_KERNEL_CLONES
void floor_lanes_batch(ContactBatch& b, std::size_t begin, std::size_t end,
                       const ContainerDef& box) {
  for (std::size_t l = begin; l < end; ++l)
    wall_lane(b, l, [&](const Vec3& center, double r) { return floor_contact(box, center, r); });
}

WETBASE_KERNEL_CLONES
void cylinder_lanes_batch(ContactBatch& b, std::size_t begin, std::size_t end,
                          const ContainerDef& box) {
  for (std::size_t l = begin; l < end; ++l)
    wall_lane(b, l, [&](const Vec3& center, double r) { return cylinder_contact(box, center, r); });
}

namespace {
// What every lane computes before the Coulomb test: the normal force, the tangential velocity,
// the stored overlap rotated into the contact plane, the spring and damper of the tangential
// law and its cap.
struct LaneLaw {
  bool touching;
  double normal_force, max_tangential, spring, damper;
  double tvx, tvy, tvz;  // tangential relative velocity
  double ox, oy, oz;     // stored overlap, rotated
};

[[gnu::always_inline]] inline LaneLaw lane_law(const ContactBatch& b, std::size_t l,
                                               double friction, double dt_s, bool rotate_history) {
  const double nx = b.normal_x[l], ny = b.normal_y[l], nz = b.normal_z[l];
  const double delta = b.overlap_m[l];
  const bool touching = delta > 0.0;
  const double vx = b.velocity_x[l], vy = b.velocity_y[l], vz = b.velocity_z[l];

  const double sqrt_overlap = std::sqrt(touching ? delta : 0.0);
  const double quarter_overlap = std::sqrt(sqrt_overlap);
  const double normal_speed = vx * nx + vy * ny + vz * nz;
  const double normal_force = b.normal_stiffness[l] * delta * sqrt_overlap -
                              b.normal_damping[l] * quarter_overlap * normal_speed -
                              b.moisture_force_N[l];

  const double tvx = vx - normal_speed * nx;
  const double tvy = vy - normal_speed * ny;
  const double tvz = vz - normal_speed * nz;

  // Rotate the stored overlap into the new contact plane and twist it about n.
  const double hx = b.history_x[l], hy = b.history_y[l], hz = b.history_z[l];
  const double stored_sq = hx * hx + hy * hy + hz * hz;
  const double along_n = hx * nx + hy * ny + hz * nz;
  const double px = hx - along_n * nx, py = hy - along_n * ny, pz = hz - along_n * nz;
  const double twist = b.normal_spin_rad_per_s[l] * dt_s;
  const double sx = twist * nx, sy = twist * ny, sz = twist * nz;
  const double qx = px - (py * sz - pz * sy);
  const double qy = py - (pz * sx - px * sz);
  const double qz = pz - (px * sy - py * sx);
  const double rotated_sq = qx * qx + qy * qy + qz * qz;
  const bool rescale = rotated_sq > 0.0;
  // One select of the factor instead of one per component: q * 1.0 is q, bit for bit. (The
  // inner guard only keeps the unused lanes' quotient finite.)
  const double scale = rescale ? std::sqrt(stored_sq / (rescale ? rotated_sq : 1.0)) : 1.0;
  const bool rotate = rotate_history && stored_sq > 0.0;
  return {touching,
          normal_force,
          normal_force > 0.0 ? friction * normal_force : 0.0,
          b.tangential_stiffness[l] * sqrt_overlap,
          b.tangential_damping[l] * quarter_overlap,
          tvx,
          tvy,
          tvz,
          rotate ? qx * scale : hx,
          rotate ? qy * scale : hy,
          rotate ? qz * scale : hz};
}

// lane_law over a batch, stored lane by lane: the law's passes first run this loop, whose square
// roots are independent from lane to lane, then their own, so that out-of-order execution
// overlaps the lanes' chains of square roots and divisions instead of waiting on each in turn
// (docs/decisions.md#law-chains). The same arithmetic, so the same bits.
struct LaneLaws {
  alignas(64) double normal_force[ContactBatch::kCapacity];
  alignas(64) double max_tangential[ContactBatch::kCapacity];
  alignas(64) double spring[ContactBatch::kCapacity];
  alignas(64) double damper[ContactBatch::kCapacity];
  alignas(64) double tvx[ContactBatch::kCapacity];
  alignas(64) double tvy[ContactBatch::kCapacity];
  alignas(64) double tvz[ContactBatch::kCapacity];
  alignas(64) double ox[ContactBatch::kCapacity];
  alignas(64) double oy[ContactBatch::kCapacity];
  alignas(64) double oz[ContactBatch::kCapacity];

  [[gnu::always_inline]] void fill(const ContactBatch& b, std::size_t count, double friction,
                                   double dt_s, bool rotate_history) {
    for (std::size_t l = 0; l < count; ++l) {
      const LaneLaw law = lane_law(b, l, friction, dt_s, rotate_history);
      normal_force[l] = law.normal_force;
      max_tangential[l] = law.max_tangential;
      spring[l] = law.spring;
      damper[l] = law.damper;
      tvx[l] = law.tvx;
      tvy[l] = law.tvy;
      tvz[l] = law.tvz;
      ox[l] = law.ox;
      oy[l] = law.oy;
      oz[l] = law.oz;
    }
  }
  [[gnu::always_inline]] LaneLaw operator()(const ContactBatch& b, std::size_t l) const {
    return {b.overlap_m[l] > 0.0,
            normal_force[l],
            max_tangential[l],
            spring[l],
            damper[l],
            tvx[l],
            tvy[l],
            tvz[l],
            ox[l],
            oy[l],
            oz[l]};
  }
};

// Force on j and the torques about each centre: F = F_n n + F_t, T_i = l_i x (-F_t),
// T_j = l_j x F_t. A gap (or exact touching) carries the moisture force alone. (ox, oy, oz) is
// the updated history, (fx, fy, fz) the tangential force.
[[gnu::always_inline]] inline void store_lane(ContactBatch& b, std::size_t l, const LaneLaw& law,
                                              double ox, double oy, double oz, double fx, double fy,
                                              double fz) {
  const bool touching = law.touching;
  const double nx = b.normal_x[l], ny = b.normal_y[l], nz = b.normal_z[l];
  const double moisture_x = -b.moisture_force_N[l] * nx;
  const double moisture_y = -b.moisture_force_N[l] * ny;
  const double moisture_z = -b.moisture_force_N[l] * nz;
  const double ix = b.lever_first_m[l] * nx, iy = b.lever_first_m[l] * ny,
               iz = b.lever_first_m[l] * nz;
  const double jx = b.lever_second_m[l] * nx, jy = b.lever_second_m[l] * ny,
               jz = b.lever_second_m[l] * nz;
  b.force_x[l] = touching ? law.normal_force * nx + fx : moisture_x;
  b.force_y[l] = touching ? law.normal_force * ny + fy : moisture_y;
  b.force_z[l] = touching ? law.normal_force * nz + fz : moisture_z;
  // l_i x (-F_t) as (F_t x l_i): (-a) - (-b) and b - a round alike, zeros included.
  b.torque_first_x[l] = touching ? iz * fy - iy * fz : 0.0;
  b.torque_first_y[l] = touching ? ix * fz - iz * fx : 0.0;
  b.torque_first_z[l] = touching ? iy * fx - ix * fy : 0.0;
  b.torque_second_x[l] = touching ? jy * fz - jz * fy : 0.0;
  b.torque_second_y[l] = touching ? jz * fx - jx * fz : 0.0;
  b.torque_second_z[l] = touching ? jx * fy - jy * fx : 0.0;
  b.history_x[l] = touching ? ox : 0.0;
  b.history_y[l] = touching ? oy : 0.0;
  b.history_z[l] = touching ? oz : 0.0;
}

// A touching lane whose trial force and sticking force both lie below this fraction of the
// squared Coulomb limit surely sticks and is not capped in hertz_mindlin_exact: there
// sqrt(trial_sq) <= sqrt(0.98 (1 + 3 eps)) mu F_n < mu F_n, so the slip and the cap select the
// sticking values, which are what the fast pass computes. The margin is some 1e14 ulps wide;
// lanes inside it (and NaN, which fails every comparison) are evaluated again exactly.
constexpr double kSurelySticksSq = 0.98;

[[gnu::always_inline]] inline bool near_coulomb_limit(const LaneLaw& law, double trial_sq,
                                                      double sticking_force_sq) {
  const double limit_sq = kSurelySticksSq * (law.max_tangential * law.max_tangential);
  return law.touching && !(trial_sq < limit_sq && sticking_force_sq < limit_sq);
}

// The whole law, the Coulomb slip and cap included (what hertz_mindlin_contact computes); also
// notes in near_limit[l] which lanes hertz_mindlin_sticking would have handed on.
WETBASE_KERNEL_CLONES
void hertz_mindlin_exact(ContactBatch& b, std::size_t count, double friction, double dt_s,
                         bool rotate_history, double* near_limit) {
  LaneLaws laws;
  laws.fill(b, count, friction, dt_s, rotate_history);
  // The slip, in a loop of its own for the same reason: the trial force's square root and the
  // reset's division before the cap's. laws.ox/oy/oz become the updated history.
  alignas(64) double trial_sq_of[ContactBatch::kCapacity];
  for (std::size_t l = 0; l < count; ++l) {
    const double spring = laws.spring[l], damper = laws.damper[l];
    const double max_tangential = laws.max_tangential[l];
    const double tvx = laws.tvx[l], tvy = laws.tvy[l], tvz = laws.tvz[l];
    const double trial_x = -spring * laws.ox[l] - damper * tvx;
    const double trial_y = -spring * laws.oy[l] - damper * tvy;
    const double trial_z = -spring * laws.oz[l] - damper * tvz;
    const double trial_sq = trial_x * trial_x + trial_y * trial_y + trial_z * trial_z;
    const double trial_norm = std::sqrt(trial_sq);
    const bool slipping = trial_norm > max_tangential;
    // Slip: the spring alone sits at the cap (the guard only keeps unused lanes finite).
    const double reset = -max_tangential / (spring * (trial_norm > 0.0 ? trial_norm : 1.0));
    const bool reset_zero = !(trial_norm > 0.0);
    trial_sq_of[l] = trial_sq;
    laws.ox[l] = slipping ? (reset_zero ? 0.0 : reset * trial_x) : laws.ox[l] + dt_s * tvx;
    laws.oy[l] = slipping ? (reset_zero ? 0.0 : reset * trial_y) : laws.oy[l] + dt_s * tvy;
    laws.oz[l] = slipping ? (reset_zero ? 0.0 : reset * trial_z) : laws.oz[l] + dt_s * tvz;
  }
  for (std::size_t l = 0; l < count; ++l) {
    const LaneLaw law = laws(b, l);
    const double spring = law.spring, damper = law.damper, max_tangential = law.max_tangential;
    double fx = -spring * law.ox - damper * law.tvx;
    double fy = -spring * law.oy - damper * law.tvy;
    double fz = -spring * law.oz - damper * law.tvz;
    const double force_sq = fx * fx + fy * fy + fz * fz;
    const bool capped = force_sq > max_tangential * max_tangential;
    const double cap = max_tangential / std::sqrt(capped ? force_sq : 1.0);
    fx = capped ? fx * cap : fx;
    fy = capped ? fy * cap : fy;
    fz = capped ? fz * cap : fz;
    // A slipping lane's trial force is past the limit, so its (reset) force_sq need not be the
    // sticking one for the flag to be hertz_mindlin_sticking's.
    near_limit[l] = near_coulomb_limit(law, trial_sq_of[l], force_sq) ? 1.0 : 0.0;
    store_lane(b, l, law, law.ox, law.oy, law.oz, fx, fy, fz);
  }
}

// The law for lanes that stick, without the slip reset's division and the cap's square root
// and division; returns in near_limit[l] whether the lane needs hertz_mindlin_exact instead,
// and leaves such a lane's history as it was read.
WETBASE_KERNEL_CLONES
void hertz_mindlin_sticking(ContactBatch& b, std::size_t count, double friction, double dt_s,
                            bool rotate_history, double* near_limit) {
  LaneLaws laws;
  laws.fill(b, count, friction, dt_s, rotate_history);
  for (std::size_t l = 0; l < count; ++l) {
    const double hx = b.history_x[l], hy = b.history_y[l], hz = b.history_z[l];
    const LaneLaw law = laws(b, l);
    const double spring = law.spring, damper = law.damper;
    const double trial_x = -spring * law.ox - damper * law.tvx;
    const double trial_y = -spring * law.oy - damper * law.tvy;
    const double trial_z = -spring * law.oz - damper * law.tvz;
    const double trial_sq = trial_x * trial_x + trial_y * trial_y + trial_z * trial_z;
    const double ox = law.ox + dt_s * law.tvx;
    const double oy = law.oy + dt_s * law.tvy;
    const double oz = law.oz + dt_s * law.tvz;
    const double fx = -spring * ox - damper * law.tvx;
    const double fy = -spring * oy - damper * law.tvy;
    const double fz = -spring * oz - damper * law.tvz;
    const double force_sq = fx * fx + fy * fy + fz * fz;
    const bool exact = near_coulomb_limit(law, trial_sq, force_sq);
    near_limit[l] = exact ? 1.0 : 0.0;
    store_lane(b, l, law, exact ? hx : ox, exact ? hy : oy, exact ? hz : oz, fx, fy, fz);
  }
}

// What hertz_mindlin_exact reads and what it writes, for moving lanes between batches.
using LaneArray = double (ContactBatch::*)[ContactBatch::kCapacity];
constexpr LaneArray kLawInputs[] = {
    &ContactBatch::normal_x,         &ContactBatch::normal_y,
    &ContactBatch::normal_z,         &ContactBatch::overlap_m,
    &ContactBatch::velocity_x,       &ContactBatch::velocity_y,
    &ContactBatch::velocity_z,       &ContactBatch::normal_spin_rad_per_s,
    &ContactBatch::normal_stiffness, &ContactBatch::tangential_stiffness,
    &ContactBatch::normal_damping,   &ContactBatch::tangential_damping,
    &ContactBatch::moisture_force_N, &ContactBatch::history_x,
    &ContactBatch::history_y,        &ContactBatch::history_z,
    &ContactBatch::lever_first_m,    &ContactBatch::lever_second_m};
constexpr LaneArray kLawOutputs[] = {
    &ContactBatch::force_x,         &ContactBatch::force_y,         &ContactBatch::force_z,
    &ContactBatch::torque_first_x,  &ContactBatch::torque_first_y,  &ContactBatch::torque_first_z,
    &ContactBatch::torque_second_x, &ContactBatch::torque_second_y, &ContactBatch::torque_second_z,
    &ContactBatch::history_x,       &ContactBatch::history_y,       &ContactBatch::history_z};

// Lane by lane, every field of a lane in a loop of fixed length: a batch has about two such
// lanes, and a loop over them per field ended in a branch the predictor could not know.
void pack_law_lanes(ContactBatch& packed, const ContactBatch& b, const unsigned* lanes,
                    std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const unsigned l = lanes[k];
    // Unrolled, so that each field is a load and a store at fixed offsets: GCC unrolls the
    // twelve outputs below by itself but kept this as a loop over the table of members.
#pragma GCC unroll 18
    for (const LaneArray field : kLawInputs)
      (packed.*field)[k] = (b.*field)[l];
  }
}

void unpack_law_lanes(ContactBatch& b, const ContactBatch& packed, const unsigned* lanes,
                      std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const unsigned l = lanes[k];
    for (const LaneArray field : kLawOutputs)
      (b.*field)[l] = (packed.*field)[k];
  }
}

// Bit l set where flag[l] != 0, for lanes [0, count): four lanes a compare with AVX2, where the
// one-lane loop's counter made each lane wait on the last.
static_assert(ContactBatch::kCapacity <= 64, "the near-limit lanes are listed in 64 bits");
#if WETBASE_X86_INTRINSICS
// Lanes [0, whole), whole a multiple of four.
WETBASE_AVX2 std::uint64_t nonzero_groups_avx2(const double* flag, std::size_t whole) {
  std::uint64_t mask = 0;
  for (std::size_t l = 0; l < whole; l += 4) {
    const __m256d nonzero =
        _mm256_cmp_pd(_mm256_loadu_pd(flag + l), _mm256_setzero_pd(), _CMP_NEQ_UQ);
    mask |= static_cast<std::uint64_t>(_mm256_movemask_pd(nonzero)) << l;
  }
  return mask;
}
#endif
std::uint64_t nonzero_lanes(const double* flag, std::size_t count) {
  std::uint64_t mask = 0;
  std::size_t l = 0;
#if WETBASE_X86_INTRINSICS
  static const bool avx2 = cpu_has_avx2();
  if (avx2) {
    l = count / 4 * 4;
    mask = nonzero_groups_avx2(flag, l);
  }
#endif
  for (; l < count; ++l)
    mask |= static_cast<std::uint64_t>(flag[l] != 0.0) << l;
  return mask;
}
}  // namespace

void hertz_mindlin_batch(ContactBatch& b, std::size_t count, double friction, double dt_s,
                         bool rotate_history, CoulombPath path) {
  // After a batch with any lane near the Coulomb limit, the next batch of this thread goes
  // whole to the exact law (the pair order is spatial, so neighbouring batches are alike): with
  // each of the law's chains of square roots in a loop of its own (LaneLaws), the exact law
  // costs about what the sticking pass does, so packing even a few lanes to evaluate them again
  // costs more than it saves. Swept on the AVX-512 and AVX2 clones, this beat every share of
  // near-limit lanes tried for packing and ran as fast as every batch exact
  // (docs/decisions.md#coulomb-path). A settled bed at rest,
  // with no lane near the limit, keeps the sticking pass. Every path gives the same bits.
  thread_local bool last_had_near_limit = false;
  alignas(64) double near_limit[ContactBatch::kCapacity];
  if (path == CoulombPath::kExact || (path == CoulombPath::kAdaptive && last_had_near_limit)) {
    hertz_mindlin_exact(b, count, friction, dt_s, rotate_history, near_limit);
    last_had_near_limit = nonzero_lanes(near_limit, count) != 0;
    return;
  }
  hertz_mindlin_sticking(b, count, friction, dt_s, rotate_history, near_limit);
  std::uint64_t near_lanes = nonzero_lanes(near_limit, count);
  last_had_near_limit = near_lanes != 0;
  if (near_lanes == 0)
    return;
  const auto near = static_cast<std::size_t>(std::popcount(near_lanes));
  unsigned lanes[ContactBatch::kCapacity];
  for (std::size_t k = 0; near_lanes != 0; ++k, near_lanes &= near_lanes - 1)
    lanes[k] = static_cast<unsigned>(std::countr_zero(near_lanes));
  // The lanes near the Coulomb limit, packed into a batch of their own so that the exact law
  // runs vectorised over them alone.
  thread_local ContactBatch packed;
  pack_law_lanes(packed, b, lanes, near);
  // Rounded up to whole vectors of eight lanes (the AVX-512 clone's width, two of the AVX2
  // clone's), so that the exact law has no tail loop: with about 12 such lanes in a batch, the
  // tails of four lanes and fewer, lane by lane, were a large share of the exact pass in the
  // lwd-cycle scene (docs/decisions.md#coulomb-path). The padding lanes are gaps (overlap 0)
  // holding an earlier batch's finite inputs; their outputs are never read back.
  const std::size_t whole = (near + 7) / 8 * 8;
  for (std::size_t k = near; k < whole; ++k)
    packed.overlap_m[k] = 0.0;
  hertz_mindlin_exact(packed, whole, friction, dt_s, rotate_history, near_limit);
  unpack_law_lanes(b, packed, lanes, near);
}

namespace {
// Lane l's results added to the sums, as the pair pass adds them one lane at a time.
[[gnu::always_inline]] inline void add_lane_results(const ContactBatch& b, std::size_t l,
                                                    PaddedVec3* force, PaddedVec3* torque,
                                                    Vec3* history) {
  history[b.history_slot[l]] = {b.history_x[l], b.history_y[l], b.history_z[l]};
  add_pair_to_sums(force, torque, b.first[l], b.second[l],
                   Vec3{b.force_x[l], b.force_y[l], b.force_z[l]},
                   Vec3{b.torque_first_x[l], b.torque_first_y[l], b.torque_first_z[l]},
                   Vec3{b.torque_second_x[l], b.torque_second_y[l], b.torque_second_z[l]});
}

#if WETBASE_X86_INTRINSICS
// GCC 12 warns that the unpack and extract intrinsics' pass-through operand
// (_mm512_undefined_pd, never read under their all-ones mask) may be used uninitialised once
// they are inlined here; a false positive of those headers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Eight lanes of one result (the lanes in mask m of x, y, z) as four registers of two lanes
// each, every lane (x, y, z, 0): lanes (0 | 2), (1 | 3), (4 | 6), (5 | 7).
struct EightLanes {
  __m512d lanes02, lanes13, lanes46, lanes57;
};
WETBASE_AVX512 inline EightLanes eight_lanes(__mmask8 m, const double* x, const double* y,
                                             const double* z) {
  const __m512d vx = _mm512_maskz_loadu_pd(m, x), vy = _mm512_maskz_loadu_pd(m, y);
  const __m512d vz = _mm512_maskz_loadu_pd(m, z);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d xy_even = _mm512_unpacklo_pd(vx, vy);   // x0 y0 x2 y2 x4 y4 x6 y6
  const __m512d xy_odd = _mm512_unpackhi_pd(vx, vy);    // x1 y1 x3 y3 x5 y5 x7 y7
  const __m512d z_even = _mm512_unpacklo_pd(vz, zero);  // z0 0 z2 0 z4 0 z6 0
  const __m512d z_odd = _mm512_unpackhi_pd(vz, zero);   // z1 0 z3 0 z5 0 z7 0
  const __m512i low = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0);
  const __m512i high = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
  return {_mm512_permutex2var_pd(xy_even, low, z_even), _mm512_permutex2var_pd(xy_odd, low, z_odd),
          _mm512_permutex2var_pd(xy_even, high, z_even),
          _mm512_permutex2var_pd(xy_odd, high, z_odd)};
}
// Lane k (0-7) of eight_lanes' registers.
WETBASE_AVX512 inline __m256d lane_of(const EightLanes& v, int k) {
  const __m512d& two =
      (k & 4) ? ((k & 1) ? v.lanes57 : v.lanes46) : ((k & 1) ? v.lanes13 : v.lanes02);
  return (k & 2) ? _mm512_extractf64x4_pd(two, 1) : _mm512_castpd512_pd256(two);
}
// sum += add (or -= where subtract) for one padded sum: x, y, z and the unused fourth double
// (add's is 0, so it stays 0) by one aligned 32-byte load and store. A lane's next sum to the
// same particle takes the stored value by store-to-load forwarding, which a masked store of
// an unpadded Vec3 defeated; a 16-byte and an 8-byte load and store, as the scalar code does on
// an unpadded Vec3, are slower still (docs/decisions.md#padded-sums).
WETBASE_AVX512 inline void add_xyz(PaddedVec3* sum, __m256d add, bool subtract) {
  double* d = &sum->x;
  const __m256d old = _mm256_load_pd(d);
  _mm256_store_pd(d, subtract ? _mm256_sub_pd(old, add) : _mm256_add_pd(old, add));
}
WETBASE_AVX512 inline void store_xyz(double* to, __m256d v) {
  _mm_storeu_pd(to, _mm256_castpd256_pd128(v));
  _mm_store_sd(to + 2, _mm256_extractf128_pd(v, 1));
}
WETBASE_AVX512 void add_pair_results_avx512(const ContactBatch& b, std::size_t count,
                                            PaddedVec3* force, PaddedVec3* torque,
                                            double* history) {
  for (std::size_t l = 0; l < count; l += 8) {
    const std::size_t n = count - l < 8 ? count - l : 8;
    const auto m = static_cast<__mmask8>((1u << n) - 1u);
    const EightLanes f = eight_lanes(m, b.force_x + l, b.force_y + l, b.force_z + l);
    const EightLanes tf =
        eight_lanes(m, b.torque_first_x + l, b.torque_first_y + l, b.torque_first_z + l);
    const EightLanes ts =
        eight_lanes(m, b.torque_second_x + l, b.torque_second_y + l, b.torque_second_z + l);
    const EightLanes h = eight_lanes(m, b.history_x + l, b.history_y + l, b.history_z + l);
#pragma GCC unroll 8
    for (int k = 0; k < 8; ++k) {
      if (static_cast<std::size_t>(k) == n)
        break;
      const std::size_t lane = l + static_cast<std::size_t>(k);
      store_xyz(history + 3 * std::size_t{b.history_slot[lane]}, lane_of(h, k));
      const std::uint32_t i = b.first[lane], j = b.second[lane];
      const __m256d on_second = lane_of(f, k);
      add_xyz(force + i, on_second, true);
      add_xyz(torque + i, lane_of(tf, k), false);
      add_xyz(force + j, on_second, false);
      add_xyz(torque + j, lane_of(ts, k), false);
    }
  }
}
#pragma GCC diagnostic pop
#endif
}  // namespace

void add_pair_results_batch(const ContactBatch& b, std::size_t count, PaddedVec3* force_N,
                            PaddedVec3* torque_N_m, Vec3* history) {
#if WETBASE_X86_INTRINSICS
  static const bool avx512 = cpu_has_avx512();
  if (avx512)
    return add_pair_results_avx512(b, count, force_N, torque_N_m, &history[0].x);
#endif
  for (std::size_t l = 0; l < count; ++l)
    add_lane_results(b, l, force_N, torque_N_m, history);
}

}  // namespace wetbase::sim
