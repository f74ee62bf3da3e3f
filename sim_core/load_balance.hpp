#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace wetbase::sim {

// The thread balancer's judgement over one timing window (World::rebalance_blocks).
// seconds_per_cost[b] holds, for each timed step, block b's busy seconds divided by its modeled
// cost at the split that step ran with; modeled_cost[b] is its modeled cost at the current
// split. Each block's rate is the median of its steps' (reordered in place), so that a few
// preempted steps do not count. Returns each block's rate over the blocks' mean rate (weighted
// by modeled cost), by which its particles' cost rates are to be scaled, when the slowest
// block's predicted step exceeds `threshold` times the mean; nothing when the split should
// stay, or when a block has fewer than `min_samples` timed steps.
std::optional<std::vector<double>> rebalance_corrections(
    std::vector<std::vector<double>>& seconds_per_cost, const std::vector<double>& modeled_cost,
    double threshold, std::size_t min_samples);

}  // namespace wetbase::sim
