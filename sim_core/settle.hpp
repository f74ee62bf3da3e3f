#pragma once

#include <cmath>

#include "sim_core/world.hpp"

namespace wetbase::sim {

// The report's settling criterion (sections 4.2-4.3): a bed is settled when its mean height
// changes by less than 1 mm/s and its mean speed by less than 1 mm/s^2, both measured over a
// sampling window. A phase calls sample() every step; it ends when settled() or at its cap.
struct SettleCriterion {
  double window_s = 0.01;
  double height_rate_tol_m_per_s = 1e-3;
  double speed_rate_tol_m_per_s2 = 1e-3;
};

class SettleMonitor {
 public:
  explicit SettleMonitor(SettleCriterion c = {}) : c_(c) {}

  // Returns true once settled (stays true).
  bool sample(const World& w) {
    if (settled_)
      return true;
    if (has_previous_ && w.time_s() - previous_time_ < c_.window_s)
      return false;
    double height = 0.0, speed = 0.0;
    const auto& s = w.state();
    const std::size_t n = w.particle_count();
    for (std::size_t i = 0; i < n; ++i) {
      height += s.position_m[i].z;
      speed += norm(s.velocity_m_per_s[i]);
    }
    height /= static_cast<double>(n);
    speed /= static_cast<double>(n);
    if (has_previous_) {
      const double dt = w.time_s() - previous_time_;
      height_rate_ = std::abs(height - previous_height_) / dt;
      speed_rate_ = std::abs(speed - previous_speed_) / dt;
      settled_ =
          height_rate_ < c_.height_rate_tol_m_per_s && speed_rate_ < c_.speed_rate_tol_m_per_s2;
    }
    has_previous_ = true;
    previous_time_ = w.time_s();
    previous_height_ = height;
    previous_speed_ = speed;
    mean_speed_ = speed;
    return settled_;
  }
  bool settled() const { return settled_; }
  double height_rate_m_per_s() const { return height_rate_; }
  double speed_rate_m_per_s2() const { return speed_rate_; }
  double mean_speed_m_per_s() const { return mean_speed_; }

 private:
  SettleCriterion c_;
  bool settled_ = false;
  bool has_previous_ = false;
  double previous_time_ = 0.0, previous_height_ = 0.0, previous_speed_ = 0.0;
  double height_rate_ = 0.0, speed_rate_ = 0.0, mean_speed_ = 0.0;
};

}  // namespace wetbase::sim
