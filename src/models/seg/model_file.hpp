// Internal: the segmentation model file: a model archive (core/model_archive.hpp)
// of kind "segmentation" with architecture, class_set and num_classes.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "agronav/segmenter.hpp"
#include "models/seg/nn/networks.hpp"

namespace agronav {

struct SegModel {
  SegModelInfo info;
  std::shared_ptr<nn::SegNetwork> network;
};

// A new model: `architecture` for `num_classes` classes of `classes`, with
// the reference initialization; its info names them.
SegModel NewSegModel(const std::string& architecture, ClassSet classes, int num_classes);

// Writes atomically (a partial file, then a rename). Throws OutputError.
void SaveSegModel(const SegModel& model, const std::string& path);

// Throws InputError naming the file and the problem.
SegModel LoadSegModel(const std::string& path);

// ImageNet-style normalization of the reference (RGB order, 0-255 scale).
torch::Tensor NormalizeForSegmentation(const torch::Tensor& rgb_uint8_nchw);

// Class indices of a BGR frame at its own size: the frame resized to
// `input_width` (sides multiples of 8; 0 keeps the size), logits resized
// back bilinearly, then argmax, as the reference does at test time. The
// network must be in eval mode.
// With `confidence`, also the softmax maximum per pixel (CV_32F).
cv::Mat SegmentWith(nn::SegNetwork& network, const cv::Mat& frame_bgr, int input_width, bool channels_last,
                    cv::Mat* confidence = nullptr);

}  // namespace agronav
