// Contact sheets: many pictures in one, for a person to check data, labels
// and results at a glance.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/tools/datasets.hpp"

namespace agronav {

// Tiles the BGR pictures row by row, each scaled to `tile_width` (aspect
// kept), with an optional caption per tile.
cv::Mat ContactSheet(const std::vector<cv::Mat>& pictures, const std::vector<std::string>& captions, int columns,
                     int tile_width);

// Up to `count` samples spread evenly over the data set, with their
// annotation drawn: lines in green, or the class mask as an overlay.
cv::Mat PreviewLineDataset(const LineDataset& data, int count, int columns, int tile_width);
cv::Mat PreviewSegDataset(const SegDataset& data, int count, int columns, int tile_width);

}  // namespace agronav
