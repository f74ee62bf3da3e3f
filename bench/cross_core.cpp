// What it costs this machine to pass data between its two CPUs, the cost a two-thread step
// pays at its barriers and for its ghosts (docs/decisions.md#ghost-packing).
//
//   build/bench/wetbase_cross_core [KIB]
//
// Prints the round trip of one cache line between CPU 0 and CPU 1 (a flag each side waits for
// in turn), and the time for one CPU to write a buffer of KIB kibibytes (default 128, about
// the ghosts a block packs per step on the dense bed) and the other to read all of it, against
// the same write and read on one CPU. The difference is what crossing between the cores adds.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

bool pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// Waits until `flag` holds `value`.
void wait_for(const std::atomic<long>& flag, long value) {
  while (flag.load(std::memory_order_acquire) != value) {
  }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const long kib = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 128;
  if (kib <= 0 || kib > 1024 * 1024) {
    std::fprintf(stderr, "KIB must be 1 to 1048576 (got %s)\n", argv[1]);
    return 2;
  }
  if (std::thread::hardware_concurrency() < 2 || !pin_to_cpu(0)) {
    std::fprintf(stderr, "needs CPUs 0 and 1\n");
    return 2;
  }
  alignas(64) std::atomic<long> flag{0};
  std::vector<double> buffer(static_cast<std::size_t>(kib) * 1024 / sizeof(double), 1.0);

  // 1. The round trip: CPU 0 sets an odd value, CPU 1 answers with the next even one.
  constexpr long kRoundTrips = 20000;
  std::thread answer([&] {
    pin_to_cpu(1);
    for (long k = 0; k < kRoundTrips; ++k) {
      wait_for(flag, 2 * k + 1);
      flag.store(2 * k + 2, std::memory_order_release);
    }
  });
  auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < kRoundTrips; ++k) {
    flag.store(2 * k + 1, std::memory_order_release);
    wait_for(flag, 2 * k + 2);
  }
  const double round_trip_ns = 1e9 * seconds_since(start) / kRoundTrips;
  answer.join();

  // 2. The handoff: CPU 0 writes the buffer, CPU 1 reads it, in turn.
  constexpr long kHandoffs = 2000;
  flag.store(0);
  double read_sum = 0.0;
  std::thread reader([&] {
    pin_to_cpu(1);
    double sum = 0.0;
    for (long k = 0; k < kHandoffs; ++k) {
      wait_for(flag, 2 * k + 1);
      for (double d : buffer)
        sum += d;
      flag.store(2 * k + 2, std::memory_order_release);
    }
    read_sum += sum;
  });
  start = std::chrono::steady_clock::now();
  for (long k = 0; k < kHandoffs; ++k) {
    for (double& d : buffer)
      d += 1.0;
    flag.store(2 * k + 1, std::memory_order_release);
    wait_for(flag, 2 * k + 2);
  }
  const double across_us = 1e6 * seconds_since(start) / kHandoffs;
  reader.join();

  // 3. The same write and read on CPU 0 alone.
  start = std::chrono::steady_clock::now();
  double local_sum = 0.0;
  for (long k = 0; k < kHandoffs; ++k) {
    for (double& d : buffer)
      d += 1.0;
    for (double d : buffer)
      local_sum += d;
  }
  const double local_us = 1e6 * seconds_since(start) / kHandoffs;

  // The sums keep the reads from being optimised away; both are positive.
  std::printf(
      "{\"round_trip_ns\": %.0f, \"handoff_kib\": %ld, \"handoff_across_us\": %.1f, "
      "\"handoff_one_cpu_us\": %.1f, \"checksum_positive\": %s}\n",
      round_trip_ns, kib, across_us, local_us,
      read_sum > 0.0 && local_sum > 0.0 ? "true" : "false");
  return 0;
}
