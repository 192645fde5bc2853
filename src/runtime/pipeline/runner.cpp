#include "agronav/runner.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>

#include <nlohmann/json.hpp>

#include "agronav/annotate.hpp"
#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/image_io.hpp"
#include "agronav/progress.hpp"
#include "agronav/results.hpp"
#include "agronav/video_writer.hpp"
#include "recent_timings.hpp"
#include "run_report.hpp"
#include "steadiness_meter.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

// annotated/<stem>.jpg, with the frame index added when two inputs share a stem.
std::string PictureName(const std::string& source, long long index, std::map<std::string, int>& used) {
  const std::string stem = fs::path(source).stem().string();
  return used[stem]++ == 0 ? stem + ".jpg" : stem + "_" + std::to_string(index) + ".jpg";
}

nlohmann::json ChangeJson(const ChangeStats& c) {
  return {{"count", c.count}, {"p50", c.p50}, {"p95", c.p95}, {"max", c.max}};
}

void WriteSummary(const RunSummary& s, const std::string& input, const Navigator& navigator, const std::string& dir) {
  nlohmann::json j = {{"input", input},
                      {"method", ToString(navigator.pipeline().options().method)},
                      {"tracking", ToString(navigator.options().tracking)},
                      {"frames", s.frames},
                      {"ok", s.ok},
                      {"no_lane", s.no_lane},
                      {"errors", s.errors},
                      {"dropped_frames", s.dropped},
                      {"no_frame_stops", s.no_frame_stops},
                      {"error_messages", s.error_messages},
                      {"end_note", s.end_note},
                      {"results", s.results_path},
                      {"annotated", s.annotated_path},
                      {"report", s.report_path},
                      {"interrupted_run", s.interrupted_run},
                      {"median_timing_ms",
                       {{"segmentation", s.median.segmentation_ms},
                        {"lines", s.median.lines_ms},
                        {"total", s.median.total_ms}}}};
  if (const auto& d = s.steadiness)
    j["steadiness"] = {{"frames", d->frames},
                       {"follow", d->follow},
                       {"coast", d->coast},
                       {"stop", d->stop},
                       {"state_changes", d->state_changes},
                       {"state_changes_per_100_frames", d->StateChangesPer100Frames()},
                       {"tracked_heading_change_deg", ChangeJson(d->tracked_heading_change_deg)},
                       {"tracked_offset_change", ChangeJson(d->tracked_offset_change)},
                       {"frame_heading_change_deg", ChangeJson(d->frame_heading_change_deg)}};
  WriteTextAtomic((fs::path(dir) / "summary.json").string(), j.dump(2) + "\n");
}

// What a run killed in `dir` (SIGKILL, a power cut) leaves: the records and
// the video as partial files, and the pictures written so far.
struct Leftovers {
  fs::path results, video, pictures;
};

Leftovers LeftoversIn(const fs::path& dir) {
  Leftovers l;
  if (fs::exists(dir / "results.jsonl.partial")) l.results = dir / "results.jsonl.partial";
  for (const char* video : {"annotated.avi", "annotated.mp4"})  // .mp4: the log of earlier versions
    if (fs::exists(AtomicVideoWriter::PartialPath((dir / video).string())))
      l.video = AtomicVideoWriter::PartialPath((dir / video).string());
  if (!l.results.empty() && fs::is_directory(dir / "annotated")) l.pictures = dir / "annotated";
  return l;
}

// Moves the leftovers of a killed run into dir/interrupted-<UTC time>/ under
// their final names (results.jsonl, annotated.avi, annotated/), so that they
// are kept and the new run never mixes with them; a half-written picture is
// dropped. Returns that folder, or "" when there was nothing.
std::string SetAsideInterruptedRun(const fs::path& dir) {
  const Leftovers l = LeftoversIn(dir);
  if (l.results.empty() && l.video.empty()) return "";
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  fs::path aside = dir / (std::string("interrupted-") + stamp);
  for (int n = 2; fs::exists(aside); ++n) aside = dir / (std::string("interrupted-") + stamp + "-" + std::to_string(n));
  std::error_code ec;
  fs::create_directories(aside, ec);
  auto move = [&](const fs::path& from, const std::string& name) {
    if (from.empty()) return;
    fs::rename(from, aside / name, ec);
    if (ec) throw OutputError(from.string() + ": cannot move the leftover of an interrupted run to " + aside.string() +
                              " (" + ec.message() + ")");
  };
  move(l.results, "results.jsonl");
  if (!l.video.empty()) move(l.video, "annotated" + l.video.extension().string());
  move(l.pictures, "annotated");
  for (const auto& entry : fs::directory_iterator(aside / "annotated", ec))
    if (entry.path().extension() == ".partial") fs::remove(entry.path(), ec);
  return aside.string();
}

// The run over the sources that `open` gives: one, or options.repeat in turn.
RunSummary RunOver(const std::function<std::unique_ptr<FrameSource>()>& open, const std::string& input,
                   Navigator& navigator, const RunOptions& options) {
  if (options.repeat < 1) throw ConfigError("repeat = " + std::to_string(options.repeat) + ": must be >= 1");
  EnsureWritableDirectory(options.output_dir);
  std::unique_ptr<FrameSource> source = open();
  if (options.repeat > 1 && source->IsLive())
    throw ConfigError(input + ": a camera cannot be read again (repeat is for files and videos)");
  const fs::path dir(options.output_dir);
  RunSummary summary;
  summary.interrupted_run = SetAsideInterruptedRun(dir);
  summary.results_path = (dir / "results.jsonl").string();
  PartialTextFile results(summary.results_path);

  std::unique_ptr<AtomicVideoWriter> video;
  const fs::path pictures = dir / "annotated";
  if (options.write_annotated) {
    if (source->IsStream()) video = std::make_unique<AtomicVideoWriter>((dir / "annotated.avi").string(), source->Fps());
    else EnsureWritableDirectory(pictures.string());
  }
  std::map<std::string, int> used_names;
  RecentTimings timings(kTimedFrames);

  long long total = source->Total() < 0 ? -1 : source->Total() * options.repeat;
  if (options.max_frames >= 0 && (total < 0 || total > options.max_frames)) total = options.max_frames;
  const auto bar = MakeProgressBar(options.show_progress, "frames", total);
  const bool stills = !source->IsStream() && navigator.options().tracking == Tracking::kAuto;
  // Live cameras are timed by their capture clock (stale frames dropped),
  // videos by their frame rate, files by files_fps.
  const double period = 1.0 / (source->Fps() > 0 ? source->Fps() : options.files_fps);
  const auto start = std::chrono::steady_clock::now();
  RunReport report(!stills && navigator.tracking());
  SteadinessMeter steadiness(kTimedFrames);

  // The navigator's clock must move forward; a live camera's capture times
  // and the wall clock of its silences come from two sources.
  double last_time = -1;
  auto next_time = [&](double t) { return last_time = std::max(t, last_time + 1e-6); };
  FrameItem item;
  // A repeated input's frames are numbered on: index_offset counts those of
  // the passes before.
  long long index_offset = 0, pass_items = 0;
  int passes = 1;
  while ((options.max_frames < 0 || summary.frames < options.max_frames) && !(options.stop && *options.stop)) {
    // A live camera: the newest frame, or a stop when none comes in time.
    const FrameSource::Wait wait = source->NextWithin(item, navigator.options().stops.no_frames_s);
    if (wait == FrameSource::Wait::kEnd) {
      if (passes == options.repeat || pass_items == 0) break;
      source = open();
      ++passes;
      index_offset += pass_items;
      pass_items = 0;
      continue;
    }
    if (wait == FrameSource::Wait::kTimeout) {
      const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++summary.no_frame_stops;
      const NavState missing = navigator.Missing(next_time(now));
      results.WriteLine(ResultRecordJson(input, -1, missing));
      report.AddMissing(missing);
      steadiness.Add(missing);
      continue;
    }
    ++summary.frames;
    ++pass_items;
    item.index += index_offset;
    if (!item.error.empty()) {
      ++summary.errors;
      if (summary.error_messages.size() < kMaxErrorMessages) summary.error_messages.push_back(item.error);
      results.WriteLine(ErrorRecordJson(item.source, item.index, item.error));
    } else {
      const double timestamp = item.capture_s >= 0 ? item.capture_s : item.index * period;
      const NavState state = stills ? navigator.Still(item.bgr) : navigator.Update(item.bgr, next_time(timestamp));
      const FrameResult& result = state.frame;
      (result.lane.status == LaneStatus::kOk ? summary.ok : summary.no_lane) += 1;
      timings.Add(result.timing);
      if (!stills) steadiness.Add(state);
      results.WriteLine(ResultRecordJson(item.source, item.index, state));
      const bool report_picture = report.WantsPicture(state);
      cv::Mat picture;
      if (options.write_annotated || report_picture) picture = DrawState(state);
      if (options.write_annotated) {
        if (video) video->Write(picture);
        else WriteImageAtomic((pictures / PictureName(item.source, item.index, used_names)).string(), picture);
      }
      report.AddFrame(item.source, item.index, state, report_picture ? picture : cv::Mat());
    }
    if (bar) bar->Update(summary.frames, std::to_string(summary.ok) + " lanes");
  }
  if (bar) bar->Finish();

  summary.end_note = source->EndNote();
  summary.dropped = source->Dropped();
  results.Commit();
  if (video && video->Commit()) summary.annotated_path = video->path();
  else if (options.write_annotated && !video) summary.annotated_path = pictures.string();
  summary.median = timings.Medians();
  if (!stills) summary.steadiness = steadiness.Result();
  summary.report_path = (dir / "report.html").string();
  report.Write(summary.report_path, summary, input, navigator);
  WriteSummary(summary, input, navigator, options.output_dir);
  return summary;
}

}  // namespace

RunSummary RunNavigator(const std::string& input, Navigator& navigator, const RunOptions& options) {
  return RunOver([&] { return OpenFrameSource(input); }, input, navigator, options);
}

RunSummary RunNavigator(std::unique_ptr<FrameSource> source, const std::string& input, Navigator& navigator,
                        const RunOptions& options) {
  if (options.repeat != 1)
    throw ConfigError("repeat = " + std::to_string(options.repeat) + ": an open source is read once (give its path)");
  return RunOver([&] { return std::move(source); }, input, navigator, options);
}

}  // namespace agronav
