#include "agronav/threading.hpp"

#include <algorithm>
#include <string>
#include <thread>

#include <ATen/Parallel.h>
#include <opencv2/core.hpp>

#include "agronav/error.hpp"

namespace agronav {

int AvailableCores() { return std::max(1u, std::thread::hardware_concurrency()); }

int ConfigureThreads(int threads) {
  if (threads < 0) throw ConfigError("threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)");
  const int n = threads == 0 ? AvailableCores() : threads;
  at::set_num_threads(n);
  cv::setNumThreads(n);
  return n;
}

}  // namespace agronav
