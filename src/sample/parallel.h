// A minimal parallel loop for the sample generator: contiguous blocks on std::threads.
// Every index is computed independently, so results do not depend on the thread count.
#pragma once
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace facerig::sample {

/// Calls f(i) for i in [0, n) on up to hardware_concurrency() threads (at most 8).
/// The first exception thrown by f is rethrown after all threads joined.
template <class F>
void parallel_for(std::ptrdiff_t n, const F& f) {
  const std::ptrdiff_t threads =
      std::clamp<std::ptrdiff_t>(std::thread::hardware_concurrency(), 1, 8);
  if (n < 2048 || threads == 1) {
    for (std::ptrdiff_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  const std::ptrdiff_t block = (n + threads - 1) / threads;
  for (std::ptrdiff_t t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        const std::ptrdiff_t end = std::min(n, (t + 1) * block);
        for (std::ptrdiff_t i = t * block; i < end; ++i) f(i);
      } catch (...) {
        errors[static_cast<std::size_t>(t)] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace facerig::sample
