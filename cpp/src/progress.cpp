#include "pip/progress.hpp"

namespace pip {
namespace {

struct Current {
  Progress* progress = nullptr;
  std::size_t units = 0, next = 0;
};

thread_local Current* current = nullptr;

}  // namespace

ProgressScope::ProgressScope(Progress& progress) : previous_(current) {
  current = new Current{&progress, 0, progress.every};
}

ProgressScope::~ProgressScope() {
  delete current;
  current = static_cast<Current*>(previous_);
}

void progress_tick(std::size_t units) {
  Current* c = current;
  if (c == nullptr) return;
  c->units += units;
  if (c->units < c->next) return;
  c->next = c->units + (c->progress->every > 0 ? c->progress->every : 1);
  if (c->progress->cancel != nullptr && c->progress->cancel->load(std::memory_order_relaxed)) throw Cancelled();
  if (c->progress->report && !c->progress->report(c->units)) throw Cancelled();
}

}  // namespace pip
