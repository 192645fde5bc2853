#include "models/lines/nn/deep_hough.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include <ATen/Parallel.h>
#include <torch/csrc/jit/frontend/tracer.h>

#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Adds `count` floats of src to dst (the compiler vectorizes it at -O3).
AGRONAV_LOOP_BODY void AddInto(float* __restrict dst, const float* __restrict src, int64_t count) {
  for (int64_t c = 0; c < count; ++c) dst[c] += src[c];
}

// One angle of the forward vote: row[bins[p]] += image[p] over all pixels.
// In raster order neighbouring pixels often share a bin, so a run is summed
// in registers (kChannels floats) and the row is touched once per run. Sums
// are re-associated: exact for integer inputs, float rounding otherwise.
template <int kChannels>
AGRONAV_LOOP_BODY void VoteRuns(const float* __restrict image, const std::uint16_t* __restrict bins, int64_t pixels,
                                float* __restrict row) {
  float run[kChannels];
  int bin = bins[0];
  for (int c = 0; c < kChannels; ++c) run[c] = image[c];
  for (int64_t p = 1; p < pixels; ++p) {
    const float* __restrict pixel = image + p * kChannels;
    if (bins[p] == bin) {
      for (int c = 0; c < kChannels; ++c) run[c] += pixel[c];
      continue;
    }
    float* __restrict votes = row + bin * kChannels;
    for (int c = 0; c < kChannels; ++c) {
      votes[c] += run[c];
      run[c] = pixel[c];
    }
    bin = bins[p];
  }
  float* __restrict votes = row + bin * kChannels;
  for (int c = 0; c < kChannels; ++c) votes[c] += run[c];
}

// Built for each route (routed_loop.hpp). The channel counts of the
// shipped networks' DHT layers keep a run in registers: 32 (the MobileNetV2
// line network; two AVX-512 registers) and 24 (the fused networks' head;
// three AVX2 ones: pixel by pixel it took 1.8 ms a frame on an AVX2 EPYC);
// other counts scatter pixel by pixel.
struct VoteAngle {
  static AGRONAV_LOOP_BODY void Run(const float* image, const std::uint16_t* bins, int64_t pixels, int64_t channels,
                                    float* row) {
    if (channels == 32) return VoteRuns<32>(image, bins, pixels, row);
    if (channels == 24) return VoteRuns<24>(image, bins, pixels, row);
    for (int64_t p = 0; p < pixels; ++p) AddInto(row + bins[p] * channels, image + p * channels, channels);
  }
};

void CheckFeatures(const torch::Tensor& t, int64_t h, int64_t w, const char* what) {
  TORCH_CHECK(t.dim() == 4, what, " must be [N, C, H, W], got ", t.sizes());
  TORCH_CHECK(t.scalar_type() == torch::kFloat, what, " must be float32");
  TORCH_CHECK(t.size(2) == h && t.size(3) == w, what, " has size ", t.sizes(), ", the table is for ", h, "x", w);
}

class DeepHoughFunction : public torch::autograd::Function<DeepHoughFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& features, int64_t numangle,
                               int64_t numrho) {
    const HoughVotingTable& table = VotingTableFor(static_cast<int>(features.size(2)), static_cast<int>(features.size(3)),
                                                   static_cast<int>(numangle), static_cast<int>(numrho));
    ctx->saved_data["table"] = reinterpret_cast<int64_t>(&table);
    return HoughVote(features, table);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_outputs) {
    const auto* table = reinterpret_cast<const HoughVotingTable*>(ctx->saved_data["table"].toInt());
    return {HoughVoteTranspose(grad_outputs[0], *table), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

HoughVotingTable::HoughVotingTable(int h, int w, int angles, int rhos)
    : height(h), width(w), numangle(angles), numrho(rhos) {
  TORCH_CHECK(h > 0 && w > 0 && angles > 0 && rhos > 1, "Hough table needs positive sizes and numrho > 1");
  const int diagonal = static_cast<int>(std::sqrt(static_cast<double>(h) * h + static_cast<double>(w) * w) + 1);
  const float irho = static_cast<float>(diagonal) / static_cast<float>(rhos - 1);
  const float dtheta = static_cast<float>(kPi / angles);
  rho.resize(static_cast<size_t>(angles) * h * w);
  float angle = 0;  // accumulated in float, as the reference does
  for (int k = 0; k < angles; ++k, angle += dtheta) {
    const float c = std::cos(angle) / irho;
    const float s = std::sin(angle) / irho;
    // Two float products and a float sum (this file is built with
    // -ffp-contract=off, so no fused multiply-add changes a tie).
    for (int y = 0; y < h; ++y) {
      const float ys = static_cast<float>(y - h / 2) * s;
      for (int x = 0; x < w; ++x) {
        const float xc = static_cast<float>(x - w / 2) * c;
        const int bin = static_cast<int>(std::round(xc + ys)) + rhos / 2;
        TORCH_CHECK(bin >= 0 && bin < rhos, "Hough bin out of range (a table invariant)");
        rho[(static_cast<size_t>(k) * h + y) * w + x] = static_cast<std::uint16_t>(bin);
      }
    }
  }
  const size_t pixels = static_cast<size_t>(h) * w;
  rho_by_pixel.resize(rho.size());
  for (size_t k = 0; k < static_cast<size_t>(angles); ++k)
    for (size_t p = 0; p < pixels; ++p) rho_by_pixel[p * angles + k] = rho[k * pixels + p];
}

const HoughVotingTable& VotingTableFor(int height, int width, int numangle, int numrho) {
  static std::mutex mutex;
  static std::map<std::tuple<int, int, int, int>, std::unique_ptr<HoughVotingTable>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& entry = cache[{height, width, numangle, numrho}];
  if (!entry) entry = std::make_unique<HoughVotingTable>(height, width, numangle, numrho);
  return *entry;
}

torch::Tensor HoughVote(const torch::Tensor& features, const HoughVotingTable& table) {
  CheckFeatures(features, table.height, table.width, "DHT input");
  const int64_t n = features.size(0), channels = features.size(1);
  const int64_t pixels = static_cast<int64_t>(table.height) * table.width;
  const torch::Tensor in = features.permute({0, 2, 3, 1}).contiguous();  // NHWC: a no-op for channels-last input
  torch::Tensor out = torch::zeros({n, table.numangle, table.numrho, channels}, features.options());
  const float* src = in.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  const auto vote_angle = RoutedLoop<VoteAngle>(FastestRoute());
  for (int64_t b = 0; b < n; ++b) {
    const float* image = src + b * pixels * channels;
    float* votes = dst + b * table.numangle * table.numrho * channels;
    // Each angle writes its own rows of the output: no two threads meet.
    at::parallel_for(0, table.numangle, 1, [&](int64_t begin, int64_t end) {
      for (int64_t k = begin; k < end; ++k)
        vote_angle(image, table.rho.data() + k * pixels, pixels, channels, votes + k * table.numrho * channels);
    });
  }
  return out.permute({0, 3, 1, 2});
}

torch::Tensor HoughVoteTranspose(const torch::Tensor& votes, const HoughVotingTable& table) {
  CheckFeatures(votes, table.numangle, table.numrho, "DHT gradient");
  const int64_t n = votes.size(0), channels = votes.size(1);
  const int64_t pixels = static_cast<int64_t>(table.height) * table.width;
  const torch::Tensor in = votes.permute({0, 2, 3, 1}).contiguous();
  torch::Tensor out = torch::zeros({n, table.height, table.width, channels}, votes.options());
  const float* src = in.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  for (int64_t b = 0; b < n; ++b) {
    const float* grid = src + b * table.numangle * table.numrho * channels;
    float* image = dst + b * pixels * channels;
    // Each pixel gathers its numangle bins into its own vector.
    at::parallel_for(0, pixels, 64, [&](int64_t begin, int64_t end) {
      for (int64_t p = begin; p < end; ++p) {
        const std::uint16_t* bins = table.rho_by_pixel.data() + p * table.numangle;
        float* pixel = image + p * channels;
        for (int64_t k = 0; k < table.numangle; ++k)
          AddInto(pixel, grid + (k * table.numrho + bins[k]) * channels, channels);
      }
    });
  }
  return out.permute({0, 3, 1, 2});
}

torch::Tensor HoughVoteByIndexAdd(const torch::Tensor& features, const HoughVotingTable& table) {
  CheckFeatures(features, table.height, table.width, "DHT input");
  const int64_t n = features.size(0), channels = features.size(1);
  const int64_t pixels = static_cast<int64_t>(table.height) * table.width;
  std::vector<int64_t> bins(table.rho.size());
  for (size_t i = 0; i < bins.size(); ++i)
    bins[i] = static_cast<int64_t>(i / static_cast<size_t>(pixels)) * table.numrho + table.rho[i];
  const torch::Tensor index = torch::tensor(bins, torch::kLong);
  const torch::Tensor every_angle = features.reshape({n, channels, pixels}).repeat({1, 1, table.numangle});
  return torch::zeros({n, channels, static_cast<int64_t>(table.numangle) * table.numrho}, features.options())
      .index_add(2, index, every_angle)
      .view({n, channels, table.numangle, table.numrho});
}

torch::Tensor DeepHoughTransform(const torch::Tensor& features, int numangle, int numrho) {
  if (torch::jit::tracer::isTracing())
    return HoughVoteByIndexAdd(features, VotingTableFor(static_cast<int>(features.size(2)),
                                                        static_cast<int>(features.size(3)), numangle, numrho));
  return DeepHoughFunction::apply(features, static_cast<int64_t>(numangle), static_cast<int64_t>(numrho));
}

}  // namespace agronav::nn
