#include <filesystem>
#include <map>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/results.hpp"
#include "agronav/tools/evaluation.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

class PipelineLines : public LinePredictor {
 public:
  explicit PipelineLines(const Pipeline& pipeline) : pipeline_(pipeline) {}
  LinePrediction Predict(const LineSample& sample) override {
    const FrameResult r = pipeline_.Process(sample.image);
    LinePrediction p;
    for (const ScoredLine& l : r.lines) p.lines.push_back(l.line);
    p.steering = r.lane.steering;
    return p;
  }

 private:
  const Pipeline& pipeline_;
};

class JsonlLines : public LinePredictor {
 public:
  explicit JsonlLines(const std::string& path) {
    for (ResultRecord& r : ReadResultRecords(path)) {
      by_stem_[fs::path(r.source).stem().string()] = r;
      by_path_[r.source] = std::move(r);
    }
    if (by_path_.empty()) throw InputError(path + ": no records");
  }
  LinePrediction Predict(const LineSample& sample) override {
    auto it = by_path_.find(sample.image_path);
    if (it == by_path_.end()) it = by_stem_.find(fs::path(sample.image_path).stem().string());
    if (it == by_stem_.end()) return {};
    return {it->second.lines, it->second.steering};
  }

 private:
  std::map<std::string, ResultRecord> by_path_, by_stem_;
};

class PipelineLabels : public SegPredictor {
 public:
  explicit PipelineLabels(const Pipeline& pipeline) : pipeline_(pipeline) {}
  ClassSet classes() const override { return ClassSet::kAdaptation; }
  cv::Mat Predict(const SegSample& sample) override { return pipeline_.Process(sample.image).labels; }

 private:
  const Pipeline& pipeline_;
};

class DirectoryLabels : public SegPredictor {
 public:
  DirectoryLabels(std::string dir, ClassSet classes) : dir_(std::move(dir)), classes_(classes) {
    if (!fs::is_directory(dir_)) throw InputError(dir_ + ": predictions directory not found");
  }
  ClassSet classes() const override { return classes_; }
  cv::Mat Predict(const SegSample& sample) override {
    const std::string path = (fs::path(dir_) / (sample.id + ".png")).string();
    return ReadLabelImage(path);
  }

 private:
  std::string dir_;
  ClassSet classes_;
};

}  // namespace

std::unique_ptr<LinePredictor> PipelineLinePredictor(const Pipeline& pipeline) {
  return std::make_unique<PipelineLines>(pipeline);
}
std::unique_ptr<LinePredictor> JsonlLinePredictor(const std::string& path) { return std::make_unique<JsonlLines>(path); }
std::unique_ptr<SegPredictor> PipelineSegPredictor(const Pipeline& pipeline) {
  return std::make_unique<PipelineLabels>(pipeline);
}
std::unique_ptr<SegPredictor> DirectorySegPredictor(const std::string& dir, ClassSet classes) {
  return std::make_unique<DirectoryLabels>(dir, classes);
}

}  // namespace agronav
