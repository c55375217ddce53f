#pragma once
// The one worker pool of plm: a parallel loop over std::thread, used by the
// fits, the difference tables, the runtime's motion maps and the analysis's
// session reading. Header-only, in the layer every library shares.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace plm {

// Calls fn(i, worker) for i in [0, count) on `threads` workers (>= 1); items are
// handed out one at a time, so uneven items balance.
template <class Fn>
void parallel_for(int count, int threads, Fn&& fn) {
  threads = std::max(1, std::min(threads, count));
  if (threads == 1) {
    for (int i = 0; i < count; ++i) fn(i, 0);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int i = next++; i < count; i = next++) fn(i, t);
    });
  for (auto& th : pool) th.join();
}

// Number of workers to use by default: the machine's cores (at least 1).
inline int default_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace plm
