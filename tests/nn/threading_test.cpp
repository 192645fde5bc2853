#include "agronav/threading.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "agronav/error.hpp"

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

}  // namespace
}  // namespace agronav
