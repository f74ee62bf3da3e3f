#pragma once

#include <cmath>

namespace wetbase::sim {

// Plain 3-vector of doubles (24 bytes). Kept trivial so that arrays of it are flat memory and
// the compiler can keep components in registers in the contact kernel.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
};

// A Vec3 padded to 32 bytes and aligned on them, its fourth double unused (zero): the
// particles' force and torque sums, so that the pair pass adds a pair's result to a sum with
// one 32-byte load and store instead of a 16-byte and an 8-byte one
// (docs/decisions.md#padded-sums). Not derived from Vec3, so that no PaddedVec3* turns silently
// into a Vec3* that strides 24 bytes.
struct alignas(32) PaddedVec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double unused = 0.0;

  constexpr PaddedVec3() = default;
  // Implicit both ways: a sum is set from a Vec3 (gravity's) and read as one.
  constexpr PaddedVec3(const Vec3& v) : x(v.x), y(v.y), z(v.z) {}
  constexpr operator Vec3() const { return {x, y, z}; }
  constexpr PaddedVec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr PaddedVec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
};
static_assert(sizeof(PaddedVec3) == 4 * sizeof(double), "one 32-byte register per sum");

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3 operator-(const Vec3& a) {
  return {-a.x, -a.y, -a.z};
}
constexpr Vec3 operator*(double s, const Vec3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
constexpr Vec3 operator*(const Vec3& a, double s) {
  return {s * a.x, s * a.y, s * a.z};
}
constexpr double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm_sq(const Vec3& a) {
  return dot(a, a);
}
inline double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
inline bool is_finite(const Vec3& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

}  // namespace wetbase::sim
