// Work on independent items in threads of the machine, the caller's among them (the exact solid's
// classification and pair tests, solid.cpp).
#pragma once
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>
#ifdef __linux__
#include <sched.h>
#endif
#include <unistd.h>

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
/// ~10 µs to wake, ~50 µs to start: Pool).
inline unsigned worker_threads(std::size_t items, std::size_t per_thread) {
  unsigned threads = std::min(8u, usable_cores());
  if (const char* env = std::getenv("PIPCORE_THREADS"); env != nullptr && std::atoi(env) > 0)
    threads = static_cast<unsigned>(std::atoi(env));
  return static_cast<unsigned>(std::clamp<std::size_t>(items / std::max<std::size_t>(per_thread, 1), 1, threads));
}

/// Threads kept for in_threads (starting one costs ~30-50 µs here, waking a kept one ~9 µs; the exact solid
/// makes a dozen calls). One job at a time: a caller that finds the pool busy (another thread's job, or a job
/// inside a job) or in a forked child (whose pool threads are the parent's) starts threads of its own instead.
/// The threads wait for work until the process ends (the pool is never destroyed).
class Pool {
 public:
  static Pool& shared() {
    static Pool* pool = new Pool;
    return *pool;
  }

  /// Runs own() on the caller's thread and help() on up to `helpers` kept threads that join in time: any that
  /// has not begun when own() returns does not begin (both take items until none are left, so own()'s returning
  /// means all are taken). Returns once every thread that began has finished; false, running nothing, where the
  /// pool cannot be used. help() must not throw.
  bool run(unsigned helpers, const std::function<void()>& help, const std::function<void()>& own) {
    if (getpid() != owner_) return false;
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (!busy.owns_lock()) return false;
    while (threads_ < helpers) {
      try {
        std::thread([this] { serve(); }).detach();
        ++threads_;
      } catch (const std::system_error&) {
        break;
      }
    }
    {
      const std::lock_guard<std::mutex> hold(lock_);
      job_ = &help, open_ = std::min(helpers, threads_);
    }
    wake_.notify_all();
    own();
    std::unique_lock<std::mutex> hold(lock_);
    open_ = 0;
    finished_.wait(hold, [&] { return running_ == 0; });
    job_ = nullptr;
    return true;
  }

 private:
  Pool() : owner_(getpid()) {}

  void serve() {
    std::unique_lock<std::mutex> hold(lock_);
    for (;;) {
      wake_.wait(hold, [&] { return open_ > 0; });
      --open_, ++running_;
      const std::function<void()>* job = job_;
      hold.unlock();
      (*job)();
      hold.lock();
      if (--running_ == 0 && open_ == 0) finished_.notify_one();
    }
  }

  const pid_t owner_;
  std::mutex busy_;  // held by the caller whose job this is
  std::mutex lock_;  // the rest
  std::condition_variable wake_, finished_;
  const std::function<void()>* job_ = nullptr;
  unsigned threads_ = 0;  // started (only the busy_ holder starts them)
  unsigned open_ = 0;     // how many more may join the job
  unsigned running_ = 0;  // joined and not finished
};

/// Calls body(k, state) for every k < n, on `threads` threads taking `chunk` items at a time, each thread with
/// its own state = make(). Only the caller's thread counts the items done to progress_tick (after each of its
/// chunks, all threads' items, and the rest once all have stopped: a Python callback may run there, and
/// cancelling is read there). The first
/// exception of any thread (Cancelled, GeometryError) is thrown once all have stopped; the others stop at their
/// next chunk. The threads are the Pool's where it is free; where a thread cannot be started, the rest do its
/// share.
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
  std::size_t reported = 0;  // by the caller's thread
  auto work = [&](bool caller) {
    try {
      auto state = make();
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
  if (threads <= 1 || !Pool::shared().run(threads - 1, [&] { work(false); }, [&] { work(true); })) {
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
  }
  if (error) std::rethrow_exception(error);
  progress_tick(done - reported);  // the items the others finished after the caller's last chunk
}

/// The same with no state of each thread's own, on worker_threads(n, per_thread) threads.
template <class Body>
void in_threads(std::size_t n, std::size_t chunk, std::size_t per_thread, const Body& body) {
  in_threads(
      n, chunk, worker_threads(n, per_thread), [] { return 0; }, [&](std::size_t k, int) { body(k); });
}

}  // namespace pip::detail
