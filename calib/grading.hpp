#pragma once

#include <string>
#include <vector>

namespace wetbase::calib {

// Grading number from a sieve analysis (report eq 1; coarse part eq B.1). Percent passing by
// mass at the seven sieves, largest first.
inline constexpr double kSieves_mm[7] = {25.0, 19.0, 9.5, 4.75, 2.0, 0.425, 0.075};

struct SieveAnalysis {
  double passing_pct[7] = {};
};

struct GradingNumbers {
  double grading_number = 0.0;  // eq 1: all seven sieves / 100
  double coarse = 0.0;          // eq B.1: 25, 19, 9.5, 4.75 mm
  double fine = 0.0;            // 2.0, 0.425, 0.075 mm
};

// Throws std::invalid_argument naming the sieve and the rule (finite, 0-100 %, not increasing
// towards the finer sieves). The three fine sieves (2.0, 0.425, 0.075 mm) may all be NaN: the
// fines were not analysed (a DEM mixture whose fines are implicit); then fine and
// grading_number are NaN and coarse is still given. A material with nothing below 4.75 mm
// gives 0 at those sieves, and a fine number of 0.
GradingNumbers grading_numbers(const SieveAnalysis& s);

// MnDOT Class 5 band (report Table 1): the sieves outside it, as "4.75 mm: 82 % (band 35-80)";
// empty when the gradation is inside.
std::vector<std::string> outside_class5(const SieveAnalysis& s);
extern const double kClass5Min_pct[7];
extern const double kClass5Max_pct[7];

}  // namespace wetbase::calib
