#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "lsps/learner/experiments/figures.hpp"

namespace lsps::learner::experiments {

void parallel_for(int jobs, int threads, const std::function<void(int)>& fn) {
  std::atomic<int> next{0};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int job = next.fetch_add(1); job < jobs; job = next.fetch_add(1)) {
      try {
        fn(job);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = threads < 1 ? 1 : threads;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace lsps::learner::experiments
