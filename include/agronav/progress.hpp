// Progress of long work: a bar with count, rate and ETA on a terminal, plain
// log lines (at most one every few seconds) otherwise.
#pragma once

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace agronav {

// Not thread-safe: updated by the thread that runs the work.
class ProgressBar {
 public:
  // total < 0: unknown (a camera or a video without a frame count).
  // resumed_from: items done by an earlier run (a resumed training): they
  // count in the bar, not in the rate.
  ProgressBar(std::string label, long long total, std::FILE* out = stderr, long long resumed_from = 0);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Records `done` items in all; `note` is shown after the rate (e.g. a loss).
  void Update(long long done, const std::string& note = "");
  // Prints the final line once.
  void Finish();

  // One rendered line, for tests: "label  12/40 [====>    ]  3.1 it/s  ETA 00:09";
  // the rate is that of the items after resumed_from, over `seconds`.
  static std::string Render(const std::string& label, long long done, long long total, double seconds,
                            const std::string& note, int bar_width, long long resumed_from = 0);

 private:
  void Print(bool final);

  std::string label_;
  long long total_;
  std::FILE* out_;
  bool terminal_;
  bool finished_ = false;
  long long resumed_from_;
  long long done_;
  std::string note_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

// A bar when `enabled`, else nothing (callers test the pointer).
std::unique_ptr<ProgressBar> MakeProgressBar(bool enabled, std::string label, long long total,
                                             long long resumed_from = 0);

}  // namespace agronav
