// Line formats: DHT/NKL text, SEL, and CRDLD row masks.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "tools/data/formats.hpp"
#include "tools/data/paired_dataset.hpp"

namespace agronav {
namespace fs = std::filesystem;
using data::FilePair;

std::string NklLinesText(const std::vector<Line>& lines) {
  std::string text = std::to_string(lines.size());
  for (const Line& l : lines) text += fmt::format(" {:.2f} {:.2f} {:.2f} {:.2f}", l.p1.x, l.p1.y, l.p2.x, l.p2.y);
  return text + "\n";
}

std::vector<Line> ReadNklLines(const std::string& path, ImageSize size) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open line annotation");
  std::string text;
  std::getline(in, text);
  std::istringstream row(text);
  long count;
  if (!(row >> count) || count < 0) throw InputError(path + ": expected 'N x1 y1 x2 y2 ...', no line count");
  std::vector<Line> lines;
  for (long i = 0; i < count; ++i) {
    double x1, y1, x2, y2;
    if (!(row >> x1 >> y1 >> x2 >> y2))
      throw InputError(path + ": says " + std::to_string(count) + " lines but has coordinates for " +
                       std::to_string(i));
    auto clamp_x = [&](double x) { return std::clamp(x, 0.0, size.width - 1.0); };
    auto clamp_y = [&](double y) { return std::clamp(y, 0.0, size.height - 1.0); };
    lines.push_back({{clamp_x(x1), clamp_y(y1)}, {clamp_x(x2), clamp_y(y2)}});
  }
  std::string extra;
  if (row >> extra) throw InputError(path + ": more coordinates than the " + std::to_string(count) + " lines it declares");
  return lines;
}

std::vector<Line> ReadSelLines(const std::string& path, ImageSize size) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open line annotation");
  std::vector<Line> lines;
  int number = 0;
  for (std::string text; std::getline(in, text);) {
    ++number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::replace(text.begin(), text.end(), ',', ' ');
    std::istringstream row(text);
    double x1, y1, x2, y2, w, h;
    if (!(row >> x1 >> y1 >> x2 >> y2 >> w >> h) || w <= 0 || h <= 0)
      throw InputError(path + ":" + std::to_string(number) + ": expected 'x1, y1, x2, y2, W, H'");
    const double sx = size.width / w, sy = size.height / h;
    auto clamp_x = [&](double x) { return std::clamp(x * sx, 0.0, size.width - 1.0); };
    auto clamp_y = [&](double y) { return std::clamp(y * sy, 0.0, size.height - 1.0); };
    lines.push_back({{clamp_x(x1), clamp_y(y1)}, {clamp_x(x2), clamp_y(y2)}});
  }
  return lines;
}

namespace {

struct RowFit {
  Line line;
  double rms;  // perpendicular residual, pixels
};

RowFit FitRow(const std::vector<cv::Point>& points) {
  cv::Vec4f fit;
  cv::fitLine(points, fit, cv::DIST_L2, 0, 0.01, 0.01);
  const double vx = fit[0], vy = fit[1], x0 = fit[2], y0 = fit[3];
  double sum = 0;
  for (const cv::Point& p : points) {
    const double d = (p.x - x0) * vy - (p.y - y0) * vx;
    sum += d * d;
  }
  return {Line{{x0, y0}, {x0 + 100 * vx, y0 + 100 * vy}}, std::sqrt(sum / points.size())};
}

}  // namespace

std::vector<Line> RowLinesFromMask(const cv::Mat& label_gray) {
  // Rows converge towards the vanishing point, so their pixels touch near
  // the top. Cut the top away, lower and lower, until every remaining
  // component is one straight row (residual within the polyline's width).
  constexpr double kMaxResidualPx = 4.0;  // the rows are 6-8 px wide polylines
  const cv::Mat rows = label_gray >= 128;   // JPEG-noisy labels: threshold at 128
  const ImageSize size{label_gray.cols, label_gray.rows};
  const int min_pixels = std::max(30, label_gray.rows / 8);
  std::vector<Line> best;
  for (double cut = 0.15; cut <= 0.75; cut += 0.05) {
    const int top = static_cast<int>(cut * label_gray.rows);
    cv::Mat labels;
    const int n = cv::connectedComponents(rows.rowRange(top, label_gray.rows), labels, 8, CV_32S);
    std::vector<std::vector<cv::Point>> members(n);
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x)
        if (const int l = labels.at<int>(y, x)) members[l].push_back({x, y + top});
    std::vector<Line> lines;
    bool all_straight = true;
    for (int l = 1; l < n; ++l) {
      if (static_cast<int>(members[l].size()) < min_pixels) continue;
      const RowFit fit = FitRow(members[l]);
      if (fit.rms > kMaxResidualPx) {
        all_straight = false;
        continue;
      }
      if (auto clipped = ClipToImage(fit.line, size)) lines.push_back(*clipped);
    }
    if (lines.size() > best.size() || (all_straight && !lines.empty())) best = lines;
    if (all_straight && !lines.empty()) break;
  }
  auto bottom_x = [&](const Line& l) {
    const auto x = XAtRow(l, size.height - 1.0);
    return x ? *x : l.p1.x;
  };
  std::sort(best.begin(), best.end(), [&](const Line& a, const Line& b) { return bottom_x(a) < bottom_x(b); });
  return best;
}

namespace data {
namespace {

std::unique_ptr<LineDataset> Nkl(const DatasetSpec& spec) {
  RequireDirectory(spec.path, "NKL lines");
  return std::make_unique<PairedLineDataset>(SpecName(spec), "boundary", PairByStem(spec.path, ".txt", spec.path),
                                             ReadNklLines);
}

// Validation: numeric id % 10 == remainder; train: the others.
std::function<bool(long)> IdSplit(const std::string& kind, const std::string& split, int remainder) {
  if (split.empty()) return [](long) { return true; };
  if (split == "val") return [remainder](long id) { return id % 10 == remainder; };
  if (split == "train") return [remainder](long id) { return id % 10 != remainder; };
  throw InputError(kind + ": no split '" + split + "' (train or val)");
}

std::unique_ptr<LineDataset> Sel(const DatasetSpec& spec) {
  RequireDirectory(spec.path + "/lines", "SEL lines");
  std::vector<FilePair> pairs = PairByStem(spec.path + "/lines", ".txt", spec.path + "/images");
  pairs = FilterById(std::move(pairs), IdSplit("sel", spec.split, 0));
  return std::make_unique<PairedLineDataset>(SpecName(spec), "semantic", std::move(pairs), ReadSelLines);
}

std::unique_ptr<LineDataset> Crdld(const DatasetSpec& spec) {
  RequireDirectory(spec.path + "/label", "CRDLD labels");
  std::vector<FilePair> pairs = PairByStem(spec.path + "/label", ".jpg", spec.path + "/image");
  pairs = FilterById(std::move(pairs), IdSplit("crdld", spec.split, 7));
  return std::make_unique<PairedLineDataset>(
      SpecName(spec), "row", std::move(pairs),
      [](const std::string& path, ImageSize size) {
        const cv::Mat label = cv::imread(path, cv::IMREAD_GRAYSCALE);
        if (label.empty()) throw InputError(path + ": cannot decode row mask");
        if (label.cols != size.width || label.rows != size.height)
          throw InputError(path + ": row mask size differs from its image");
        return RowLinesFromMask(label);
      });
}

// `agronav synth` output: images/, and NKL lines in `subdir`/ (boundaries/ or rows/).
std::unique_ptr<LineDataset> Synth(const DatasetSpec& spec, const std::string& subdir, const std::string& kind) {
  RequireDirectory(spec.path + "/" + subdir, "synthetic " + subdir);
  const std::string split = spec.split.empty() ? "" : spec.path + "/splits/" + spec.split + ".txt";
  std::vector<FilePair> pairs = PairSplit(split, spec.path + "/" + subdir, ".txt", spec.path + "/images");
  // The true centerline, from truth/<stem>.json (null without a lane).
  const std::string truth_dir = spec.path + "/truth";
  auto centerline = [truth_dir](const FilePair& pair) {
    const std::string path = truth_dir + "/" + pair.id + ".json";
    std::ifstream in(path);
    if (!in) throw InputError(path + ": missing ground truth");
    try {
      const nlohmann::json truth = nlohmann::json::parse(in);
      std::vector<Point> points;
      if (!truth.at("centerline").is_null())
        for (const auto& p : truth["centerline"].at("points")) points.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
      return points;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path + ": malformed ground truth (" + e.what() + ")");
    }
  };
  // The class mask, labels/<stem>.png in Agroscapes ids, as adaptation classes.
  const std::string label_dir = spec.path + "/labels";
  auto labels = [label_dir](const FilePair& pair, ImageSize size) {
    const std::string path = label_dir + "/" + pair.id + ".png";
    const cv::Mat raw = ReadLabelImage(path);  // missing, truncated or not 8-bit indices: an InputError naming it
    if (raw.cols != size.width || raw.rows != size.height)
      throw InputError(path + ": class mask must be at its image's size");
    return RemapLabels(raw, AgroscapesToAdaptation());
  };
  return std::make_unique<PairedLineDataset>(SpecName(spec), kind, std::move(pairs), ReadNklLines, centerline, labels);
}

// `agronav pseudo-label --rows` output: images/, rows/ (NKL), labels/ in
// adaptation ids (255 where the teacher was unsure), unsure/ (NKL, the rows
// its lattice places beyond the seen ones; optional), splits/train.txt the
// frames it trusted.
std::unique_ptr<LineDataset> PseudoRows(const DatasetSpec& spec) {
  RequireDirectory(spec.path + "/rows", "pseudo-labelled rows");
  const std::string split = spec.split.empty() ? "" : spec.path + "/splits/" + spec.split + ".txt";
  std::vector<FilePair> pairs = PairSplit(split, spec.path + "/rows", ".txt", spec.path + "/images");
  const std::string label_dir = spec.path + "/labels";
  auto labels = [label_dir](const FilePair& pair, ImageSize size) {
    const std::string path = label_dir + "/" + pair.id + ".png";
    const cv::Mat raw = ReadLabelImage(path);
    if (raw.cols != size.width || raw.rows != size.height)
      throw InputError(path + ": class mask must be at its image's size");
    return raw;
  };
  const std::string unsure_dir = spec.path + "/unsure";
  auto unsure = [unsure_dir](const FilePair& pair, ImageSize size) {
    const std::string path = unsure_dir + "/" + pair.id + ".txt";
    return fs::exists(path) ? ReadNklLines(path, size) : std::vector<Line>{};
  };
  return std::make_unique<PairedLineDataset>(SpecName(spec), "row", std::move(pairs), ReadNklLines,
                                             data::CenterlineDecoder{}, labels, unsure);
}

}  // namespace

std::unique_ptr<LineDataset> OpenLineFormat(const DatasetSpec& spec) {
  if (spec.kind == "synth") return Synth(spec, "boundaries", "boundary");
  if (spec.kind == "synth-rows") return Synth(spec, "rows", "row");
  if (spec.kind == "pseudo-rows") return PseudoRows(spec);
  if (spec.kind == "nkl") return Nkl(spec);
  if (spec.kind == "sel") return Sel(spec);
  if (spec.kind == "crdld") return Crdld(spec);
  throw ConfigError("unknown line data set kind '" + spec.kind + "' (nkl, sel, crdld, synth, synth-rows, pseudo-rows)");
}

}  // namespace data
}  // namespace agronav
