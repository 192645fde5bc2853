#include "agronav/tools/pipeline_benchmark.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"

namespace agronav {
namespace {

double Quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const size_t i = std::min(values.size() - 1, static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5));
  return values[i];
}

StageStatistics Statistics(const std::vector<double>& ms) { return {Quantile(ms, 0.5), Quantile(ms, 0.9)}; }

// Up to `count` readable frames of the input (bad items are skipped).
std::vector<cv::Mat> ReadFrames(const std::string& input, int count) {
  const auto source = OpenFrameSource(input);
  std::vector<cv::Mat> frames;
  FrameItem item;
  while (static_cast<int>(frames.size()) < count && source->Next(item))
    if (item.error.empty()) frames.push_back(item.bgr.clone());
  if (frames.empty()) throw InputError(input + ": no readable frame to time");
  return frames;
}

}  // namespace

void PipelineBenchmarkOptions::Validate() const {
  if (input.empty()) throw ConfigError("bench pipeline needs an input (a directory of frames or a video)");
  if (frames < 1) throw ConfigError("frames = " + std::to_string(frames) + ": must be >= 1");
  if (warmup < 0) throw ConfigError("warmup = " + std::to_string(warmup) + ": must be >= 0");
  if (sizes.empty()) throw ConfigError("sizes: at least one frame size");
  for (const ImageSize& s : sizes)
    if (s.width < 64 || s.height < 64) throw ConfigError("frame sizes must be at least 64x64");
}

std::vector<PipelineBenchmarkRow> RunPipelineBenchmark(const PipelineBenchmarkOptions& options) {
  options.Validate();
  const Pipeline pipeline(options.pipeline);
  const std::vector<cv::Mat> decoded = ReadFrames(options.input, options.frames);
  std::vector<PipelineBenchmarkRow> rows;
  for (const ImageSize& size : options.sizes) {
    std::vector<cv::Mat> frames;
    for (const cv::Mat& f : decoded) {
      cv::Mat resized;
      cv::resize(f, resized, cv::Size(size.width, size.height), 0, 0, cv::INTER_AREA);
      frames.push_back(resized);
    }
    for (int i = 0; i < options.warmup; ++i) pipeline.Process(frames[static_cast<size_t>(i) % frames.size()]);
    std::vector<double> seg, lines, total;
    PipelineBenchmarkRow row;
    row.size = size;
    for (int i = 0; i < options.frames; ++i) {
      const FrameResult r = pipeline.Process(frames[static_cast<size_t>(i) % frames.size()]);
      seg.push_back(r.timing.segmentation_ms);
      lines.push_back(r.timing.lines_ms);
      total.push_back(r.timing.total_ms);
      row.with_lane += r.lane.status == LaneStatus::kOk;
    }
    row.frames = options.frames;
    row.segmentation = Statistics(seg);
    row.lines = Statistics(lines);
    row.total = Statistics(total);
    row.frames_per_second = 1000.0 / row.total.median_ms;
    if (options.profile) {
      size_t next = 0;
      row.operators = ProfileOperators(options.frames, [&] { pipeline.Process(frames[next++ % frames.size()]); });
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace agronav
