#include "agronav/threading.hpp"

#include <algorithm>
#include <string>
#include <thread>

#include <ATen/Parallel.h>
#include <opencv2/core.hpp>

#include "agronav/error.hpp"

namespace agronav {

int AvailableCores() { return std::max(1u, std::thread::hardware_concurrency()); }

int MaxThreads() { return std::max(16, 4 * AvailableCores()); }

int ConfigureThreads(int threads) {
  if (threads < 0 || threads > MaxThreads())
    throw ConfigError("threads = " + std::to_string(threads) + ": must be in [0, " + std::to_string(MaxThreads()) +
                      "] (0 = all cores)");
  const int n = threads == 0 ? AvailableCores() : threads;
  at::set_num_threads(n);
  cv::setNumThreads(n);
  return n;
}

}  // namespace agronav
