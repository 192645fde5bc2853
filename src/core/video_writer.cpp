#include "agronav/video_writer.hpp"

#include <filesystem>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace fs = std::filesystem;

AtomicVideoWriter::AtomicVideoWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps > 0 ? fps : 10.0) {
  const fs::path p(path_);
  partial_ = (p.parent_path() / ("." + p.stem().string() + ".partial" + p.extension().string())).string();
}

AtomicVideoWriter::~AtomicVideoWriter() {
  if (committed_) return;
  writer_.release();
  std::error_code ec;
  fs::remove(partial_, ec);
}

void AtomicVideoWriter::Write(const cv::Mat& frame) {
  if (!writer_.isOpened()) {
    writer_.open(partial_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, frame.size());
    if (!writer_.isOpened()) throw OutputError(path_ + ": cannot open video writer (mp4v)");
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
