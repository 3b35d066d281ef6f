// A fork-join loop over an index range for the kernels that split their work
// in a few contiguous parts (index builds, labeling passes).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace semap {

/// Runs f(part, begin, end) over [0, n) split into at most `threads`
/// contiguous parts (one part per 4096 items at most); part 0 runs on the
/// calling thread.
template <typename F>
void ParallelFor(int threads, size_t n, F f) {
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n / 4096) + 1));
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back([&, t] { f(t, n * t / threads, n * (t + 1) / threads); });
  f(0, 0, n / threads);
  for (auto& w : workers) w.join();
}

}  // namespace semap
