// The error-against-cost front of `wetbase study accuracy` (docs/accuracy.md).
#include <catch2/catch.hpp>
#include <cmath>

#include "sim_core/virtual_tests/accuracy_study.hpp"

using wetbase::sim::pareto_front;

TEST_CASE("Pareto front keeps the settings no other beats in both cost and error",
          "[virtual-tests][study]") {
  // (wall s, |error|): the reference (slow, exact), a cheap coarse one, one dominated by the
  // cheap one, one between, a failed run (NaN) and an exact tie of the cheap one.
  const std::vector<double> cost{130, 20, 25, 60, 10, 20};
  const std::vector<double> error{0.0, 0.10, 0.12, 0.05, NAN, 0.10};
  const std::vector<bool> front = pareto_front(cost, error);
  CHECK(front == std::vector<bool>{true, true, false, true, false, true});
}

TEST_CASE("Pareto front of one point and of points on a line", "[virtual-tests][study]") {
  CHECK(pareto_front({5.0}, {0.3}) == std::vector<bool>{true});
  // More time, less error, each step: all on the front; reversed error order: only the cheapest.
  CHECK(pareto_front({1, 2, 3}, {0.3, 0.2, 0.1}) == std::vector<bool>{true, true, true});
  CHECK(pareto_front({1, 2, 3}, {0.1, 0.2, 0.3}) == std::vector<bool>{true, false, false});
}
