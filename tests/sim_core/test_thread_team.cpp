// The engine's thread team: every member runs each pass exactly once, the master sees all of
// their writes when run returns, a worker's exception reaches the caller, and members that have
// fallen asleep (a pause longer than the spin) wake for the next pass.
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sim_core/thread_team.hpp"

using wetbase::sim::ThreadTeam;

TEST_CASE("a thread team runs every member once per pass and publishes its writes",
          "[engine][thread-team]") {
  for (std::size_t members : {1u, 2u, 3u, 8u}) {
    INFO(members << " member(s)");
    ThreadTeam team(members);
    REQUIRE(team.size() == members);
    // Plain (non-atomic) slots: run's return must order each member's writes before the
    // master's reads; a missed wake or a pass run twice shows as a wrong count.
    std::vector<long> runs(members, 0);
    std::vector<std::thread::id> ran_on(members);
    constexpr int kPasses = 20000;
    for (int pass = 0; pass < kPasses; ++pass) {
      team.run([&](std::size_t m) {
        runs[m] += 1;
        ran_on[m] = std::this_thread::get_id();
      });
      // Each pass reads what the last one wrote: the next pass's tasks see the master's writes.
      if (pass % 5000 == 0) {
        for (std::size_t m = 0; m < members; ++m)
          REQUIRE(runs[m] == pass + 1);
      }
    }
    for (std::size_t m = 0; m < members; ++m)
      CHECK(runs[m] == kPasses);
    CHECK(ran_on[0] == std::this_thread::get_id());  // member 0 is the caller
    for (std::size_t m = 1; m < members; ++m)
      CHECK(ran_on[m] != ran_on[0]);
  }
}

TEST_CASE("a thread team's members wake after sleeping past their spin", "[engine][thread-team]") {
  ThreadTeam team(2);
  std::vector<int> seen(2, 0);
  for (int pass = 1; pass <= 3; ++pass) {
    // Longer than the spin (kSpinSeconds), so the worker is asleep in the kernel.
    std::this_thread::sleep_for(std::chrono::duration<double>(3 * ThreadTeam::kSpinSeconds));
    team.run([&](std::size_t m) { seen[m] = pass; });
    CHECK(seen[0] == pass);
    CHECK(seen[1] == pass);
  }
  // The master too: member 1 works longer than the spin while member 0 waits for it.
  team.run([&](std::size_t m) {
    if (m == 1)
      std::this_thread::sleep_for(std::chrono::duration<double>(3 * ThreadTeam::kSpinSeconds));
    seen[m] = 10;
  });
  CHECK(seen[0] == 10);
  CHECK(seen[1] == 10);
}

TEST_CASE("a thread team rethrows the lowest throwing member's exception after all returned",
          "[engine][thread-team]") {
  ThreadTeam team(3);
  std::atomic<int> returned{0};
  const auto task = [&](std::size_t m) {
    returned.fetch_add(1);
    if (m >= 1)
      throw std::runtime_error("member " + std::to_string(m));
  };
  try {
    team.run(task);
    FAIL("no exception reached the caller");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "member 1");
  }
  CHECK(returned.load() == 3);
  // The team stays usable, with no stale exception.
  std::vector<int> ok(3, 0);
  team.run([&](std::size_t m) { ok[m] = 1; });
  CHECK(ok == std::vector<int>{1, 1, 1});
}
