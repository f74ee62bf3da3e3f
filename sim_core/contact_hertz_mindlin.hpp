#pragma once

#include <cmath>

#include "sim_core/material.hpp"
#include "sim_core/vec3.hpp"

namespace wetbase::sim {

// Relative motion at one contact, as seen from body 1 (memo section 1.2.1).
struct ContactKinematics {
  Vec3 normal;                         // unit normal from body 1 to body 2
  double overlap_m = 0.0;              // delta_n; > 0 touching (memo eq 8)
  Vec3 relative_velocity_m_per_s;      // velocity of body 2 minus body 1 at the contact point
  double normal_spin_rad_per_s = 0.0;  // (omega_1 + omega_2) / 2 . n (memo eq 2, omega tilde)
};

// Force on body 2; body 1 receives the opposite. Normal part > 0 is compression.
struct ContactForce {
  double normal_N = 0.0;
  Vec3 tangential_N;
};

// Hill contact law of the PFC memo, section 1.2.2, for one step of length dt:
//   F_n = k_n d^1.5 + eta_n d^0.25 d_dot                (eq 9)
//   F_n -= F_m                                          (eq 10; F_m from the moisture law)
//   effective tangential overlap rotated into the new contact plane (eq 2), then either
//   incremented by v_t dt or, if the trial force exceeds mu F_n, reset so that the spring alone
//   sits at the cap; zero when a gap opens or in tension (eq 11); F_t capped at mu F_n (eq 12).
// The rotation of eq 2 is applied to the stored overlap vector directly: its first part (about
// the line common to the old and new planes) is done as a projection onto the new plane, equal
// to the memo's formula to first order in dt, followed by the twist about n and restoring the
// length, as the memo does with its (l*/l2) factor.
// `tangential_overlap_m` is the contact's history slot, read and written. With
// rotate_history false the stored overlap is summed as it is (DEMP-3D, report 9.5.1).
[[gnu::always_inline]] inline ContactForce hertz_mindlin_contact(
    const PairCoefficients& c, double friction, const ContactKinematics& k, double moisture_force_N,
    double dt_s, Vec3& tangential_overlap_m, bool rotate_history = true) {
  ContactForce out;
  if (k.overlap_m <= 0.0) {
    tangential_overlap_m = Vec3{};
    out.normal_N = -moisture_force_N;
    return out;
  }
  const Vec3& n = k.normal;
  const double sqrt_overlap = std::sqrt(k.overlap_m);
  const double quarter_overlap = std::sqrt(sqrt_overlap);           // d^0.25
  const double normal_speed = dot(k.relative_velocity_m_per_s, n);  // > 0 separating
  out.normal_N = c.normal_stiffness * k.overlap_m * sqrt_overlap -
                 c.normal_damping * quarter_overlap * normal_speed - moisture_force_N;

  const Vec3 tangential_velocity = k.relative_velocity_m_per_s - normal_speed * n;

  Vec3 overlap = tangential_overlap_m;
  const double stored_sq = norm_sq(overlap);
  if (rotate_history && stored_sq > 0.0) {
    overlap -= dot(overlap, n) * n;
    overlap -= cross(overlap, (k.normal_spin_rad_per_s * dt_s) * n);
    const double rotated_sq = norm_sq(overlap);
    if (rotated_sq > 0.0)
      overlap *= std::sqrt(stored_sq / rotated_sq);
  }

  const double spring = c.tangential_stiffness * sqrt_overlap;
  const double damper = c.tangential_damping * quarter_overlap;
  const double max_tangential = out.normal_N > 0.0 ? friction * out.normal_N : 0.0;

  const Vec3 trial = -spring * overlap - damper * tangential_velocity;
  const double trial_norm = norm(trial);
  if (trial_norm > max_tangential) {
    overlap = trial_norm > 0.0 ? (-max_tangential / (spring * trial_norm)) * trial : Vec3{};
  } else {
    overlap += dt_s * tangential_velocity;
  }
  tangential_overlap_m = overlap;

  Vec3 force = -spring * overlap - damper * tangential_velocity;
  const double force_sq = norm_sq(force);
  if (force_sq > max_tangential * max_tangential) {
    force *= max_tangential / std::sqrt(force_sq);
  }
  out.tangential_N = force;
  return out;
}

}  // namespace wetbase::sim
