#include "sim_core/contact_batch.hpp"

#include "sim_core/kernel_clones.hpp"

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

struct PairInputs {
  const double* position;  // x, y, z of each particle, consecutive (Vec3 arrays)
  const double* velocity;
  const double* spin;
  const double* radius;
  const double* coefficients;  // k_n, k_t, eta_n, eta_t of each pair (PairCoefficients)
  const double* history;       // x, y, z of each history slot
};
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(PairCoefficients) == 4 * sizeof(double),
              "the gathers index Vec3 and PairCoefficients arrays as arrays of doubles");

// Lanes [begin, end).
void gather_portable(ContactBatch& b, std::size_t begin, std::size_t end, const PairInputs& in) {
  for (std::size_t l = begin; l < end; ++l) {
    const std::size_t i = 3 * std::size_t{b.first[l]}, j = 3 * std::size_t{b.second[l]};
    const std::size_t c = 4 * std::size_t{b.pair[l]}, h = 3 * std::size_t{b.history_slot[l]};
    b.delta_x[l] = in.position[j] - in.position[i];
    b.delta_y[l] = in.position[j + 1] - in.position[i + 1];
    b.delta_z[l] = in.position[j + 2] - in.position[i + 2];
    b.radius_first_m[l] = in.radius[b.first[l]];
    b.radius_second_m[l] = in.radius[b.second[l]];
    double* const first_motion[] = {b.velocity_first_x, b.velocity_first_y, b.velocity_first_z,
                                    b.spin_first_x,     b.spin_first_y,     b.spin_first_z};
    double* const second_motion[] = {b.velocity_second_x, b.velocity_second_y, b.velocity_second_z,
                                     b.spin_second_x,     b.spin_second_y,     b.spin_second_z};
    for (std::size_t d = 0; d < 3; ++d) {
      first_motion[d][l] = in.velocity[i + d];
      second_motion[d][l] = in.velocity[j + d];
      first_motion[3 + d][l] = in.spin[i + d];
      second_motion[3 + d][l] = in.spin[j + d];
    }
    b.normal_stiffness[l] = in.coefficients[c];
    b.tangential_stiffness[l] = in.coefficients[c + 1];
    b.normal_damping[l] = in.coefficients[c + 2];
    b.tangential_damping[l] = in.coefficients[c + 3];
    b.history_x[l] = in.history[h];
    b.history_y[l] = in.history[h + 1];
    b.history_z[l] = in.history[h + 2];
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__)
#define WETBASE_GATHER_INTRINSICS 1

// Eight lanes per step; the last step's lanes past count are masked (no load, no store).
// (Helpers, not lambdas: a lambda would not carry the target and could not hold the
// intrinsics.)
__attribute__((target("avx512f,avx512vl"))) inline __m256i lane_index_avx512(const unsigned* a,
                                                                             std::size_t l,
                                                                             __mmask8 m,
                                                                             int scale) {
  const __m256i index = _mm256_maskz_loadu_epi32(m, reinterpret_cast<const int*>(a + l));
  return _mm256_mullo_epi32(index, _mm256_set1_epi32(scale));
}
__attribute__((target("avx512f,avx512vl"))) inline void gather_avx512_lanes(double* to,
                                                                            std::size_t l,
                                                                            __mmask8 m, __m256i at,
                                                                            const double* base) {
  _mm512_mask_storeu_pd(to + l, m, _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, at, base, 8));
}
__attribute__((target("avx512f,avx512vl"))) void gather_avx512(ContactBatch& b, std::size_t count,
                                                               const PairInputs& in) {
  double* const velocity_first[] = {b.velocity_first_x, b.velocity_first_y, b.velocity_first_z};
  double* const velocity_second[] = {b.velocity_second_x, b.velocity_second_y, b.velocity_second_z};
  double* const spin_first[] = {b.spin_first_x, b.spin_first_y, b.spin_first_z};
  double* const spin_second[] = {b.spin_second_x, b.spin_second_y, b.spin_second_z};
  double* const history[] = {b.history_x, b.history_y, b.history_z};
  double* const coefficient[] = {b.normal_stiffness, b.tangential_stiffness, b.normal_damping,
                                 b.tangential_damping};
  double* const delta[] = {b.delta_x, b.delta_y, b.delta_z};
  for (std::size_t l = 0; l < count; l += 8) {
    const std::size_t left = count - l;
    const __mmask8 m = left >= 8 ? __mmask8(0xff) : __mmask8((1u << left) - 1u);
    const __m256i i = lane_index_avx512(b.first, l, m, 1), j = lane_index_avx512(b.second, l, m, 1);
    const __m256i i3 = lane_index_avx512(b.first, l, m, 3);
    const __m256i j3 = lane_index_avx512(b.second, l, m, 3);
    const __m256i c4 = lane_index_avx512(b.pair, l, m, 4);
    const __m256i h3 = lane_index_avx512(b.history_slot, l, m, 3);
    const __m512d zero = _mm512_setzero_pd();
    for (int d = 0; d < 3; ++d) {
      const __m512d xi = _mm512_mask_i32gather_pd(zero, m, i3, in.position + d, 8);
      const __m512d xj = _mm512_mask_i32gather_pd(zero, m, j3, in.position + d, 8);
      _mm512_mask_storeu_pd(delta[d] + l, m, _mm512_sub_pd(xj, xi));
      gather_avx512_lanes(velocity_first[d], l, m, i3, in.velocity + d);
      gather_avx512_lanes(velocity_second[d], l, m, j3, in.velocity + d);
      gather_avx512_lanes(spin_first[d], l, m, i3, in.spin + d);
      gather_avx512_lanes(spin_second[d], l, m, j3, in.spin + d);
      gather_avx512_lanes(history[d], l, m, h3, in.history + d);
    }
    gather_avx512_lanes(b.radius_first_m, l, m, i, in.radius);
    gather_avx512_lanes(b.radius_second_m, l, m, j, in.radius);
    for (int d = 0; d < 4; ++d)
      gather_avx512_lanes(coefficient[d], l, m, c4, in.coefficients + d);
  }
}

// Four lanes per step, the last few by the portable copy.
__attribute__((target("avx2"))) inline __m128i lane_index_avx2(const unsigned* a, std::size_t l,
                                                               int scale) {
  const __m128i index = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + l));
  return _mm_mullo_epi32(index, _mm_set1_epi32(scale));
}
// The masked form with a zero source: the plain _mm256_i32gather_pd reads an uninitialised
// register in GCC 12's header (-Wmaybe-uninitialized).
__attribute__((target("avx2"))) inline __m256d gather_avx2_pd(const double* base, __m128i at) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, at, all, 8);
}
__attribute__((target("avx2"))) inline void gather_avx2_lanes(double* to, std::size_t l, __m128i at,
                                                              const double* base) {
  _mm256_storeu_pd(to + l, gather_avx2_pd(base, at));
}
__attribute__((target("avx2"))) void gather_avx2(ContactBatch& b, std::size_t count,
                                                 const PairInputs& in) {
  double* const velocity_first[] = {b.velocity_first_x, b.velocity_first_y, b.velocity_first_z};
  double* const velocity_second[] = {b.velocity_second_x, b.velocity_second_y, b.velocity_second_z};
  double* const spin_first[] = {b.spin_first_x, b.spin_first_y, b.spin_first_z};
  double* const spin_second[] = {b.spin_second_x, b.spin_second_y, b.spin_second_z};
  double* const history[] = {b.history_x, b.history_y, b.history_z};
  double* const coefficient[] = {b.normal_stiffness, b.tangential_stiffness, b.normal_damping,
                                 b.tangential_damping};
  double* const delta[] = {b.delta_x, b.delta_y, b.delta_z};
  const std::size_t whole = count / 4 * 4;
  for (std::size_t l = 0; l < whole; l += 4) {
    const __m128i i = lane_index_avx2(b.first, l, 1), j = lane_index_avx2(b.second, l, 1);
    const __m128i i3 = lane_index_avx2(b.first, l, 3), j3 = lane_index_avx2(b.second, l, 3);
    const __m128i c4 = lane_index_avx2(b.pair, l, 4);
    const __m128i h3 = lane_index_avx2(b.history_slot, l, 3);
    for (int d = 0; d < 3; ++d) {
      const __m256d xi = gather_avx2_pd(in.position + d, i3);
      const __m256d xj = gather_avx2_pd(in.position + d, j3);
      _mm256_storeu_pd(delta[d] + l, _mm256_sub_pd(xj, xi));
      gather_avx2_lanes(velocity_first[d], l, i3, in.velocity + d);
      gather_avx2_lanes(velocity_second[d], l, j3, in.velocity + d);
      gather_avx2_lanes(spin_first[d], l, i3, in.spin + d);
      gather_avx2_lanes(spin_second[d], l, j3, in.spin + d);
      gather_avx2_lanes(history[d], l, h3, in.history + d);
    }
    gather_avx2_lanes(b.radius_first_m, l, i, in.radius);
    gather_avx2_lanes(b.radius_second_m, l, j, in.radius);
    for (int d = 0; d < 4; ++d)
      gather_avx2_lanes(coefficient[d], l, c4, in.coefficients + d);
  }
  gather_portable(b, whole, count, in);
}
#endif

}  // namespace

void gather_pair_inputs_batch(ContactBatch& batch, std::size_t count, const Vec3* position_m,
                              const Vec3* velocity_m_per_s, const Vec3* angular_velocity_rad_per_s,
                              const double* radius_m, const PairCoefficients* coefficients,
                              const Vec3* tangential_history_m) {
  if (count == 0)
    return;
  const PairInputs in{&position_m[0].x,
                      &velocity_m_per_s[0].x,
                      &angular_velocity_rad_per_s[0].x,
                      radius_m,
                      &coefficients[0].normal_stiffness,
                      &tangential_history_m[0].x};
#ifdef WETBASE_GATHER_INTRINSICS
  static const int level = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")
                               ? 2
                           : __builtin_cpu_supports("avx2") ? 1
                                                            : 0;
  if (level == 2)
    return gather_avx512(batch, count, in);
  if (level == 1)
    return gather_avx2(batch, count, in);
#endif
  gather_portable(batch, 0, count, in);
}

WETBASE_KERNEL_CLONES
void contact_geometry_batch(ContactBatch& b, std::size_t count) {
  for (std::size_t l = 0; l < count; ++l) {
    const double dx = b.delta_x[l], dy = b.delta_y[l], dz = b.delta_z[l];
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / dist;
    const double nx = inv * dx, ny = inv * dy, nz = inv * dz;
    const double overlap = b.radius_first_m[l] + b.radius_second_m[l] - dist;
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
void hertz_mindlin_batch(ContactBatch& b, std::size_t count, double friction, double dt_s,
                         bool rotate_history) {
  for (std::size_t l = 0; l < count; ++l) {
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
    const double scale = std::sqrt(stored_sq / (rotated_sq > 0.0 ? rotated_sq : 1.0));
    const bool rotate = rotate_history && stored_sq > 0.0;
    const bool rescale = rotated_sq > 0.0;
    double ox = rotate ? (rescale ? qx * scale : qx) : hx;
    double oy = rotate ? (rescale ? qy * scale : qy) : hy;
    double oz = rotate ? (rescale ? qz * scale : qz) : hz;

    const double spring = b.tangential_stiffness[l] * sqrt_overlap;
    const double damper = b.tangential_damping[l] * quarter_overlap;
    const double max_tangential = normal_force > 0.0 ? friction * normal_force : 0.0;

    const double trial_x = -spring * ox - damper * tvx;
    const double trial_y = -spring * oy - damper * tvy;
    const double trial_z = -spring * oz - damper * tvz;
    const double trial_norm = std::sqrt(trial_x * trial_x + trial_y * trial_y + trial_z * trial_z);
    const bool slipping = trial_norm > max_tangential;
    // Slip: the spring alone sits at the cap (the guard only keeps unused lanes finite).
    const double reset = -max_tangential / (spring * (trial_norm > 0.0 ? trial_norm : 1.0));
    const bool reset_zero = !(trial_norm > 0.0);
    ox = slipping ? (reset_zero ? 0.0 : reset * trial_x) : ox + dt_s * tvx;
    oy = slipping ? (reset_zero ? 0.0 : reset * trial_y) : oy + dt_s * tvy;
    oz = slipping ? (reset_zero ? 0.0 : reset * trial_z) : oz + dt_s * tvz;

    double fx = -spring * ox - damper * tvx;
    double fy = -spring * oy - damper * tvy;
    double fz = -spring * oz - damper * tvz;
    const double force_sq = fx * fx + fy * fy + fz * fz;
    const bool capped = force_sq > max_tangential * max_tangential;
    const double cap = max_tangential / std::sqrt(capped ? force_sq : 1.0);
    fx = capped ? fx * cap : fx;
    fy = capped ? fy * cap : fy;
    fz = capped ? fz * cap : fz;

    // Force on j and the torques about each centre: F = F_n n + F_t, T_i = l_i x (-F_t),
    // T_j = l_j x F_t. A gap (or exact touching) carries the moisture force alone.
    const double moisture_x = -b.moisture_force_N[l] * nx;
    const double moisture_y = -b.moisture_force_N[l] * ny;
    const double moisture_z = -b.moisture_force_N[l] * nz;
    const double ix = b.lever_first_m[l] * nx, iy = b.lever_first_m[l] * ny,
                 iz = b.lever_first_m[l] * nz;
    const double jx = b.lever_second_m[l] * nx, jy = b.lever_second_m[l] * ny,
                 jz = b.lever_second_m[l] * nz;
    const double gx = -fx, gy = -fy, gz = -fz;
    b.force_x[l] = touching ? normal_force * nx + fx : moisture_x;
    b.force_y[l] = touching ? normal_force * ny + fy : moisture_y;
    b.force_z[l] = touching ? normal_force * nz + fz : moisture_z;
    b.torque_first_x[l] = touching ? iy * gz - iz * gy : 0.0;
    b.torque_first_y[l] = touching ? iz * gx - ix * gz : 0.0;
    b.torque_first_z[l] = touching ? ix * gy - iy * gx : 0.0;
    b.torque_second_x[l] = touching ? jy * fz - jz * fy : 0.0;
    b.torque_second_y[l] = touching ? jz * fx - jx * fz : 0.0;
    b.torque_second_z[l] = touching ? jx * fy - jy * fx : 0.0;
    b.history_x[l] = touching ? ox : 0.0;
    b.history_y[l] = touching ? oy : 0.0;
    b.history_z[l] = touching ? oz : 0.0;
  }
}

}  // namespace wetbase::sim
