#include "sim_core/contact_batch.hpp"

#include "sim_core/kernel_clones.hpp"

#include <cmath>

namespace wetbase::sim {

// Each line mirrors a line of the scalar path (World::compute_forces_with before batching, and
// hertz_mindlin_contact); keep them in step: tests/sim_core/test_contact_batch.cpp compares
// the two bit for bit.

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
