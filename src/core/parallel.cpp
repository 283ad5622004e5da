#include <pelt/core/parallel.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <thread>

namespace pelt {
namespace {

struct ArenaState {
  std::mutex mutex;
  int threads = 0;
  std::unique_ptr<tbb::task_arena> arena;
};

ArenaState& state() {
  static ArenaState s;
  return s;
}

tbb::task_arena& arena() {
  ArenaState& s = state();
  std::lock_guard lock(s.mutex);
  if (!s.arena) {
    if (s.threads <= 0) s.threads = std::max(1, int(std::thread::hardware_concurrency()));
    s.arena = std::make_unique<tbb::task_arena>(s.threads);
  }
  return *s.arena;
}

}  // namespace

int thread_count() {
  arena();
  return state().threads;
}

void set_thread_count(int n) {
  ArenaState& s = state();
  std::lock_guard lock(s.mutex);
  s.threads = n > 0 ? n : std::max(1, int(std::thread::hardware_concurrency()));
  s.arena = std::make_unique<tbb::task_arena>(s.threads);
}

void parallel_for(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn) {
  if (n == 0) return;
  grain = std::max<size_t>(grain, 1);
  if (n <= grain || thread_count() == 1) {
    for (size_t b = 0; b < n; b += grain) fn(b, std::min(n, b + grain));
    return;
  }
  const size_t chunks = (n + grain - 1) / grain;
  arena().execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t c = r.begin(); c != r.end(); ++c) fn(c * grain, std::min(n, (c + 1) * grain));
        },
        tbb::simple_partitioner());
  });
}

void parallel_invoke(const std::vector<std::function<void()>>& jobs) {
  if (jobs.size() <= 1 || thread_count() == 1) {
    for (const auto& job : jobs) job();
    return;
  }
  arena().execute([&] {
    tbb::task_group group;
    for (size_t i = 1; i < jobs.size(); ++i) group.run([&jobs, i] { jobs[i](); });
    // The first job on this thread; wait() rethrows a job's exception after all have stopped.
    try {
      jobs[0]();
    } catch (...) {
      group.wait();
      throw;
    }
    group.wait();
  });
}

}  // namespace pelt
