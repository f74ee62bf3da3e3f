#pragma once

#include <cmath>

#include "sim_core/virtual_tests/measure.hpp"
#include "sim_core/world.hpp"

namespace wetbase::sim {

// The report's settling criterion (sections 4.2-4.3): a bed is settled when its mean height
// changes by less than 1 mm/s and its mean speed by less than 1 mm/s^2. The means are averaged
// over a window (sub-sampled kSubsamples times in it) and successive windows are compared, so
// that ringing faster than the window (a lid on a cohesive bed rings at about 150 Hz) averages
// out instead of keeping the rates above the tolerance forever. With a watched body (plate,
// cone), its window-averaged height must also change by less than the height rate. A phase
// calls sample() every step; it ends when settled() or at its cap.
struct SettleCriterion {
  double window_s = 0.01;
  double height_rate_tol_m_per_s = 1e-3;
  double speed_rate_tol_m_per_s2 = 1e-3;
};

class SettleMonitor {
 public:
  static constexpr int kSubsamples = 10;

  // Everything the monitor remembers, so that a checkpointed phase resumes exactly.
  struct Memory {
    bool settled = false;
    bool started = false;       // the first window has begun
    bool has_previous = false;  // a complete window has been averaged
    double window_start = 0.0, next_subsample = 0.0;
    int count = 0;
    double sum_height = 0.0, sum_speed = 0.0, sum_body_z = 0.0;
    double previous_height = 0.0, previous_speed = 0.0, previous_body_z = 0.0;
    double height_rate = 0.0, speed_rate = 0.0, body_rate = 0.0, mean_speed = 0.0;
  };

  explicit SettleMonitor(SettleCriterion c = {}, int watched_body = -1)
      : c_(c), watched_body_(watched_body) {}

  // Returns true once settled (stays true). Calling it twice at the same time changes nothing.
  bool sample(const World& w) {
    if (m_.settled)
      return true;
    const double t = w.time_s();
    if (!m_.started) {
      m_.started = true;
      m_.window_start = m_.next_subsample = t;
    }
    if (t < m_.next_subsample)
      return false;
    m_.next_subsample += c_.window_s / kSubsamples;
    const BedMeans bed = bed_means(w);
    m_.sum_height += bed.height_m;
    m_.sum_speed += bed.speed_m_per_s;
    m_.mean_speed = bed.speed_m_per_s;
    if (watched_body_ >= 0)
      m_.sum_body_z += w.state().bodies[static_cast<std::size_t>(watched_body_)].z_m;
    ++m_.count;
    if (m_.count < kSubsamples)
      return false;
    // A window is complete: compare its averages with the previous window's.
    const double inv = 1.0 / m_.count;
    const double avg_height = m_.sum_height * inv, avg_speed = m_.sum_speed * inv;
    const double avg_body_z = m_.sum_body_z * inv;
    const double span = t - m_.window_start;
    if (m_.has_previous) {
      m_.height_rate = std::abs(avg_height - m_.previous_height) / span;
      m_.speed_rate = std::abs(avg_speed - m_.previous_speed) / span;
      m_.body_rate = std::abs(avg_body_z - m_.previous_body_z) / span;
      m_.settled = m_.height_rate < c_.height_rate_tol_m_per_s &&
                   m_.speed_rate < c_.speed_rate_tol_m_per_s2 &&
                   m_.body_rate < c_.height_rate_tol_m_per_s;
    }
    m_.has_previous = true;
    m_.previous_height = avg_height;
    m_.previous_speed = avg_speed;
    m_.previous_body_z = avg_body_z;
    m_.sum_height = m_.sum_speed = m_.sum_body_z = 0.0;
    m_.count = 0;
    m_.window_start = t;
    return m_.settled;
  }
  bool settled() const { return m_.settled; }
  double height_rate_m_per_s() const { return m_.height_rate; }
  double speed_rate_m_per_s2() const { return m_.speed_rate; }
  double body_rate_m_per_s() const { return m_.body_rate; }
  double mean_speed_m_per_s() const { return m_.mean_speed; }

  const Memory& memory() const { return m_; }
  void restore(const Memory& m) { m_ = m; }

 private:
  SettleCriterion c_;
  int watched_body_ = -1;
  Memory m_;
};

}  // namespace wetbase::sim
