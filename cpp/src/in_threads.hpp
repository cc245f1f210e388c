// Work on independent items in threads of the machine, the caller's among them (the exact solid's
// classification and pair tests, solid.cpp).
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>
#ifdef __linux__
#include <sched.h>
#endif

#include "pip/progress.hpp"

namespace pip::detail {

/// The cores this process may run on (its CPU affinity on Linux: a container or `taskset` may allow fewer than
/// the machine has), at least 1.
inline unsigned usable_cores() {
#ifdef __linux__
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

/// How many threads to work on `items` items: PIPCORE_THREADS if set to a positive number (1: the caller's
/// alone), else the usable cores up to 8; and no more than one for each `per_thread` items (a thread costs
/// ~50 µs to start).
inline unsigned worker_threads(std::size_t items, std::size_t per_thread) {
  unsigned threads = std::min(8u, usable_cores());
  if (const char* env = std::getenv("PIPCORE_THREADS"); env != nullptr && std::atoi(env) > 0)
    threads = static_cast<unsigned>(std::atoi(env));
  return static_cast<unsigned>(std::clamp<std::size_t>(items / std::max<std::size_t>(per_thread, 1), 1, threads));
}

/// Calls body(k, state) for every k < n, on `threads` threads taking `chunk` items at a time, each thread with
/// its own state = make(). Only the caller's thread counts the items done to progress_tick (after each of its
/// chunks, all threads' items: a Python callback may run there, and cancelling is read there). The first
/// exception of any thread (Cancelled, GeometryError) is thrown once all have stopped; the others stop at their
/// next chunk. Where a thread cannot be started, the rest do its share.
template <class Make, class Body>
void in_threads(std::size_t n, std::size_t chunk, unsigned threads, const Make& make, const Body& body) {
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_lock;
  auto failed = [&](std::exception_ptr e) {
    const std::lock_guard<std::mutex> hold(error_lock);
    if (!error) error = std::move(e);
    stop = true;
  };
  auto work = [&](bool caller) {
    try {
      auto state = make();
      std::size_t reported = 0;
      while (!stop.load(std::memory_order_relaxed)) {
        const std::size_t first = next.fetch_add(chunk);
        if (first >= n) break;
        const std::size_t last = std::min(n, first + chunk);
        for (std::size_t k = first; k < last; ++k) body(k, state);
        const std::size_t now = done.fetch_add(last - first) + (last - first);
        if (caller) progress_tick(now - reported), reported = now;
      }
    } catch (...) {
      failed(std::current_exception());
    }
  };
  std::vector<std::thread> helpers;
  for (unsigned i = 1; i < threads; ++i) {
    try {
      helpers.emplace_back(work, false);
    } catch (const std::system_error&) {
      break;
    }
  }
  work(true);
  for (std::thread& h : helpers) h.join();
  if (error) std::rethrow_exception(error);
}

/// The same with no state of each thread's own, on worker_threads(n, per_thread) threads.
template <class Body>
void in_threads(std::size_t n, std::size_t chunk, std::size_t per_thread, const Body& body) {
  in_threads(
      n, chunk, worker_threads(n, per_thread), [] { return 0; }, [&](std::size_t k, int) { body(k); });
}

}  // namespace pip::detail
