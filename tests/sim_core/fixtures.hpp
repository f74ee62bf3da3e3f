#pragma once

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "sim_core/scene.hpp"
#include "sim_core/world.hpp"

namespace wetbase::test {

using namespace wetbase::sim;

// A path under the system's temporary directory for a test's files, unique to this test process
// (two test runs on one machine, say CI beside a developer's, must not share it) and removed,
// with what it holds, when the process exits.
inline std::string scratch_path(const std::string& name) {
  struct Cleanup {
    std::vector<std::filesystem::path> paths;
    ~Cleanup() {
      for (const auto& path : paths) {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
      }
    }
  };
  static Cleanup cleanup;
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("wetbase-test-" + name + "-" + std::to_string(::getpid()));
  cleanup.paths.push_back(path);
  return path.string();
}

// A scene with no container, no gravity and the given particles: for collision tests.
inline SceneDef free_space_scene() {
  SceneDef s;
  s.container.has_floor = false;
  s.container.has_cylinder = false;
  s.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  return s;
}

inline ParticleDef sphere(Vec3 position, double radius, Vec3 velocity = {}) {
  ParticleDef p;
  p.position_m = position;
  p.radius_m = radius;
  p.velocity_m_per_s = velocity;
  return p;
}

// Equality bit for bit (the sign of zero included), of a value or of a whole vector: the
// engine's paths and thread counts promise the same bits, not merely close values.
template <class T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>, "compared as bytes");
  return std::memcmp(&a, &b, sizeof a) == 0;
}
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  static_assert(std::is_trivially_copyable_v<T>, "compared as bytes");
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline bool near_rel(double got, double want, double rel) {
  return std::abs(got - want) <= rel * std::abs(want);
}

}  // namespace wetbase::test
