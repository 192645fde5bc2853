#include "agronav/threading.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "agronav/error.hpp"
#include "core/thread_pools.hpp"

namespace agronav {
namespace {

using ::testing::HasSubstr;

TEST(Threads, AHugeCountIsAClearErrorNotAHang) {
  EXPECT_GE(MaxThreads(), 16);
  try {
    ConfigureThreads(100000);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("100000"));
    EXPECT_THAT(e.what(), HasSubstr(std::to_string(MaxThreads())));
  }
  EXPECT_THROW(ConfigureThreads(-1), ConfigError);
  EXPECT_EQ(ConfigureThreads(1), 1);
}

int pool_threads = -1;

TEST(Threads, ARegisteredPoolGetsTheCountNowAndOnEveryLaterCall) {
  ConfigureThreads(2);
  RegisterThreadPool([](int n) { pool_threads = n; });
  EXPECT_EQ(pool_threads, 2);  // the count already set
  ConfigureThreads(1);
  EXPECT_EQ(pool_threads, 1);
  EXPECT_EQ(ConfiguredThreads(), 1);
  EXPECT_THROW(ConfigureThreads(-1), ConfigError);
  EXPECT_EQ(pool_threads, 1);  // a refused count reaches no pool
}

}  // namespace
}  // namespace agronav
