#include "agronav/tools/adaptation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <opencv2/core.hpp>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/image_io.hpp"
#include "agronav/navigator.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/runner.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/evaluation.hpp"
#include "agronav/tools/fused_blend.hpp"
#include "core/yaml_section.hpp"
#include "tools/adapt/adapt_progress.hpp"
#include "tools/adapt/adapt_report.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

fs::path RoundDir(const fs::path& out, int round) { return out / fmt::format("round-{}", round); }

// A data-set spec as a folder name.
std::string FolderName(const std::string& spec) {
  std::string name = spec;
  for (char& c : name)
    if (c == ':' || c == '/' || c == '.') c = '_';
  return name;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// The lane of each check frame against the lane of its mirror image.
void MeasureMirrorAgreement(const std::string& model, const AdaptOptions& o, long long begin, AdaptMeasures& m) {
  PipelineOptions options;
  options.model = model;
  const Pipeline pipeline(options);
  const auto source = OpenFrameRange(OpenFrameSource(o.input), begin, -1);
  std::vector<double> offsets, headings;
  FrameItem item;
  while (source->Next(item) && !(o.interrupt && o.interrupt->load())) {
    if (!item.error.empty()) continue;
    cv::Mat mirror;
    cv::flip(item.bgr, mirror, 1);
    const auto a = pipeline.Process(item.bgr).lane.steering, b = pipeline.Process(mirror).lane.steering;
    if (!a || !b) continue;
    offsets.push_back(std::abs(a->offset + b->offset));
    headings.push_back(std::abs(a->heading_deg + b->heading_deg));
  }
  m.mirror_frames = static_cast<long long>(offsets.size());
  m.mirror_offset_p50 = Median(offsets);
  m.mirror_heading_p50_deg = Median(headings);
}

// How `model` drives over the check frames, written under `dir`.
AdaptMeasures MeasureOnCheckFrames(const std::string& model, const AdaptOptions& o, long long begin,
                                   const std::string& dir, std::string& annotated) {
  NavigatorOptions navigation;
  navigation.pipeline.model = model;
  Navigator navigator(navigation);
  RunOptions run;
  run.output_dir = dir;
  run.show_progress = o.show_progress;
  run.stop = o.interrupt;
  const RunSummary s = RunNavigator(OpenFrameRange(OpenFrameSource(o.input), begin, -1), o.input, navigator, run);
  annotated = s.annotated_path;
  AdaptMeasures m;
  m.frames = s.frames;
  m.lane_frames = s.ok;
  if (s.steadiness) {
    m.stop_frames = s.steadiness->stop;
    m.heading_change_p95_deg = s.steadiness->tracked_heading_change_deg.p95;
  }
  MeasureMirrorAgreement(model, o, begin, m);
  return m;
}

// Each guard set's score of `model`: rows F, then vegetation IoU.
std::vector<double> GuardScores(const std::string& model, const AdaptOptions& o, const std::string& dir) {
  PipelineOptions options;
  options.model = model;
  const Pipeline pipeline(options);
  std::vector<double> scores;
  for (const std::string& spec : o.guard_lines) {
    const auto data = OpenLineDataset(ParseDatasetSpec(spec));
    const auto predictor = PipelineLinePredictor(pipeline);
    EvalOutput out{(fs::path(dir) / FolderName(spec)).string(), 0, o.show_progress, model};
    scores.push_back(EvaluateLines(*data, *predictor, {}, out).metrics.mean_f);
  }
  for (const std::string& spec : o.guard_seg) {
    const auto data = OpenSegDataset(ParseDatasetSpec(spec));
    const auto predictor = PipelineSegPredictor(pipeline);
    EvalOutput out{(fs::path(dir) / FolderName(spec)).string(), 0, o.show_progress, model};
    scores.push_back(EvaluateSegmentation(*data, *predictor, SegSpace::kVegetation, out).iou.at(1));
  }
  return scores;
}

// A model driven over the check frames (written under check/NAME, its
// annotated frames in `annotated`) and scored on the guard sets (guards/NAME).
AdaptMeasures MeasureModel(const std::string& model, const std::string& name, const AdaptOptions& o, long long begin,
                           const std::function<void()>& stop_if_asked, std::string& annotated) {
  const fs::path out(o.output_dir);
  AdaptMeasures m = MeasureOnCheckFrames(model, o, begin, (out / "check" / name).string(), annotated);
  stop_if_asked();  // the run may have ended early: not a measure
  m.guard_scores = GuardScores(model, o, (out / "guards" / name).string());
  return m;
}

}  // namespace

void AdaptOptions::Validate() const {
  auto fail = [](const std::string& field, const std::string& rule) { throw ConfigError(field + " " + rule); };
  if (input.empty()) fail("input", "must be set (a video or a folder of frames)");
  if (output_dir.empty()) fail("output", "must be set");
  if (!(pseudo_weight > 0)) fail("pseudo_weight", "must be > 0");
  if (!(minutes > 0)) fail("minutes", "must be > 0");
  if (!(adapt_share > 0 && adapt_share < 1)) fail("adapt_share", "must be in (0, 1)");
  if (min_frames < 2) fail("min_frames", "must be >= 2");
  if (min_trusted_frames < 1) fail("min_trusted_frames", "must be >= 1");
  if (rounds < 1 || rounds > 10) fail("rounds", "must be in [1, 10]");
  if (blend_shares.empty()) fail("blend_shares", "must list at least one share (1: the adapted model itself)");
  for (size_t i = 0; i < blend_shares.size(); ++i)
    if (!(blend_shares[i] > 0 && blend_shares[i] <= 1) || (i > 0 && !(blend_shares[i] < blend_shares[i - 1])))
      fail("blend_shares", "must be decreasing shares in (0, 1]");
  if (!(max_loss >= 0 && max_loss < 1)) fail("max_loss", "must be in [0, 1)");
  pseudo.Validate();
  training.Validate();
}

AdaptOptions LoadAdaptOptions(const std::string& path) {
  AdaptOptions o;
  Section top(LoadYamlFile(path), path, "");
  std::string training;
  top.Read("training", training);
  if (training.empty()) top.Fail("training", "must name a fused training config (the replay and the schedule)");
  // Beside this config unless it names a path that exists from here.
  const fs::path beside = fs::path(path).parent_path() / training;
  o.training = LoadFusedTrainConfig(fs::path(training).is_relative() && !fs::exists(training) ? beside.string()
                                                                                             : training);
  top.Read("pseudo_weight", o.pseudo_weight);
  top.Read("minutes", o.minutes);
  top.Read("adapt_share", o.adapt_share);
  top.Read("min_frames", o.min_frames);
  top.Read("min_trusted_frames", o.min_trusted_frames);
  top.Read("rounds", o.rounds);
  Section pseudo = top.Child("pseudo_labels");
  pseudo.Read("candidate_threshold", o.pseudo.candidate_threshold);
  pseudo.Read("min_seen_rows", o.pseudo.min_seen_rows);
  pseudo.Read("min_explained_share", o.pseudo.min_explained_share);
  pseudo.Read("every", o.pseudo.every);
  pseudo.RejectUnknown();
  Section guards = top.Child("guards");
  guards.Read("lines", o.guard_lines);
  guards.Read("seg", o.guard_seg);
  guards.Read("max_loss", o.max_loss);
  guards.Read("blend_shares", o.blend_shares);
  guards.RejectUnknown();
  top.RejectUnknown();
  return o;
}

AdaptDecision DecideAdaptation(const AdaptMeasures& base, const AdaptMeasures& adapted,
                               const std::vector<std::string>& guard_names, double max_loss) {
  for (size_t i = 0; i < guard_names.size(); ++i)
    if (adapted.guard_scores.at(i) < base.guard_scores.at(i) - max_loss)
      return {false, fmt::format("it loses {:.3f} on {} ({:.3f} against the base's {:.3f}; at most {:.3f} allowed)",
                                 base.guard_scores[i] - adapted.guard_scores[i], guard_names[i],
                                 adapted.guard_scores[i], base.guard_scores[i], max_loss)};
  if (adapted.lane_frames < base.lane_frames)
    return {false, fmt::format("it finds a lane in fewer check frames ({} against {})", adapted.lane_frames,
                               base.lane_frames)};
  if (adapted.stop_frames > base.stop_frames)
    return {false, fmt::format("it stops in more check frames ({} against {})", adapted.stop_frames, base.stop_frames)};
  // Steadiness and self-agreement: at most 10% (and a little) worse; 10% better counts.
  struct Consistency {
    const char* worse;
    const char* better;
    double base, adapted, slack;
    const char* numbers;  // a format of (adapted, base)
  };
  const Consistency consistency[] = {
      {"it steers less steadily", "steadier steering", base.heading_change_p95_deg, adapted.heading_change_p95_deg,
       0.1, "tracked heading change p95 {:.2f} deg against {:.2f}"},
      {"it agrees less with its mirror images", "its lanes agree better with its mirror images'",
       base.mirror_offset_p50, adapted.mirror_offset_p50, 0.002, "lane offset median {:.4f} W against {:.4f}"},
      {"it agrees less with its mirror images", "its lanes agree better with its mirror images'",
       base.mirror_heading_p50_deg, adapted.mirror_heading_p50_deg, 0.1, "lane heading median {:.2f} deg against {:.2f}"}};
  const auto because = [](const Consistency& c, const char* why) {
    return fmt::format("{} ({})", why, fmt::format(fmt::runtime(c.numbers), c.adapted, c.base));
  };
  for (const Consistency& c : consistency)
    if (c.adapted > 1.1 * c.base + c.slack) return {false, because(c, c.worse)};
  if (adapted.lane_frames > base.lane_frames)
    return {true, fmt::format("a lane in more check frames ({} against {})", adapted.lane_frames, base.lane_frames)};
  if (adapted.stop_frames < base.stop_frames)
    return {true, fmt::format("fewer check frames in stop ({} against {})", adapted.stop_frames, base.stop_frames)};
  for (const Consistency& c : consistency)
    if (c.base > 0 && c.adapted <= 0.9 * c.base) return {true, because(c, c.better)};
  return {false, "it is no better on the check frames (as many lanes and stops, steering as steady, agreeing as "
                 "well with its mirror images)"};
}

AdaptReport Adapt(const AdaptOptions& given) {
  AdaptOptions o = given;
  if (o.base_model.empty()) o.base_model = DefaultModelPath();
  o.Validate();
  AdaptReport report;
  // The input first: a bad one leaves nothing behind.
  report.frames = OpenFrameSource(o.input)->Total();
  if (report.frames < 0) throw InputError(o.input + ": a live camera cannot be split by time; record a drive first");
  if (report.frames < o.min_frames)
    throw InputError(fmt::format("{}: {} frames; adaptation needs at least {} (a drive of a few seconds)", o.input,
                                 report.frames, o.min_frames));
  const FusedModelInfo base_info = FusedModel::Load(o.base_model)->info();  // a bad base: InputError
  for (const std::string& spec : o.guard_lines) OpenLineDataset(ParseDatasetSpec(spec));  // listed, not read
  for (const std::string& spec : o.guard_seg) OpenSegDataset(ParseDatasetSpec(spec));
  const long long split = static_cast<long long>(std::floor(o.adapt_share * report.frames));
  report.adapt_frames = split;
  report.check_frames = report.frames - split;
  const fs::path out(o.output_dir);
  const std::string progress_path = (out / "progress.json").string();
  AdaptProgress progress{o.base_model, o.input, std::nullopt, "", {}};
  if (o.resume && fs::exists(progress_path)) {
    progress = ReadAdaptProgress(progress_path);
    if (progress.base_model != o.base_model || progress.input != o.input)
      throw ConfigError(fmt::format("{}: adapts {} from {}; --resume it with the same --input and --model",
                                    o.output_dir, progress.input, progress.base_model));
    if (progress.base && progress.base->guard_scores.size() != o.guard_lines.size() + o.guard_seg.size())
      throw ConfigError(fmt::format("{}: was started with {} guard sets, the config now names {}; --resume it with "
                                    "the same config",
                                    o.output_dir, progress.base->guard_scores.size(),
                                    o.guard_lines.size() + o.guard_seg.size()));
  } else if (!o.resume && (fs::exists(progress_path) || fs::exists(RoundDir(out, 1) / "checkpoints" / "checkpoint.pt"))) {
    throw ConfigError(o.output_dir + ": holds an adaptation already; --resume it or choose another output");
  }
  EnsureWritableDirectory(o.output_dir);
  auto save = [&] { WriteAdaptProgress(progress, progress_path); };
  auto stop_if_asked = [&] {
    if (o.interrupt && o.interrupt->load())
      throw Interrupted(fmt::format("adaptation interrupted; what it did is kept in {}: the same command with "
                                    "--resume continues",
                                    o.output_dir));
  };

  if (!progress.base) {
    progress.base = MeasureModel(o.base_model, "base", o, split, stop_if_asked, progress.annotated_base);
    save();
  }
  stop_if_asked();
  report.base = *progress.base;
  std::vector<std::string> guard_names = o.guard_lines;
  guard_names.insert(guard_names.end(), o.guard_seg.begin(), o.guard_seg.end());

  // Rounds of self-training: each round's model labels the adaptation
  // frames again (it is sure of more of them) and the next stage starts
  // from it. The time is shared equally.
  const double round_seconds = 60 * o.minutes / o.rounds;
  std::string current = o.base_model;
  for (int round = 1; round <= o.rounds; ++round) {
    const fs::path dir = RoundDir(out, round);
    const std::string pseudo_dir = (dir / "pseudo").string();
    const std::string stage_dir = (dir / "checkpoints").string();
    if (static_cast<int>(progress.rounds.size()) < round) progress.rounds.emplace_back();
    AdaptRoundProgress& p = progress.rounds[round - 1];
    if (!p.labelled) {
      RowPseudoLabelOptions pseudo = o.pseudo;
      pseudo.output_dir = pseudo_dir;
      pseudo.show_progress = o.show_progress;
      const auto teacher = FusedModel::Load(current);
      p.round.pseudo = PseudoLabelRows(*teacher, *OpenFrameRange(OpenFrameSource(o.input), 0, split), pseudo);
      p.labelled = true;
      p.finished = p.round.pseudo.kept < o.min_trusted_frames;  // nothing for a stage to learn
      save();
      stop_if_asked();
    }
    if (p.round.pseudo.kept < o.min_trusted_frames) {
      report.rounds.push_back(p.round);
      if (round == 1)
        report.decision = {false, fmt::format("the base model was sure of the rows in {} of {} adaptation frames "
                                              "(at least {} needed): nothing to learn from",
                                              p.round.pseudo.kept, p.round.pseudo.frames, o.min_trusted_frames)};
      break;
    }
    if (!p.finished) {
      // The same network as the base (and so its speed), whatever the config names.
      FusedTrainConfig training = o.training;
      training.architecture = base_info.architecture;
      training.numangle = base_info.numangle;
      training.numrho = base_info.numrho;
      training.input = base_info.input;
      training.default_line_kind = base_info.default_line_kind;
      training.init_from = current;
      training.output_dir = stage_dir;
      training.seed += static_cast<std::uint64_t>(round - 1);
      training.sources.push_back({"pseudo-rows:" + pseudo_dir + ":train", o.pseudo_weight, ""});
      TrainRun run;
      run.resume = fs::exists(fs::path(stage_dir) / "checkpoint.pt");
      run.stop_after_seconds = std::max(1.0, round_seconds - p.round.train_seconds);  // the round's time left
      run.interrupt = o.interrupt;
      run.show_progress = o.show_progress;
      const auto started = std::chrono::steady_clock::now();
      const TrainSummary trained = TrainFused(training, run);
      p.round.train_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      p.round.iterations = trained.iterations;
      p.round.trained = true;
      p.finished = !trained.interrupted;
      save();
      stop_if_asked();
    }
    report.rounds.push_back(p.round);
    current = (fs::path(stage_dir) / "last.agronav").string();
  }
  // The stage's model, then blends of it with the base, until one is kept.
  std::string annotated_adapted;
  std::vector<std::string> refusals;
  for (size_t i = 0; report.trained() && i < o.blend_shares.size() && !report.decision.keep_adapted; ++i) {
    const double share = o.blend_shares[i];
    std::string model = current, annotated;
    if (share < 1) {
      EnsureWritableDirectory((out / "candidates").string());
      model = (out / "candidates" / (CandidateName(share) + ".agronav")).string();
      BlendFusedModels(o.base_model, current, share, model);
    }
    AdaptCandidate c;
    c.share = share;
    c.measures = MeasureModel(model, CandidateName(share), o, split, stop_if_asked, annotated);
    stop_if_asked();
    c.decision = DecideAdaptation(report.base, c.measures, guard_names, o.max_loss);
    if (i == 0 || c.decision.keep_adapted) annotated_adapted = annotated;
    if (c.decision.keep_adapted) {
      report.decision = c.decision;
      if (share < 1) report.decision.reason += fmt::format(" (the adapted weights blended {:.2f} with the base's)", share);
      report.model = (out / "model.agronav").string();
      fs::copy_file(model, report.model + ".partial", fs::copy_options::overwrite_existing);
      fs::rename(report.model + ".partial", report.model);
    } else {
      refusals.push_back(share == 1 ? c.decision.reason : fmt::format("blended {:.2f}, {}", share, c.decision.reason));
    }
    report.candidates.push_back(c);
  }
  if (report.trained() && !report.decision.keep_adapted)
    report.decision = {false, fmt::format("{}", fmt::join(refusals, "; "))};
  if (!report.decision.keep_adapted && fs::exists(out / "model.agronav")) fs::remove(out / "model.agronav");
  report.card = (out / "model.md").string();
  report.report = (out / "report.html").string();
  WriteAdaptCard(o, guard_names, report, report.card);
  WriteAdaptPage(o, guard_names, report, progress.annotated_base, annotated_adapted, report.report);
  return report;
}

}  // namespace agronav
