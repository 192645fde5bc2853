#include "agronav/cpu_isa.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "agronav/precision.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

TEST(CpuIsa, NamesRoundTripAndTyposAreRefused) {
  for (Isa isa : {Isa::kPortable, Isa::kAvx2, Isa::kAvx512}) EXPECT_EQ(ParseIsa(ToString(isa)), isa);
  try {
    ParseIsa("avx-512");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("AGRONAV_ISA"));
    EXPECT_THAT(e.what(), HasSubstr("portable, avx2 or avx512"));
  }
}

// The route never exceeds the CPU, and follows AGRONAV_ISA where it is set
// (CTest runs this binary once more with AGRONAV_ISA=avx2).
TEST(CpuIsa, TheRouteIsTheLowerOfTheCpuAndTheSwitch) {
  EXPECT_LE(static_cast<int>(ActiveIsa()), static_cast<int>(CpuIsa()));
  if (const char* forced = std::getenv("AGRONAV_ISA")) {
    const Isa limit = ParseIsa(forced);
    EXPECT_EQ(ActiveIsa(), static_cast<int>(limit) < static_cast<int>(CpuIsa()) ? limit : CpuIsa());
  } else {
    EXPECT_EQ(ActiveIsa(), CpuIsa());
  }
  const std::string report = IsaReport();
  EXPECT_THAT(report, HasSubstr("route " + ToString(ActiveIsa())));
  EXPECT_THAT(report, HasSubstr(CpuModelName()));
  // bfloat16 units are used only on the AVX-512 route.
  if (ActiveIsa() != Isa::kAvx512) {
    EXPECT_FALSE(CpuHasBFloat16());
  }
  EXPECT_EQ(CpuHasBFloat16(), ActiveIsa() == Isa::kAvx512 && CpuHasBFloat16Units());
}

TEST(Precision, Bf16WithoutBFloat16UnitsRunsFp32WithANotice) {
  std::string notice;
  const Precision runs = PrecisionThisCpuRuns(Precision::kBFloat16, &notice);
  if (CpuHasBFloat16()) {
    EXPECT_EQ(runs, Precision::kBFloat16);
    EXPECT_TRUE(notice.empty());
  } else {
    EXPECT_EQ(runs, Precision::kFloat32);
    EXPECT_THAT(notice, HasSubstr("no bfloat16 units"));
  }
  EXPECT_EQ(PrecisionThisCpuRuns(Precision::kFloat32), Precision::kFloat32);
}

TEST(Precision, Int8WithoutDotProductsGivesANotice) {
  std::string notice;
  EXPECT_EQ(PrecisionThisCpuRuns(Precision::kInt8, &notice), Precision::kInt8);
  if (CpuHasInt8DotProducts()) {
    EXPECT_TRUE(notice.empty());
  } else {
    EXPECT_THAT(notice, HasSubstr("no int8 dot products"));
  }
  if (ActiveIsa() != Isa::kAvx512) {
    EXPECT_FALSE(CpuHasInt8DotProducts());
  }
}

}  // namespace
}  // namespace agronav
