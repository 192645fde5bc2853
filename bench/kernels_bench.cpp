// The inference kernels against the routes they replace, at the shapes of
// MobileNetV3 LR-ASPP at 640x360 (the 1/8 feature map is 45x80; each case
// says whose layer it is):
//   build/bin/agronav_bench --benchmark_filter='Depthwise|Convolution|UpStep|Labels|Pooling' --benchmark_repetitions=7
//     --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true (one line)
// Ratios between cases of one run hold on a noisy machine; absolute times drift.
#include <benchmark/benchmark.h>

#include "nn/inference_convolution.hpp"
#include "nn/kernels/add_resized.hpp"
#include "nn/kernels/argmax_of_resized.hpp"
#include "nn/kernels/channel_mean.hpp"
#include "nn/kernels/classified_up_step.hpp"
#include "nn/kernels/depthwise_nhwc.hpp"
#include "nn/kernels/guided_filter.hpp"
#include "nn/kernels/quantized_map.hpp"

namespace agronav {
namespace {

torch::Tensor Map(int64_t channels, torch::ScalarType type) {
  return torch::randn({1, channels, 45, 80}).to(type).contiguous(at::MemoryFormat::ChannelsLast);
}

// The deepest stage's 5x5 depthwise convolution, dilation 4, hardswish:
// range(0) = route (0 portable, 1 avx2, 2 avx512, 3 avx512_bf16, 4 libtorch),
// range(1) = bf16. Routes the CPU cannot run are skipped.
void BM_DepthwiseDilated4(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const torch::ScalarType type = state.range(1) ? torch::kBFloat16 : torch::kFloat;
  const torch::Tensor x = Map(960, type);
  const torch::Tensor w = torch::randn({960, 1, 5, 5}).to(type).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor b = torch::randn({960}).to(type);
  const bool libtorch = state.range(0) == 4;
  const auto route = static_cast<nn::KernelRoute>(std::min<int64_t>(state.range(0), 3));
  if (!libtorch && !nn::CanRun(route)) return state.SkipWithError(("no " + nn::ToString(route) + " route here").c_str());
  for (auto _ : state) {
    if (libtorch)
      benchmark::DoNotOptimize(torch::hardswish(torch::conv2d(x, w, b, 1, 8, 4, 960)));
    else
      benchmark::DoNotOptimize(nn::DepthwiseConvNhwc(x, w, b, 1, 8, 4, nn::Activation::kHardSwish, route));
  }
}
BENCHMARK(BM_DepthwiseDilated4)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->ArgNames({"route", "bf16"})
    ->Unit(benchmark::kMillisecond);

// The 5x5 depthwise convolutions dilated by 2 (MobileNetV3-Small's middle
// stage, 240 channels at 45x80, hardswish), where oneDNN's depthwise kernel
// takes them: range(0) = 0 for the NHWC loop (fastest), 1 for
// InferenceConvolution; range(1) = bf16.
void BM_DepthwiseDilated2(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const torch::ScalarType type = state.range(1) ? torch::kBFloat16 : torch::kFloat;
  const torch::Tensor x = Map(240, type);
  const torch::Tensor w = torch::randn({240, 1, 5, 5}).to(type).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor b = torch::randn({240}).to(type);
  nn::InferenceConvolution conv;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(nn::DepthwiseConvNhwc(x, w, b, 1, 4, 2, nn::Activation::kHardSwish));
    else
      benchmark::DoNotOptimize(conv.Run(x, w, b, {1, 4, 2, 240}, nn::Activation::kHardSwish));
  }
}
BENCHMARK(BM_DepthwiseDilated2)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"onednn", "bf16"})
    ->Unit(benchmark::kMillisecond);

// An expansion 1x1 convolution (160 -> 960) with hardswish: range(0) = 0 for
// InferenceConvolution (weights reordered once, activation fused), 1 for
// libtorch's conv2d + hardswish_; range(1) = 0 fp32, 1 bf16, 2 int8 maps in
// and out (InferenceConvolution only).
void BM_ExpansionConvolution(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const bool int8 = state.range(1) == 2;
  const torch::ScalarType type = state.range(1) == 1 ? torch::kBFloat16 : torch::kFloat;
  const torch::Tensor x = int8 ? nn::QuantizeMap(Map(160, type), 0.05f) : Map(160, type);
  const torch::Tensor w = torch::randn({960, 160, 1, 1}).to(type).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor b = torch::randn({960}).to(type);
  nn::InferenceConvolution conv;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(conv.Run(x, w, b, {}, nn::Activation::kHardSwish, {}, {}, int8 ? 0.1f : 0.0f));
    else
      benchmark::DoNotOptimize(torch::hardswish_(*std::make_unique<torch::Tensor>(torch::conv2d(x, w, b))));
  }
}
BENCHMARK(BM_ExpansionConvolution)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Args({0, 2})
    ->ArgNames({"libtorch", "type"})
    ->Unit(benchmark::kMillisecond);

// The head's last up-step and classifier at 1/2 of 640x360: a 16-channel
// skip map to 128 channels, plus the 1/4 map resized, ReLU, 8 classes.
// range(0) = 0 for ClassifiedUpStep, 1 for the steps one by one as before it
// (InferenceConvolution, AddResizedInPlace, InferenceConvolution);
// range(1) = 0 fp32, 1 bf16, 2 an int8 skip map with the rest bf16 (as in
// an int8 network).
void BM_HeadLastUpStep(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const auto cl = at::MemoryFormat::ChannelsLast;
  const torch::ScalarType type = state.range(1) == 0 ? torch::kFloat : torch::kBFloat16;
  const torch::Tensor skip_values = torch::randn({1, 16, 180, 320}).to(type).contiguous(cl);
  const torch::Tensor skip = state.range(1) == 2 ? nn::QuantizeMap(skip_values, 0.05f) : skip_values;
  const torch::Tensor coarse = torch::randn({1, 128, 90, 160}).to(type).contiguous(cl);
  const torch::Tensor skip_weight = torch::randn({128, 16, 1, 1}).to(type).contiguous(cl);
  const torch::Tensor classifier_weight = torch::randn({8, 128, 1, 1}).to(type).contiguous(cl);
  const torch::Tensor classifier_bias = torch::randn({8}).to(type);
  nn::InferenceConvolution on_skip, classify;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(nn::ClassifiedUpStep(skip, skip_weight, coarse, classifier_weight, classifier_bias));
    } else {
      torch::Tensor y = on_skip.Run(skip, skip_weight, {}, {}, nn::Activation::kNone);
      nn::AddResizedInPlace(y, coarse, nn::Activation::kReLU);
      benchmark::DoNotOptimize(classify.Run(y, classifier_weight, classifier_bias, {}, nn::Activation::kNone));
    }
  }
}
BENCHMARK(BM_HeadLastUpStep)
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->ArgNames({"steps", "type"})
    ->Unit(benchmark::kMillisecond);

// The head's up-step before the last at 1/4 of 640x360: a 16-channel skip
// map to 128 channels plus the 1/8 map resized, ReLU, bfloat16 out.
// range(0) = 0 for RefinedUpStep, 1 for the steps one by one
// (InferenceConvolution, AddResizedInPlace); range(1) = 0 bf16 skip, 1 int8.
// Needs bfloat16 dot products (skipped without).
void BM_HeadRefinedUpStep(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const auto cl = at::MemoryFormat::ChannelsLast;
  const torch::Tensor skip_values = torch::randn({1, 16, 90, 160}).to(torch::kBFloat16).contiguous(cl);
  const torch::Tensor skip = state.range(1) ? nn::QuantizeMap(skip_values, 0.05f) : skip_values;
  const torch::Tensor coarse = torch::randn({1, 128, 45, 80}).to(torch::kBFloat16).contiguous(cl);
  const torch::Tensor skip_weight = torch::randn({128, 16, 1, 1}).to(torch::kBFloat16).contiguous(cl);
  if (!nn::RefinedUpStepTakes(skip, coarse)) {
    state.SkipWithError("no bfloat16 dot products on this CPU");
    return;
  }
  nn::InferenceConvolution on_skip;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(nn::RefinedUpStep(skip, skip_weight, coarse));
    } else {
      torch::Tensor y = on_skip.Run(skip, skip_weight, {}, {}, nn::Activation::kNone);
      benchmark::DoNotOptimize(nn::AddResizedInPlace(y, coarse, nn::Activation::kReLU));
    }
  }
}
BENCHMARK(BM_HeadRefinedUpStep)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"steps", "int8"})
    ->Unit(benchmark::kMillisecond);

// Squeeze-and-excitation pooling of the deepest stage (960 channels at
// 45x80): range(0) = 0 for ChannelMean, 1 for libtorch's adaptive average
// pooling; range(1) = bf16.
void BM_SqueezePooling(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = Map(960, state.range(1) ? torch::kBFloat16 : torch::kFloat);
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(nn::ChannelMean(x));
    else
      benchmark::DoNotOptimize(torch::adaptive_avg_pool2d(x, {1, 1}));
  }
}
BENCHMARK(BM_SqueezePooling)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"libtorch", "bf16"})->Unit(benchmark::kMillisecond);

// The segmenter's labels: the head's 8 float32 logits at 1/2 of 640x360
// resized to 640x360, then argmax: range(0) = 0 for ArgmaxOfResized, 1 for
// libtorch's resize and argmax.
void BM_LogitsToLabels(benchmark::State& state) {
  at::set_num_threads(2);
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = torch::randn({1, 8, 180, 320}).contiguous(at::MemoryFormat::ChannelsLast);
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(nn::ArgmaxOfResized(logits, {{360, 640}}));
    } else {
      namespace F = torch::nn::functional;
      const torch::Tensor resized = F::interpolate(
          logits, F::InterpolateFuncOptions().size(std::vector<int64_t>{360, 640}).mode(torch::kBilinear).align_corners(false));
      benchmark::DoNotOptimize(resized.argmax(1).to(torch::kUInt8));
    }
  }
}
BENCHMARK(BM_LogitsToLabels)->Arg(0)->Arg(1)->ArgName("libtorch")->Unit(benchmark::kMillisecond);

// The fused model's refined labels: the guide's statistics at its 320x320
// input, the fits of range(0) class differences (a field frame's 2 or 3
// classes give 1 or 2), then the labels at a 640x360 frame's pixels; 2
// threads.
void BM_RefinedLabels(benchmark::State& state) {
  at::set_num_threads(2);
  cv::Mat guide(320, 320, CV_8UC3), frame(360, 640, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(guide, cv::RNG::UNIFORM, 0, 256);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  const int64_t count = state.range(0);
  std::vector<cv::Mat> maps(static_cast<size_t>(count));
  for (cv::Mat& m : maps) {
    m.create(guide.size(), CV_32F);
    rng.fill(m, cv::RNG::UNIFORM, -1.0, 1.0);
  }
  const torch::Tensor colour = torch::from_blob(frame.data, {1, frame.rows, frame.cols, 3}, torch::kUInt8);
  torch::Tensor models = torch::empty({1, 4 * count, guide.rows, guide.cols});
  for (auto _ : state) {
    const nn::GuidedFilter filter(guide, 4, 1e-4);
    at::parallel_for(0, count, 1, [&](int64_t begin, int64_t end) {
      for (int64_t k = begin; k < end; ++k) filter.FitMeans(maps[static_cast<size_t>(k)], models[0][4 * k].data_ptr<float>());
    });
    benchmark::DoNotOptimize(nn::ArgmaxOfResizedLinearModels(models, colour, {{frame.rows, frame.cols}}));
  }
}
BENCHMARK(BM_RefinedLabels)->Arg(1)->Arg(2)->Arg(7)->ArgName("differences")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace agronav
