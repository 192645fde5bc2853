// The operator profile: self times and calls per run, largest first.
#include "agronav/tools/operator_profile.hpp"

#include <ATen/record_function.h>
#include <torch/torch.h>

#include <algorithm>

#include <gtest/gtest.h>

namespace agronav {
namespace {

TEST(OperatorProfile, CountsCallsPerRunAndTakesChildrenOutOfSelfTime) {
  const torch::Tensor a = torch::randn({200, 200});
  const std::vector<OperatorTime> ops = ProfileOperators(3, [&] {
    RECORD_FUNCTION("test::outer", std::vector<c10::IValue>());
    for (int i = 0; i < 4; ++i) torch::mm(a, a);
  });
  auto find = [&](const std::string& name) {
    return std::find_if(ops.begin(), ops.end(), [&](const OperatorTime& t) { return t.name == name; });
  };
  ASSERT_NE(find("aten::mm"), ops.end());
  ASSERT_NE(find("test::outer"), ops.end());
  EXPECT_DOUBLE_EQ(find("aten::mm")->calls, 4.0);
  EXPECT_DOUBLE_EQ(find("test::outer")->calls, 1.0);
  // The products run inside test::outer: they are its children, so its self
  // time is a small part of theirs.
  EXPECT_GT(find("aten::mm")->self_ms, 0.0);
  EXPECT_LT(find("test::outer")->self_ms, find("aten::mm")->self_ms);
  EXPECT_TRUE(std::is_sorted(ops.begin(), ops.end(),
                             [](const OperatorTime& x, const OperatorTime& y) { return x.self_ms > y.self_ms; }));
}

}  // namespace
}  // namespace agronav
