// SetUpProcess (process.hpp): the threads it sets, bad values refused, and
// a route asked for after the route is fixed refused without changing it.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "test_support.hpp"
#include "agronav/process.hpp"
#include "agronav/threading.hpp"

namespace agronav {
namespace {

// Puts the threads back as the other tests expect them.
struct RestoreThreads {
  int threads = cv::getNumThreads();
  ~RestoreThreads() { ConfigureThreads(threads); }
};

TEST(SetUpProcess, SetsTheThreadsAndReportsTheRoute) {
  const RestoreThreads restore;
  ProcessOptions options;
  options.threads = 1;
  const ProcessSettings settings = SetUpProcess(options);
  EXPECT_EQ(settings.threads, 1);
  EXPECT_EQ(cv::getNumThreads(), 1);
  EXPECT_EQ(ConfiguredThreads(), 1);
  EXPECT_EQ(settings.isa, ActiveIsa());
  EXPECT_NE(settings.report.find("route " + ToString(ActiveIsa())), std::string::npos) << settings.report;
  options.threads = 0;
  EXPECT_EQ(SetUpProcess(options).threads, AvailableCores());
}

TEST(SetUpProcess, RefusesBadValues) {
  const RestoreThreads restore;
  ProcessOptions threads;
  threads.threads = -1;
  EXPECT_THROW(SetUpProcess(threads), ConfigError);
  ProcessOptions typo;
  typo.isa = "avx3";
  EXPECT_THROW(SetUpProcess(typo), ConfigError);
}

TEST(SetUpProcess, TheRouteOnceFixedStaysAndAnotherIsRefused) {
  const RestoreThreads restore;
  const Isa fixed = ActiveIsa();  // fixed from here on
  ProcessOptions same;
  same.isa = ToString(fixed);
  EXPECT_EQ(SetUpProcess(same).isa, fixed);
  for (Isa other : {Isa::kPortable, Isa::kAvx2, Isa::kAvx512}) {
    const Isa would = static_cast<int>(other) < static_cast<int>(CpuIsa()) ? other : CpuIsa();
    if (would == fixed) continue;
    ProcessOptions request;
    request.isa = ToString(other);
    try {
      SetUpProcess(request);
      ADD_FAILURE() << "isa = " << request.isa << " accepted on the fixed route " << ToString(fixed);
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("already " + ToString(fixed)), std::string::npos) << e.what();
    }
    EXPECT_EQ(ActiveIsa(), fixed);
  }
}

}  // namespace
}  // namespace agronav
