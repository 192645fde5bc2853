// Internal: a SegFormer-style transformer segmenter, in the role of the
// paper's ViT-Adapter teacher: a hierarchical Mix Transformer (overlapping
// patch embeddings; self-attention with spatially reduced keys and values;
// Mix-FFN with a 3x3 depthwise convolution) and the all-MLP decoder. B0 and
// B2 sizes of Xie et al. (NeurIPS 2021).
#pragma once

#include <vector>

#include "nn/layers.hpp"
#include "nn/sharded_dropout.hpp"
#include "models/seg/nn/networks.hpp"

namespace agronav::nn {

struct MixTransformerSize {
  std::vector<int> dims, heads, depths, reductions;
  int decoder_channels;
};
MixTransformerSize SegFormerB0();
MixTransformerSize SegFormerB2();

class TransformerBlockImpl : public torch::nn::Module {
 public:
  TransformerBlockImpl(int dim, int heads, int reduction);
  // x: [N, H*W, C] tokens of an H x W map.
  torch::Tensor forward(const torch::Tensor& x, int64_t h, int64_t w);

 private:
  int heads_, reduction_;
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr}, sr_norm_{nullptr};
  torch::nn::Linear q_{nullptr}, kv_{nullptr}, proj_{nullptr}, fc1_{nullptr}, fc2_{nullptr};
  torch::nn::Conv2d sr_{nullptr}, dwconv_{nullptr};
};
TORCH_MODULE(TransformerBlock);

class SegFormer : public SegNetwork {
 public:
  SegFormer(const MixTransformerSize& size, int num_classes);
  torch::Tensor CoarseLogits(const torch::Tensor& x) override;

 private:
  std::vector<torch::nn::Conv2d> embed_;
  std::vector<torch::nn::LayerNorm> embed_norm_, stage_norm_;
  std::vector<std::vector<TransformerBlock>> blocks_;
  std::vector<torch::nn::Conv2d> decoder_linear_;  // 1x1: the decoder's per-stage linear layers
  ConvNormAct fuse_{nullptr};
  ShardedDropout2d dropout_{nullptr};  // per channel, as mmsegmentation's decode heads
  torch::nn::Conv2d classifier_{nullptr};
};

}  // namespace agronav::nn
