#include "models/lines/nn/deep_hough.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "agronav/geometry.hpp"
#include "test_support.hpp"

namespace agronav::nn {
namespace {

// The reference's voting rule written out directly (algorithms.md 1.2-1.3):
// float32 tables from an accumulated float angle, round half away from zero.
torch::Tensor BruteForceVote(const torch::Tensor& x, int numangle, int numrho) {
  const int64_t n = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  const float irho = static_cast<float>(static_cast<int>(std::sqrt(double(h * h + w * w)) + 1)) / float(numrho - 1);
  std::vector<float> cosines, sines;
  float angle = 0;
  for (int k = 0; k < numangle; ++k) {
    cosines.push_back(std::cos(angle) / irho);
    sines.push_back(std::sin(angle) / irho);
    angle += static_cast<float>(3.14159265358979323846 / numangle);
  }
  torch::Tensor y = torch::zeros({n, c, numangle, numrho});
  auto in = x.accessor<float, 4>();
  auto out = y.accessor<float, 4>();
  for (int64_t b = 0; b < n; ++b)
    for (int64_t ch = 0; ch < c; ++ch)
      for (int64_t yy = 0; yy < h; ++yy)
        for (int64_t xx = 0; xx < w; ++xx)
          for (int k = 0; k < numangle; ++k) {
            const float xs = float(xx - w / 2) * cosines[k];
            const float ys = float(yy - h / 2) * sines[k];
            const int r = static_cast<int>(std::round(xs + ys)) + numrho / 2;
            out[b][ch][k][r] += in[b][ch][yy][xx];
          }
  return y;
}

TEST(DeepHough, ForwardEqualsBruteForceOnRandomInputs) {
  torch::manual_seed(3);
  struct Case { int h, w, angles, rhos, channels; };
  // 3 channels scatter pixel by pixel; 24 and 32 sum runs of one bin.
  for (const Case& c : {Case{100, 100, 100, 100, 3}, Case{25, 25, 100, 25, 3}, Case{13, 21, 37, 19, 3},
                        Case{50, 50, 100, 50, 3}, Case{40, 40, 100, 100, 24}, Case{13, 21, 37, 19, 24},
                        Case{20, 20, 100, 50, 32}}) {
    // Integer-valued inputs make every sum exact, so the comparison is exact.
    const torch::Tensor x = torch::randint(-8, 9, {2, c.channels, c.h, c.w}).to(torch::kFloat);
    const torch::Tensor fast = HoughVote(x, VotingTableFor(c.h, c.w, c.angles, c.rhos));
    const torch::Tensor brute = BruteForceVote(x, c.angles, c.rhos);
    ASSERT_EQ(fast.sizes(), brute.sizes());
    EXPECT_TRUE(torch::equal(fast.contiguous(), brute)) << c.h << "x" << c.w << " " << c.angles << "/" << c.rhos;
  }
}

// The export's route (what tracing records) against the same brute force;
// the operator takes it only while tracing.
TEST(DeepHough, IndexAddVotesEqualBruteForce) {
  torch::manual_seed(4);
  const torch::Tensor x = torch::randint(-8, 9, {2, 3, 13, 21}).to(torch::kFloat);
  const torch::Tensor votes = HoughVoteByIndexAdd(x, VotingTableFor(13, 21, 37, 19));
  EXPECT_TRUE(torch::equal(votes.contiguous(), BruteForceVote(x, 37, 19)));
}

TEST(DeepHough, VoteCountsMatchTheIndependentPythonReference) {
  // tests/reference/dht_reference.py: numpy float32, written apart from this
  // code. A last-bit difference between numpy's and libm's cos / sin could
  // move a pixel at an exact .5 tie: allow a handful of pixels per shape.
  std::ifstream in(test::TestData("dht_cases.txt"));
  ASSERT_TRUE(in) << "tests/data/dht_cases.txt";
  std::string line;
  std::getline(in, line);  // header
  int shapes = 0;
  int h, w, angles, rhos;
  while (in >> h >> w >> angles >> rhos) {
    const torch::Tensor votes = HoughVote(torch::ones({1, 1, h, w}), VotingTableFor(h, w, angles, rhos)).contiguous();
    auto got = votes.accessor<float, 4>();
    long moved = 0;
    for (int k = 0; k < angles; ++k)
      for (int r = 0; r < rhos; ++r) {
        long expected;
        in >> expected;
        moved += std::labs(expected - static_cast<long>(got[0][0][k][r]));
      }
    EXPECT_LE(moved, 4) << h << "x" << w << " " << angles << "/" << rhos;
    ++shapes;
  }
  EXPECT_EQ(shapes, 5);
}

TEST(DeepHough, EveryPixelVotesOncePerAngle) {
  const torch::Tensor ones = torch::ones({1, 1, 25, 25});
  const torch::Tensor votes = HoughVote(ones, VotingTableFor(25, 25, 100, 25));
  const torch::Tensor per_angle = votes.sum(3).squeeze();
  EXPECT_TRUE(torch::allclose(per_angle, torch::full({100}, 625.0f)));
}

TEST(DeepHough, ReferenceFeatureLevelBin) {
  // algorithms.md 1.5: in the 100x100 op, x = 75 at angle 0 votes to rho 67,
  // the label bin of the 400x400 line x = 300.
  const HoughVotingTable& table = VotingTableFor(100, 100, 100, 100);
  for (int y = 0; y < 100; ++y) EXPECT_EQ(table.RhoBin(0, y, 75), 67);
  EXPECT_EQ(LineToBin(Line{{300, 0}, {300, 399}}, HoughGrid{}).rho, 67);
}

TEST(DeepHough, ALineOnTheFeatureMapPeaksAtItsLabelBin) {
  // The diagonal (0,0)-(99,99) of a 100x100 map is the 400x400 diagonal,
  // whose label bin is (75, 50); its votes must pile up there.
  torch::Tensor x = torch::zeros({1, 1, 100, 100});
  for (int i = 0; i < 100; ++i) x[0][0][i][i] = 1;
  const torch::Tensor votes = HoughVote(x, VotingTableFor(100, 100, 100, 100)).contiguous().view({-1});
  const int64_t best = votes.argmax().item<int64_t>();
  const HoughBin label = LineToBin(Line{{0, 0}, {399, 399}}, HoughGrid{});
  EXPECT_EQ(best / 100, label.theta);
  EXPECT_EQ(best % 100, label.rho);
  EXPECT_FLOAT_EQ(votes.max().item<float>(), 100.0f);
}

TEST(DeepHough, BackwardIsTheExactTranspose) {
  // <A x, y> = <x, A^T y> for random x, y, in double to make rounding negligible.
  torch::manual_seed(5);
  const HoughVotingTable& table = VotingTableFor(17, 23, 40, 30);
  const torch::Tensor x = torch::randn({2, 5, 17, 23});
  const torch::Tensor y = torch::randn({2, 5, 40, 30});
  const double lhs = (HoughVote(x, table).to(torch::kDouble) * y.to(torch::kDouble)).sum().item<double>();
  const double rhs = (x.to(torch::kDouble) * HoughVoteTranspose(y, table).to(torch::kDouble)).sum().item<double>();
  EXPECT_NEAR(lhs, rhs, 1e-4 * std::abs(lhs) + 1e-4);
}

TEST(DeepHough, AutogradGradientMatchesFiniteDifferences) {
  torch::manual_seed(7);
  const torch::Tensor x0 = torch::randn({1, 2, 9, 11});
  const torch::Tensor weight = torch::randn({1, 2, 20, 15});
  torch::Tensor x = x0.clone().requires_grad_(true);
  (DeepHoughTransform(x, 20, 15) * weight).sum().backward();
  const torch::Tensor grad = x.grad();
  auto objective = [&](const torch::Tensor& input) {
    return (DeepHoughTransform(input, 20, 15).to(torch::kDouble) * weight.to(torch::kDouble)).sum().item<double>();
  };
  const float step = 0.5f;  // the objective is linear: a large step loses nothing
  for (int i = 0; i < 40; ++i) {
    const int64_t c = i % 2, yy = (i * 5) % 9, xx = (i * 7) % 11;
    torch::Tensor plus = x0.clone(), minus = x0.clone();
    plus[0][c][yy][xx] += step;
    minus[0][c][yy][xx] -= step;
    const double numeric = (objective(plus) - objective(minus)) / (2 * step);
    EXPECT_NEAR(grad[0][c][yy][xx].item<double>(), numeric, 1e-4) << c << " " << yy << " " << xx;
  }
}

TEST(DeepHough, ChannelsLastAndContiguousInputsAgree) {
  torch::manual_seed(9);
  const torch::Tensor x = torch::randn({2, 8, 20, 20});
  const HoughVotingTable& table = VotingTableFor(20, 20, 50, 40);
  EXPECT_TRUE(torch::allclose(HoughVote(x, table), HoughVote(x.contiguous(at::MemoryFormat::ChannelsLast), table)));
}

TEST(DeepHough, RejectsAMapOfAnotherSize) {
  const torch::Tensor x = torch::zeros({1, 1, 10, 10});
  EXPECT_THROW(HoughVote(x, VotingTableFor(12, 10, 10, 10)), c10::Error);
}

}  // namespace
}  // namespace agronav::nn
