// libtorch's threads follow ConfigureThreads once agronav_nn is loaded (it
// registers libtorch's pool with core as it loads).
#include <gtest/gtest.h>

#include <ATen/Parallel.h>

#include "agronav/threading.hpp"

namespace agronav {
namespace {

TEST(TorchThreads, FollowConfigureThreads) {
  const int before = at::get_num_threads();
  ConfigureThreads(1);
  EXPECT_EQ(at::get_num_threads(), 1);
  ConfigureThreads(2);
  EXPECT_EQ(at::get_num_threads(), 2);
  ConfigureThreads(before);
  EXPECT_EQ(at::get_num_threads(), before);
}

}  // namespace
}  // namespace agronav
