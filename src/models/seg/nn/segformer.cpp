#include "models/seg/nn/segformer.hpp"

#include <cmath>

namespace agronav::nn {
namespace {

constexpr int kPatch[] = {7, 3, 3, 3};
constexpr int kStride[] = {4, 2, 2, 2};

// [N, H*W, C] <-> [N, C, H, W]
torch::Tensor ToMap(const torch::Tensor& tokens, int64_t h, int64_t w) {
  return tokens.transpose(1, 2).reshape({tokens.size(0), tokens.size(2), h, w});
}
torch::Tensor ToTokens(const torch::Tensor& map) { return map.flatten(2).transpose(1, 2); }

}  // namespace

MixTransformerSize SegFormerB0() { return {{32, 64, 160, 256}, {1, 2, 5, 8}, {2, 2, 2, 2}, {8, 4, 2, 1}, 256}; }
MixTransformerSize SegFormerB2() { return {{64, 128, 320, 512}, {1, 2, 5, 8}, {3, 4, 6, 3}, {8, 4, 2, 1}, 768}; }

TransformerBlockImpl::TransformerBlockImpl(int dim, int heads, int reduction) : heads_(heads), reduction_(reduction) {
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  q_ = register_module("q", torch::nn::Linear(dim, dim));
  kv_ = register_module("kv", torch::nn::Linear(dim, 2 * dim));
  proj_ = register_module("proj", torch::nn::Linear(dim, dim));
  if (reduction > 1) {
    sr_ = register_module("sr", torch::nn::Conv2d(torch::nn::Conv2dOptions(dim, dim, reduction).stride(reduction)));
    sr_norm_ = register_module("sr_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  }
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  fc1_ = register_module("fc1", torch::nn::Linear(dim, 4 * dim));
  dwconv_ = register_module("dwconv", torch::nn::Conv2d(torch::nn::Conv2dOptions(4 * dim, 4 * dim, 3).padding(1).groups(4 * dim)));
  fc2_ = register_module("fc2", torch::nn::Linear(4 * dim, dim));
}

torch::Tensor TransformerBlockImpl::forward(const torch::Tensor& x, int64_t h, int64_t w) {
  const int64_t n = x.size(0), tokens = x.size(1), c = x.size(2), d = c / heads_;
  // Efficient self-attention: keys and values from a map reduced by `reduction`.
  torch::Tensor y = norm1_->forward(x);
  const torch::Tensor q = q_->forward(y).view({n, tokens, heads_, d}).transpose(1, 2);
  torch::Tensor source = y;
  if (sr_) source = sr_norm_->forward(ToTokens(sr_->forward(ToMap(y, h, w))));
  const torch::Tensor kv = kv_->forward(source).view({n, source.size(1), 2, heads_, d}).permute({2, 0, 3, 1, 4});
  const torch::Tensor attention = torch::softmax(torch::matmul(q, kv[0].transpose(-2, -1)) / std::sqrt(double(d)), -1);
  y = torch::matmul(attention, kv[1]).transpose(1, 2).reshape({n, tokens, c});
  torch::Tensor out = x + proj_->forward(y);
  // Mix-FFN: the depthwise convolution gives positions without embeddings.
  y = fc1_->forward(norm2_->forward(out));
  y = ToTokens(dwconv_->forward(ToMap(y, h, w)));
  return out + fc2_->forward(torch::gelu(y));
}

SegFormer::SegFormer(const MixTransformerSize& size, int num_classes) {
  int in = 3;
  for (size_t s = 0; s < size.dims.size(); ++s) {
    const int dim = size.dims[s];
    const std::string tag = std::to_string(s + 1);
    embed_.push_back(register_module("patch_embed" + tag, torch::nn::Conv2d(torch::nn::Conv2dOptions(in, dim, kPatch[s])
                                                                                 .stride(kStride[s])
                                                                                 .padding(kPatch[s] / 2))));
    embed_norm_.push_back(register_module("patch_norm" + tag, torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}))));
    std::vector<TransformerBlock> stage;
    for (int b = 0; b < size.depths[s]; ++b)
      stage.push_back(register_module("block" + tag + "_" + std::to_string(b),
                                      TransformerBlock(dim, size.heads[s], size.reductions[s])));
    blocks_.push_back(stage);
    stage_norm_.push_back(register_module("norm" + tag, torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}))));
    decoder_linear_.push_back(register_module(
        "linear_c" + tag, torch::nn::Conv2d(torch::nn::Conv2dOptions(dim, size.decoder_channels, 1))));
    in = dim;
  }
  const int e = size.decoder_channels;
  fuse_ = register_module("linear_fuse", ConvNormAct(ConvNormActOptions{4 * e, e, 1, 1, 1, 1, true, false, Activation::kReLU}));
  dropout_ = register_module("dropout", ShardedDropout2d(0.1));
  classifier_ = register_module("linear_pred", torch::nn::Conv2d(torch::nn::Conv2dOptions(e, num_classes, 1)));
  InitializeWeights(*this);
  // Transformer layers: truncated-normal-like N(0, 0.02) weights, zero biases.
  torch::NoGradGuard no_grad;
  apply([](torch::nn::Module& m) {
    if (auto* linear = m.as<torch::nn::LinearImpl>()) {
      torch::nn::init::normal_(linear->weight, 0.0, 0.02);
      torch::nn::init::zeros_(linear->bias);
    }
  });
}

torch::Tensor SegFormer::CoarseLogits(const torch::Tensor& input) {
  torch::Tensor map = input;
  std::vector<torch::Tensor> features;
  for (size_t s = 0; s < embed_.size(); ++s) {
    map = embed_[s]->forward(map);
    const int64_t h = map.size(2), w = map.size(3);
    torch::Tensor tokens = embed_norm_[s]->forward(ToTokens(map));
    for (TransformerBlock& block : blocks_[s]) tokens = block->forward(tokens, h, w);
    map = ToMap(stage_norm_[s]->forward(tokens), h, w).contiguous();
    features.push_back(map);
  }
  // All-MLP decoder: every stage to the same width, up to 1/4, fused.
  std::vector<torch::Tensor> decoded;
  const int64_t h4 = features[0].size(2), w4 = features[0].size(3);
  for (int s = static_cast<int>(features.size()) - 1; s >= 0; --s)
    decoded.push_back(Resize(decoder_linear_[s]->forward(features[s]), {h4, w4}));
  const torch::Tensor fused = fuse_->forward(torch::cat(decoded, 1));
  return classifier_->forward(dropout_->forward(fused));
}

}  // namespace agronav::nn
