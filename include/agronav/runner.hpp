// Runs the navigator over an input (image, directory, video, camera) and
// writes, in the output directory:
//   results.jsonl      one record per frame (see results.hpp)
//   annotated/<name>.jpg, or annotated.avi for a stream (Motion JPEG: it
//                      plays up to its last frames after a kill)
//   summary.json       counts, skipped items with reasons, median timings
//   report.html        a page of it all: offset, heading and state over time,
//                      key frames (html_report.hpp)
// Every file appears only when complete (written as *.partial, then renamed).
// A run killed in the middle leaves results.jsonl.partial (whole lines, one
// per frame processed) and .annotated.partial.avi; the next run into the
// directory moves them, under their final names, into interrupted-<UTC time>/.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agronav/frame_source.hpp"
#include "agronav/navigator.hpp"

namespace agronav {

struct RunOptions {
  std::string output_dir = "agronav-out";
  bool write_annotated = true;
  long long max_frames = -1;  // stop after this many frames (-1: all)
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT) to end a camera run cleanly
  bool show_progress = true;
  // The frame rate that times a sequence of image files when tracking is on
  // (videos carry their own; camera frames are timed as they arrive).
  double files_fps = 10;
  // Reads a file or video input this many times over, the frames numbered
  // (and timed) on: a long run from a short input (scripts/soak.sh). Not
  // for cameras.
  int repeat = 1;
};

// Nearest-rank percentiles (the value at rank ceil(p n) of the n sorted) of
// changes between consecutive frames; count 0 where no two consecutive
// frames had the value.
struct ChangeStats {
  long long count = 0;
  double p50 = 0, p95 = 0, max = 0;
};

// How steady a drive over time was, as a controller and an operator feel
// it: frames per drive state, how often the state flips, and how much the
// steering moves from one frame to the next. Over the last kTimedFrames
// frames of a longer run.
struct DriveSteadiness {
  long long frames = 0;
  long long follow = 0, coast = 0, stop = 0;  // frames in each drive state
  long long state_changes = 0;                // frames whose drive state differs from the frame's before
  ChangeStats tracked_heading_change_deg;     // the tracked steering's heading
  ChangeStats tracked_offset_change;          // its offset (a share of the image width)
  ChangeStats frame_heading_change_deg;       // each frame's own lane's heading

  double StateChangesPer100Frames() const { return frames > 0 ? 100.0 * state_changes / frames : 0; }
};

struct RunSummary {
  long long frames = 0;   // items seen
  long long ok = 0;       // lane found
  long long no_lane = 0;  // processed, no lane
  long long errors = 0;   // could not be read or processed
  long long dropped = 0;  // live camera frames replaced by newer ones before they could be processed
  long long no_frame_stops = 0;  // times a live camera gave no frame for stops.no_frames_s (a "no frames" record each)
  std::vector<std::string> error_messages;  // the first kMaxErrorMessages (errors counts them all)
  std::string end_note;
  std::string results_path;
  std::string annotated_path;  // directory of pictures or the video file
  std::string report_path;
  std::string interrupted_run;  // where the leftovers of a killed run were set aside ("" if none)
  // Over the last kTimedFrames frames (all of a shorter run): an endless
  // camera run keeps no more.
  StageTiming median;
  // Runs over time (a video, a camera, files with tracking on); not stills.
  std::optional<DriveSteadiness> steadiness;

  long long processed() const { return ok + no_lane; }
};

// What a run keeps of an endless input: memory stays flat.
inline constexpr size_t kMaxErrorMessages = 100;
inline constexpr size_t kTimedFrames = 100000;

// Each frame goes through navigator.Update with its timestamp; with tracking
// auto, the images of a file or directory go through Still, each on its own.
// Throws InputError when the input cannot be opened and OutputError when the
// output cannot be written; bad items inside the input are counted instead.
RunSummary RunNavigator(const std::string& input, Navigator& navigator, const RunOptions& options);
// The same over a source already open (`input` names it in the summary);
// options.repeat must be 1 (ConfigError otherwise).
RunSummary RunNavigator(std::unique_ptr<FrameSource> source, const std::string& input, Navigator& navigator,
                        const RunOptions& options);

}  // namespace agronav
