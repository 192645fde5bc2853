// libtorch's intra-op threads follow ConfigureThreads (threading.hpp) from
// the moment this library is loaded.
#include <ATen/Parallel.h>

#include "core/thread_pools.hpp"

namespace agronav::nn {
namespace {

[[maybe_unused]] const bool registered = RegisterThreadPool([](int threads) { at::set_num_threads(threads); });

}  // namespace
}  // namespace agronav::nn
