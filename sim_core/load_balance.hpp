#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace wetbase::sim {

// A window long enough that a block's time per unit of work is well above the clock's and the
// scheduler's noise (about 1 s of work on the report bed), and a threshold that leaves the
// split alone for noise (1.01 re-split for it) but not for a lasting imbalance of a few per
// cent, which a looser one (1.05) left in place. Each block's rate is the median of its steps',
// not the window's sum: the VM preempts a thread for milliseconds a few times a second, and one
// such step in one block moved the sum, and with it the split (docs/decisions.md#load-balance).
constexpr std::uint64_t kRebalanceWindowSteps = 1000;
constexpr double kRebalanceThreshold = 1.02;
// A block timed in fewer of the window's steps than this is not judged.
constexpr std::size_t kRebalanceMinSamples = kRebalanceWindowSteps / 2;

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
