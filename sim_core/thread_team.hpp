#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

namespace wetbase::sim {

// The engine's threads: a fixed team whose members each run one task per pass, the calling
// thread as member 0. A two-thread step is two passes of 20-280 us with a few us of serial code
// between them; a libgomp region's start and end cost more than the work of such a short pass,
// a spinning team of this design less (docs/decisions.md#thread-team). So a member that waits spins
// first (kSpinSeconds, yielding its core after kPureSpinSeconds in case the partner it waits for
// shares it: more threads than cores, as when tests run side by side), and only then sleeps.
class ThreadTeam {
 public:
  // A team of `members` threads in all (at least 1): members - 1 are started here.
  explicit ThreadTeam(std::size_t members);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  std::size_t size() const { return workers_.size() + 1; }

  // Calls task(member) once for each member in [0, size()), all at once, and returns when every
  // call has returned; then rethrows the exception of the lowest member that threw, if any.
  // Not reentrant: a task must not run the team it runs on.
  template <class Task>
  void run(Task&& task) {
    using T = std::remove_reference_t<Task>;
    run_erased([](void* context, std::size_t member) { (*static_cast<T*>(context))(member); },
               const_cast<void*>(static_cast<const void*>(std::addressof(task))));
  }

  // How long a waiting member spins before it sleeps, and before it starts yielding its core.
  static constexpr double kSpinSeconds = 2e-3;
  static constexpr double kPureSpinSeconds = 50e-6;

 private:
  using Erased = void (*)(void*, std::size_t);
  void run_erased(Erased task, void* context);
  void work(std::size_t member);
  // Wakes every worker to return and joins it.
  void stop_workers();

  // Each counter on a line of its own: the master writes `generation`, the workers `finished`.
  struct alignas(64) Counter {
    std::atomic<std::uint32_t> value{0};
  };
  Counter generation_;  // one more per pass; published with the pass's task
  Counter finished_;    // workers done with the current pass
  Erased task_ = nullptr;
  void* context_ = nullptr;
  bool stopping_ = false;
  std::vector<std::exception_ptr> errors_;
  std::vector<std::thread> workers_;
};

}  // namespace wetbase::sim
