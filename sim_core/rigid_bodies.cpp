#include "sim_core/rigid_bodies.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace wetbase::sim {

namespace {

// Distance data from a point to a closed solid in the meridian half-plane (rho >= 0, h).
struct MeridianPoint {
  double rho = 0.0;
  double h = 0.0;
};

// Shape of the cone-rod derived from its definition. h is measured from the tip (lowest point).
struct ConeRodProfile {
  double tip_radius;
  double tip_center_h;    // centre of the rounding sphere
  MeridianPoint tangent;  // where the sphere meets the cone flank
  MeridianPoint base;     // cone base rim, start of the rod
  double top_h;           // top of the rod
};

ConeRodProfile cone_rod_profile(const BodyDef& b) {
  const double half_angle = 0.5 * b.cone_apex_angle_deg * std::numbers::pi / 180.0;
  const double sin_a = std::sin(half_angle);
  const double cos_a = std::cos(half_angle);
  ConeRodProfile p;
  p.tip_radius = b.tip_radius_m;
  p.tip_center_h = b.tip_radius_m;
  // The sphere is tangent to the flank: the virtual apex lies r/sin(a) below its centre.
  const double apex_h = p.tip_center_h - b.tip_radius_m / sin_a;
  p.tangent = {b.tip_radius_m * cos_a, p.tip_center_h - b.tip_radius_m * sin_a};
  p.base = {b.rod_radius_m, apex_h + b.rod_radius_m / std::tan(half_angle)};
  p.top_h = p.base.h + b.rod_length_m;
  return p;
}

// Closest point on segment ab to q; returns squared distance.
double closest_on_segment(MeridianPoint a, MeridianPoint b, MeridianPoint q, MeridianPoint& out) {
  const double ex = b.rho - a.rho, ey = b.h - a.h;
  const double len_sq = ex * ex + ey * ey;
  double t = len_sq > 0.0 ? ((q.rho - a.rho) * ex + (q.h - a.h) * ey) / len_sq : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  out = {a.rho + t * ex, a.h + t * ey};
  const double dx = q.rho - out.rho, dy = q.h - out.h;
  return dx * dx + dy * dy;
}

// Signed distance data (meridian plane) of q to the rounded cone + rod; returns the closest
// surface point and whether it lies on the tip sphere.
struct ProfileHit {
  MeridianPoint point;
  double distance = 0.0;  // < 0 when q is inside the solid
  bool on_tip_sphere = false;
};

ProfileHit cone_rod_closest(const ConeRodProfile& p, MeridianPoint q) {
  // The solid is convex: a sphere-capped cone frustum under a cylinder of equal radius. Its
  // boundary in the half-plane is the arc, the flank, the rod side and the rod top.
  ProfileHit best;
  best.distance = kInfinite;
  const auto consider_segment = [&](MeridianPoint a, MeridianPoint b) {
    MeridianPoint c;
    const double d = std::sqrt(closest_on_segment(a, b, q, c));
    if (d < best.distance)
      best = {c, d, false};
  };
  consider_segment(p.tangent, p.base);
  consider_segment(p.base, {p.base.rho, p.top_h});
  consider_segment({p.base.rho, p.top_h}, {0.0, p.top_h});
  // Arc of the tip sphere below the tangent point.
  {
    const double dx = q.rho, dy = q.h - p.tip_center_h;
    const double from_center = std::sqrt(dx * dx + dy * dy);
    // Direction angle below the tangent point lies on the arc; above it the flank is closer.
    const bool below_tangent = dy * p.tangent.rho <= (p.tangent.h - p.tip_center_h) * dx;
    if (below_tangent && from_center > 0.0) {
      const double d = from_center - p.tip_radius;
      if (std::abs(d) < std::abs(best.distance) || d < best.distance) {
        best = {{p.tip_radius * dx / from_center, p.tip_center_h + p.tip_radius * dy / from_center},
                d,
                true};
      }
    }
  }
  // Inside test for the convex profile: below the rod top, inside the rod radius, and on the
  // inner side of the flank and of the tip sphere.
  const bool inside_rod = q.h >= p.base.h && q.h <= p.top_h && q.rho <= p.base.rho;
  const double flank_dx = p.base.rho - p.tangent.rho, flank_dy = p.base.h - p.tangent.h;
  const bool inside_cone = q.h >= p.tangent.h && q.h <= p.base.h &&
                           (q.rho - p.tangent.rho) * flank_dy - (q.h - p.tangent.h) * flank_dx <= 0;
  const double sx = q.rho, sy = q.h - p.tip_center_h;
  const bool inside_sphere = sx * sx + sy * sy <= p.tip_radius * p.tip_radius;
  if (inside_rod || inside_cone || inside_sphere)
    best.distance = -std::abs(best.distance);
  return best;
}

// A point in the body's cylindrical frame: distance rho from the axis and the radial unit
// vector (ex, ey). Empty when the point lies outside the bounding cylinder (z_lo..z_hi, reach),
// which is the cheap test that lets distant particles skip the body.
struct AxialFrame {
  double rho, ex, ey;
};

// Beyond the bounding cylinder's radius `reach` from the body's axis?
bool off_axis(const BodyDef& b, const Vec3& p, double reach) {
  const double dx = p.x - b.center_x_m, dy = p.y - b.center_y_m;
  return dx * dx + dy * dy > reach * reach;
}

std::optional<AxialFrame> axial_frame(const BodyDef& b, const Vec3& p, double z_lo, double z_hi,
                                      double reach) {
  if (p.z < z_lo || p.z > z_hi)
    return std::nullopt;
  if (off_axis(b, p, reach))
    return std::nullopt;
  const double dx = p.x - b.center_x_m, dy = p.y - b.center_y_m;
  const double rho_sq = dx * dx + dy * dy;
  const double rho = std::sqrt(rho_sq);
  if (rho == 0.0)
    return AxialFrame{0.0, 1.0, 0.0};
  return AxialFrame{rho, dx / rho, dy / rho};
}

SurfaceContact disc_contact(const BodyDef& b, double bottom_z, const Vec3& center, double radius_m,
                            double range_m) {
  const double top_z = bottom_z + b.thickness_m;
  const double margin = radius_m + range_m;
  SurfaceContact s;
  const auto frame =
      axial_frame(b, center, bottom_z - margin, top_z + margin, b.outer_radius_m + margin);
  if (!frame)
    return s;
  const auto [rho, ex, ey] = *frame;

  const double rho_c = std::clamp(rho, b.inner_radius_m, b.outer_radius_m);
  const double z_c = std::clamp(center.z, bottom_z, top_z);
  const double dr = rho_c - rho, dz = z_c - center.z;
  const double dist = std::sqrt(dr * dr + dz * dz);
  if (dist > 0.0) {
    s.normal = {ex * dr / dist, ey * dr / dist, dz / dist};
    s.overlap_m = radius_m - dist;
    return s;
  }
  // Centre inside the solid: push out through the nearest face.
  const double to_bottom = center.z - bottom_z, to_top = top_z - center.z;
  const double to_outer = b.outer_radius_m - rho;
  const double to_inner = b.inner_radius_m > 0.0 ? rho - b.inner_radius_m : kInfinite;
  const double depth = std::min({to_bottom, to_top, to_outer, to_inner});
  if (depth == to_bottom) {
    s.normal = {0.0, 0.0, 1.0};
  } else if (depth == to_top) {
    s.normal = {0.0, 0.0, -1.0};
  } else if (depth == to_outer) {
    s.normal = {-ex, -ey, 0.0};
  } else {
    s.normal = {ex, ey, 0.0};
  }
  s.overlap_m = radius_m + depth;
  return s;
}

SurfaceContact cone_rod_contact(const BodyDef& b, double tip_z, const Vec3& center, double radius_m,
                                double range_m) {
  SurfaceContact s;
  const double margin = radius_m + range_m;
  // Below the tip or off the rod's axis first, as axial_frame would find: the profile costs
  // three trigonometric calls, and most particles are one or the other.
  if (below_body(tip_z, center, radius_m, range_m) || off_axis(b, center, b.rod_radius_m + margin))
    return s;
  const ConeRodProfile p = cone_rod_profile(b);
  const auto frame =
      axial_frame(b, center, tip_z - margin, tip_z + p.top_h + margin, b.rod_radius_m + margin);
  if (!frame)
    return s;
  const auto [rho, ex, ey] = *frame;
  const double h = center.z - tip_z;

  const ProfileHit hit = cone_rod_closest(p, {rho, h});
  const double dr = hit.point.rho - rho, dh = hit.point.h - h;
  const double len = std::sqrt(dr * dr + dh * dh);
  if (len > 0.0) {
    // Outside: towards the surface point. Inside: the same segment points outwards, so flip.
    const double sign = hit.distance >= 0.0 ? 1.0 : -1.0;
    s.normal = {sign * ex * dr / len, sign * ey * dr / len, sign * dh / len};
  } else {
    s.normal = {-ex, -ey, 0.0};
  }
  s.overlap_m = radius_m - hit.distance;
  s.surface_radius_m = hit.on_tip_sphere ? p.tip_radius : kInfinite;
  return s;
}

}  // namespace

SurfaceContact body_contact(const BodyDef& body, double body_z_m, const Vec3& center,
                            double radius_m, double range_m) {
  switch (body.shape) {
    case BodyShape::kDisc:
      return disc_contact(body, body_z_m, center, radius_m, range_m);
    case BodyShape::kConeRod:
      return cone_rod_contact(body, body_z_m, center, radius_m, range_m);
  }
  return {};
}

double body_load_N(const BodyDef& body, double time_s) {
  const auto& pts = body.load;
  if (pts.empty() || time_s < pts.front().time_s || time_s > pts.back().time_s)
    return 0.0;
  const auto it = std::upper_bound(pts.begin(), pts.end(), time_s,
                                   [](double t, const LoadPoint& p) { return t < p.time_s; });
  if (it == pts.end())
    return pts.back().downward_force_N;
  const LoadPoint& b = *it;
  const LoadPoint& a = *(it - 1);
  const double span = b.time_s - a.time_s;
  const double w = span > 0.0 ? (time_s - a.time_s) / span : 1.0;
  return a.downward_force_N + w * (b.downward_force_N - a.downward_force_N);
}

}  // namespace wetbase::sim
