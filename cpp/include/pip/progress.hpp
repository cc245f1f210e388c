// Progress reports and cancellation of a long build, from inside the kernel's loops.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <stdexcept>

namespace pip {

/// Thrown out of a build whose Progress asked to stop; the build returns nothing, partial or otherwise.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("the build was cancelled") {}
};

/// What a build run under a ProgressScope reports to and obeys. The kernel counts the faces it makes (before
/// the final merge of faces split only by rounding, so at least the output's count); every `every` faces it
/// reads `cancel` and then calls `report(faces so far)`, which returns false to cancel. Either one stops the
/// build with Cancelled. The output grows with the faces made, so this bounds a build's time and memory.
struct Progress {
  std::function<bool(std::size_t)> report;     ///< may be empty
  const std::atomic<bool>* cancel = nullptr;   ///< may be null; may be set from another thread
  std::size_t every = 4096;
};

/// Makes `progress` the one the builds of this thread report to while the scope lives (scopes nest; the
/// inner one wins). A thread without a scope pays one thread-local read per face.
class ProgressScope {
 public:
  explicit ProgressScope(Progress& progress);
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  void* previous_;
};

/// Counts `units` faces made by the current build. @throws Cancelled when the scope's Progress says stop.
void progress_tick(std::size_t units = 1);

}  // namespace pip
