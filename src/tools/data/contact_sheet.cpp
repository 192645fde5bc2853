#include "agronav/tools/contact_sheet.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/overlay.hpp"

namespace agronav {
namespace {

// Evenly spread indices: 0, n/k, 2n/k, ...
std::vector<size_t> Spread(size_t n, int count) {
  std::vector<size_t> indices;
  const size_t k = std::min(n, static_cast<size_t>(std::max(0, count)));
  for (size_t i = 0; i < k; ++i) indices.push_back(i * n / k);
  return indices;
}

}  // namespace

cv::Mat ContactSheet(const std::vector<cv::Mat>& pictures, const std::vector<std::string>& captions, int columns,
                     int tile_width) {
  if (pictures.empty()) return cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
  columns = std::max(1, std::min(columns, static_cast<int>(pictures.size())));
  std::vector<cv::Mat> tiles;
  int tile_height = 0;
  for (size_t i = 0; i < pictures.size(); ++i) {
    cv::Mat tile;
    const int height = std::max(1, static_cast<int>(std::lround(double(pictures[i].rows) * tile_width / pictures[i].cols)));
    cv::resize(pictures[i], tile, cv::Size(tile_width, height), 0, 0, cv::INTER_AREA);
    if (i < captions.size() && !captions[i].empty()) {
      cv::rectangle(tile, cv::Point(0, 0), cv::Point(tile.cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
      cv::putText(tile, captions[i], cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
    }
    tile_height = std::max(tile_height, tile.rows);
    tiles.push_back(tile);
  }
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  const int gap = 4;
  cv::Mat sheet(rows * (tile_height + gap) - gap, columns * (tile_width + gap) - gap, CV_8UC3, cv::Scalar(32, 32, 32));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    tiles[i].copyTo(sheet(cv::Rect(c * (tile_width + gap), r * (tile_height + gap), tiles[i].cols, tiles[i].rows)));
  }
  return sheet;
}

cv::Mat PreviewLineDataset(const LineDataset& data, int count, int columns, int tile_width) {
  std::vector<cv::Mat> pictures;
  std::vector<std::string> captions;
  for (size_t i : Spread(data.size(), count)) {
    const LineSample s = data.Get(i);
    cv::Mat picture = s.image.clone();
    const int thickness = std::max(2, std::max(picture.cols, picture.rows) / 120);
    for (const Line& l : s.lines)
      cv::line(picture, cv::Point2d(l.p1.x, l.p1.y), cv::Point2d(l.p2.x, l.p2.y), cv::Scalar(0, 255, 0), thickness,
               cv::LINE_AA);
    pictures.push_back(picture);
    captions.push_back(s.id + "  " + std::to_string(s.lines.size()) + " " + data.line_kind() + " lines");
  }
  return ContactSheet(pictures, captions, columns, tile_width);
}

cv::Mat PreviewSegDataset(const SegDataset& data, int count, int columns, int tile_width) {
  std::vector<cv::Mat> pictures;
  std::vector<std::string> captions;
  for (size_t i : Spread(data.size(), count)) {
    const SegSample s = data.Get(i);
    pictures.push_back(OverlayLabels(s.image, s.labels, data.classes()));
    captions.push_back(s.id);
  }
  return ContactSheet(pictures, captions, columns, tile_width);
}

}  // namespace agronav
