#include "agronav/threading.hpp"

#include <algorithm>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/error.hpp"
#include "core/thread_pools.hpp"

namespace agronav {
namespace {

std::mutex pools_mutex;
std::vector<void (*)(int)> pools;  // guarded by pools_mutex
int configured = 0;                // guarded by pools_mutex; 0: never set

}  // namespace

int AvailableCores() { return std::max(1u, std::thread::hardware_concurrency()); }

int MaxThreads() { return std::max(16, 4 * AvailableCores()); }

int ConfigureThreads(int threads) {
  if (threads < 0 || threads > MaxThreads())
    throw ConfigError("threads = " + std::to_string(threads) + ": must be in [0, " + std::to_string(MaxThreads()) +
                      "] (0 = all cores)");
  const int n = threads == 0 ? AvailableCores() : threads;
  cv::setNumThreads(n);
  const std::lock_guard<std::mutex> lock(pools_mutex);
  configured = n;
  for (auto set_threads : pools) set_threads(n);
  return n;
}

int ConfiguredThreads() {
  const std::lock_guard<std::mutex> lock(pools_mutex);
  return configured;
}

bool RegisterThreadPool(void (*set_threads)(int)) {
  const std::lock_guard<std::mutex> lock(pools_mutex);
  pools.push_back(set_threads);
  if (configured > 0) set_threads(configured);
  return true;
}

}  // namespace agronav
