#include "sim_core/thread_team.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace wetbase::sim {

namespace {

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Waits until `counter` no longer holds `seen` and returns what it holds: spinning, then
// spinning and yielding, then asleep in the kernel (std::atomic::wait). Acquire: what the
// writer did before its store is visible after.
std::uint32_t wait_for_change(const std::atomic<std::uint32_t>& counter, std::uint32_t seen) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const auto pure = std::chrono::duration<double>(ThreadTeam::kPureSpinSeconds);
  const auto spin = std::chrono::duration<double>(ThreadTeam::kSpinSeconds);
  for (std::uint32_t round = 1;; ++round) {
    const std::uint32_t now = counter.load(std::memory_order_acquire);
    if (now != seen)
      return now;
    relax();
    if (round % 64 != 0)
      continue;
    const auto waited = Clock::now() - start;
    if (waited > spin)
      break;
    if (waited > pure)
      std::this_thread::yield();
  }
  for (;;) {
    counter.wait(seen, std::memory_order_acquire);
    const std::uint32_t now = counter.load(std::memory_order_acquire);
    if (now != seen)
      return now;
  }
}

}  // namespace

ThreadTeam::ThreadTeam(std::size_t members) : errors_(members < 1 ? 1 : members) {
  const std::size_t workers = errors_.size() - 1;
  workers_.reserve(workers);
  try {
    for (std::size_t member = 1; member <= workers; ++member)
      workers_.emplace_back([this, member] { work(member); });
  } catch (...) {
    stop_workers();  // those already started, before the exception leaves the constructor
    throw;
  }
}

ThreadTeam::~ThreadTeam() {
  stop_workers();
}

void ThreadTeam::stop_workers() {
  stopping_ = true;
  generation_.value.fetch_add(1, std::memory_order_release);
  generation_.value.notify_all();
  for (std::thread& t : workers_)
    t.join();
}

void ThreadTeam::work(std::size_t member) {
  std::uint32_t seen = 0;
  for (;;) {
    seen = wait_for_change(generation_.value, seen);
    if (stopping_)
      return;
    try {
      task_(context_, member);
    } catch (...) {
      errors_[member] = std::current_exception();
    }
    // Release: the task's writes happen before the master's return from run.
    finished_.value.fetch_add(1, std::memory_order_release);
    finished_.value.notify_one();
  }
}

void ThreadTeam::run_erased(Erased task, void* context) {
  if (workers_.empty()) {
    task(context, 0);
    return;
  }
  // Every worker counted itself done with the last pass before that run returned, so nothing
  // else touches these now; the generation's release publishes them with the pass.
  task_ = task;
  context_ = context;
  finished_.value.store(0, std::memory_order_relaxed);
  generation_.value.fetch_add(1, std::memory_order_release);
  generation_.value.notify_all();
  try {
    task(context, 0);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  const auto workers = static_cast<std::uint32_t>(workers_.size());
  for (std::uint32_t done = finished_.value.load(std::memory_order_acquire); done != workers;)
    done = wait_for_change(finished_.value, done);
  for (std::exception_ptr& e : errors_) {
    if (e) {
      std::exception_ptr first = e;
      for (std::exception_ptr& clear : errors_)
        clear = nullptr;
      std::rethrow_exception(first);
    }
  }
}

}  // namespace wetbase::sim
