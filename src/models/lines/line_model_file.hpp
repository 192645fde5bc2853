// Internal: the line model file, a model archive (core/model_archive.hpp) of
// kind "lines" with backbone, numangle, numrho, input size, line kind and
// input kind; and the input preparation that training and inference share.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/line_detector.hpp"
#include "models/lines/nn/line_network.hpp"

namespace agronav {

struct LineModel {
  LineModelInfo info;
  nn::LineNetwork network{nullptr};
};

// A network built from info (backbone, bins); throws ConfigError.
LineModel MakeLineModel(const LineModelInfo& info);
void SaveLineModel(const LineModel& model, const std::string& path);
LineModel LoadLineModel(const std::string& path);

// An image brought to the network's input size (area averaging when
// shrinking, bilinear when enlarging), still BGR uint8.
cv::Mat ResizeForLines(const cv::Mat& bgr, ImageSize input);
// Resized BGR images -> the normalized RGB batch [N, 3, H, W].
torch::Tensor LineBatch(const std::vector<cv::Mat>& resized_bgr, bool channels_last);

// Logits -> probability map (CV_32F numangle x numrho) of one batch item.
cv::Mat ProbabilityMap(const torch::Tensor& logits, int index);

}  // namespace agronav
