#include "calib/grading.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace wetbase::calib {

const double kClass5Min_pct[7] = {100, 90, 50, 35, 20, 10, 3};
const double kClass5Max_pct[7] = {100, 100, 90, 80, 65, 35, 10};

namespace {

std::string sieve_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "passing_%g_mm_pct", kSieves_mm[k]);
  return name;
}

}  // namespace

GradingNumbers grading_numbers(const SieveAnalysis& s) {
  const bool fines_unknown =
      std::isnan(s.passing_pct[4]) && std::isnan(s.passing_pct[5]) && std::isnan(s.passing_pct[6]);
  const int sieves = fines_unknown ? 4 : 7;
  for (int k = 0; k < sieves; ++k) {
    const double p = s.passing_pct[k];
    if (!std::isfinite(p) || p < 0.0 || p > 100.0) {
      char what[96];
      std::snprintf(what, sizeof what, "%s: must be in [0, 100] %% (got %g)", sieve_name(k).c_str(),
                    p);
      throw std::invalid_argument(what);
    }
    if (k > 0 && p > s.passing_pct[k - 1]) {
      char what[128];
      std::snprintf(what, sizeof what,
                    "%s: %g %% passes a finer sieve than the %g %% through %g mm (must not "
                    "increase)",
                    sieve_name(k).c_str(), p, s.passing_pct[k - 1], kSieves_mm[k - 1]);
      throw std::invalid_argument(what);
    }
  }
  // Sums of percentages, then / 100 (eq 1 as written).
  const double* p = s.passing_pct;
  GradingNumbers g;
  g.coarse = (p[0] + p[1] + p[2] + p[3]) / 100.0;
  g.fine = fines_unknown ? std::nan("") : (p[4] + p[5] + p[6]) / 100.0;
  g.grading_number = g.coarse + g.fine;
  return g;
}

std::vector<std::string> outside_class5(const SieveAnalysis& s) {
  std::vector<std::string> out;
  for (int k = 0; k < 7; ++k) {
    const double p = s.passing_pct[k];
    if (p < kClass5Min_pct[k] || p > kClass5Max_pct[k]) {
      char line[96];
      std::snprintf(line, sizeof line, "%g mm: %g %% (band %g-%g)", kSieves_mm[k], p,
                    kClass5Min_pct[k], kClass5Max_pct[k]);
      out.push_back(line);
    }
  }
  return out;
}

}  // namespace wetbase::calib
