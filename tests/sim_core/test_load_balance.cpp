// The thread balancer's judgement over one timing window (rebalance_corrections).
#include <catch2/catch.hpp>

#include <numeric>

#include "sim_core/load_balance.hpp"

using wetbase::sim::kRebalanceMinSamples;
using wetbase::sim::kRebalanceThreshold;
using wetbase::sim::kRebalanceWindowSteps;
using wetbase::sim::rebalance_corrections;

namespace {
// The balancer's own window and threshold, as World uses them.
constexpr std::size_t kWindow = kRebalanceWindowSteps;
constexpr double kThreshold = kRebalanceThreshold;

// A window of steady steps of `step_s` per unit of modeled cost, alternating +-1.5 % (the
// spread of a dense-bed step on this VM from one step to the next).
std::vector<double> steady(double step_s) {
  std::vector<double> samples(kWindow);
  for (std::size_t k = 0; k < kWindow; ++k)
    samples[k] = step_s * (k % 2 ? 1.015 : 0.985);
  return samples;
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
}  // namespace

TEST_CASE("a few preempted steps do not move the threads' split", "[engine][balance]") {
  // Both blocks take 330 us a step, but block 0 lost its core for 3.4 ms in 6 steps of the
  // window (as the VM does a few times a second). By the window's mean block 0 would be 2.7 %
  // over the two blocks' mean, beyond the threshold; by the median it is not.
  std::vector<std::vector<double>> samples{steady(330e-6), steady(330e-6)};
  for (std::size_t k : {100, 250, 400, 550, 700, 850})
    samples[0][k] = 3.4e-3;
  const double by_mean = mean(samples[0]) / (0.5 * (mean(samples[0]) + mean(samples[1])));
  REQUIRE(by_mean > kThreshold);  // what the window's sums said
  CHECK_FALSE(
      rebalance_corrections(samples, {1.0, 1.0}, kThreshold, kRebalanceMinSamples).has_value());
}

TEST_CASE("a lasting imbalance scales each block's cost rate by its measured rate",
          "[engine][balance]") {
  // Block 0 takes 345 us a step and block 1 325 us at equal modeled cost: the corrections are
  // each block's median rate over their mean, 345/335 and 325/335 (the medians of the
  // alternating samples are their upper values, the same factor for both, which cancels).
  std::vector<std::vector<double>> samples{steady(345e-6), steady(325e-6)};
  const auto correction =
      rebalance_corrections(samples, {1.0, 1.0}, kThreshold, kRebalanceMinSamples);
  REQUIRE(correction.has_value());
  REQUIRE(correction->size() == 2);
  CHECK((*correction)[0] == Approx(345.0 / 335.0).epsilon(1e-12));
  CHECK((*correction)[1] == Approx(325.0 / 335.0).epsilon(1e-12));
}

TEST_CASE("the balancer weighs each block's rate by its modeled cost", "[engine][balance]") {
  // Block 0 holds twice the modeled work at half the rate per unit: its predicted step, 340 us,
  // is 1.5 % over the mean of 340 and 330 us, within the threshold, so the split stays. Were
  // the rates compared unweighted (170 against 330 us per unit) it would move.
  std::vector<std::vector<double>> samples{steady(170e-6), steady(330e-6)};
  CHECK_FALSE(
      rebalance_corrections(samples, {2.0, 1.0}, kThreshold, kRebalanceMinSamples).has_value());
  // At 360 us predicted (2 x 180) it is 4.3 % over the mean of 360 and 330: re-split, with the
  // cost-weighted mean rate (360 + 330) / 3 per unit.
  samples = {steady(180e-6), steady(330e-6)};
  const auto correction =
      rebalance_corrections(samples, {2.0, 1.0}, kThreshold, kRebalanceMinSamples);
  REQUIRE(correction.has_value());
  CHECK((*correction)[0] == Approx(180.0 / 230.0).epsilon(1e-12));
  CHECK((*correction)[1] == Approx(330.0 / 230.0).epsilon(1e-12));
}

TEST_CASE("a window with too few timed steps leaves the split alone", "[engine][balance]") {
  std::vector<std::vector<double>> samples{steady(345e-6), steady(325e-6)};
  samples[1].resize(kRebalanceMinSamples - 1);  // block 1 was timed in fewer than half the steps
  CHECK_FALSE(
      rebalance_corrections(samples, {1.0, 1.0}, kThreshold, kRebalanceMinSamples).has_value());
  samples = {steady(345e-6)};  // one block: nothing to balance
  CHECK_FALSE(rebalance_corrections(samples, {1.0}, kThreshold, kRebalanceMinSamples).has_value());
}
