#include "agronav/video_writer.hpp"

#include <filesystem>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace fs = std::filesystem;

namespace {
constexpr int kMotionJpegQuality = 85;  // OpenCV defaults to 95; 85 shows no artefacts on annotated frames
}  // namespace

std::string AtomicVideoWriter::PartialPath(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.stem().string() + ".partial" + p.extension().string())).string();
}

AtomicVideoWriter::AtomicVideoWriter(std::string path, double fps)
    : path_(std::move(path)),
      partial_(PartialPath(path_)),
      fps_(fps > 0 ? fps : 10.0),
      motion_jpeg_(fs::path(path_).extension() == ".avi") {}

AtomicVideoWriter::~AtomicVideoWriter() {
  if (committed_) return;
  writer_.release();
  std::error_code ec;
  fs::remove(partial_, ec);
}

void AtomicVideoWriter::Write(const cv::Mat& frame) {
  if (!writer_.isOpened()) {
    if (motion_jpeg_) {
      writer_.open(partial_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_, frame.size());
      writer_.set(cv::VIDEOWRITER_PROP_QUALITY, kMotionJpegQuality);
    } else {
      writer_.open(partial_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, frame.size());
    }
    if (!writer_.isOpened())
      throw OutputError(path_ + ": cannot open video writer (" + (motion_jpeg_ ? "Motion JPEG" : "mp4v") + ")");
    size_ = frame.size();
  }
  if (frame.size() != size_) throw OutputError(path_ + ": frame size changed inside the stream");
  writer_.write(frame);
}

bool AtomicVideoWriter::Commit() {
  if (!writer_.isOpened()) return false;
  writer_.release();
  CommitPartial(partial_, path_);
  committed_ = true;
  return true;
}

}  // namespace agronav
