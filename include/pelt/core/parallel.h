#pragma once
// Parallel loops over index ranges on a TBB arena whose width is set once per run
// (`--threads N`, default: all cores). Work is split into fixed chunks so results never depend on
// scheduling; callers that reduce must combine per-chunk results in index order.

#include <cstddef>
#include <functional>
#include <vector>

namespace pelt {

// Number of worker threads used by parallel_for (>= 1).
int thread_count();
// Sets the number of worker threads; 0 means all hardware threads.
void set_thread_count(int n);

// Calls fn(begin, end) over [0, n) in chunks of at most `grain` indices, in parallel.
void parallel_for(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn);

// Runs independent jobs concurrently (in order, one after the other, with one thread) and
// returns when all are done; each may use parallel_for, whose chunks then share the workers, so
// one job's serial parts and tail overlap another's work. A job's exception is rethrown
// once the jobs already running have returned (those not yet started may be skipped).
void parallel_invoke(const std::vector<std::function<void()>>& jobs);

}  // namespace pelt
