#include "sim_core/load_balance.hpp"

#include <algorithm>

namespace wetbase::sim {

std::optional<std::vector<double>> rebalance_corrections(
    std::vector<std::vector<double>>& seconds_per_cost, const std::vector<double>& modeled_cost,
    double threshold, std::size_t min_samples) {
  const std::size_t blocks = modeled_cost.size();
  if (blocks < 2 || seconds_per_cost.size() != blocks)
    return std::nullopt;
  std::vector<double> rate(blocks, 0.0);
  double predicted_total = 0.0, predicted_max = 0.0, modeled_total = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    std::vector<double>& samples = seconds_per_cost[b];
    if (samples.empty() || samples.size() < min_samples)
      return std::nullopt;
    const auto middle = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2);
    std::nth_element(samples.begin(), middle, samples.end());
    rate[b] = *middle;
    const double predicted = rate[b] * modeled_cost[b];
    predicted_total += predicted;
    predicted_max = std::max(predicted_max, predicted);
    modeled_total += modeled_cost[b];
  }
  const double predicted_mean = predicted_total / static_cast<double>(blocks);
  if (!(predicted_max > threshold * predicted_mean) || !(modeled_total > 0.0))
    return std::nullopt;
  const double mean_rate = predicted_total / modeled_total;
  for (double& r : rate)
    r /= mean_rate;
  return rate;
}

}  // namespace wetbase::sim
