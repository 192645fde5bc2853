#include "agronav/progress.hpp"

#include <unistd.h>

#include <cmath>

#include <fmt/format.h>

namespace agronav {
namespace {

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long long s = std::llround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

}  // namespace

ProgressBar::ProgressBar(std::string label, long long total, std::FILE* out, long long resumed_from)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      terminal_(isatty(fileno(out)) != 0),
      resumed_from_(resumed_from),
      done_(resumed_from),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

std::string ProgressBar::Render(const std::string& label, long long done, long long total, double seconds,
                                const std::string& note, int bar_width, long long resumed_from) {
  const double rate = seconds > 0 ? (done - resumed_from) / seconds : 0.0;
  std::string line = label + "  ";
  if (total >= 0) {
    const double fraction = total > 0 ? std::min(1.0, static_cast<double>(done) / total) : 1.0;
    const int filled = static_cast<int>(fraction * bar_width);
    std::string bar(bar_width, ' ');
    for (int i = 0; i < filled; ++i) bar[i] = '=';
    if (filled < bar_width) bar[filled] = '>';
    const double eta = rate > 0 ? (total - done) / rate : NAN;
    line += fmt::format("{}/{} [{}] {:5.1f} it/s  ETA {}", done, total, bar, rate, Clock(eta));
  } else {
    line += fmt::format("{} {:5.1f} it/s  elapsed {}", done, rate, Clock(seconds));
  }
  if (!note.empty()) line += "  " + note;
  return line;
}

void ProgressBar::Update(long long done, const std::string& note) {
  done_ = done;
  note_ = note;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since >= (terminal_ ? 0.1 : 5.0)) {
    last_print_ = now;
    Print(false);
  }
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  Print(true);
}

void ProgressBar::Print(bool final) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = Render(label_, done_, total_, seconds, note_, 30, resumed_from_);
  if (terminal_) std::fprintf(out_, "\r%s\033[K%s", line.c_str(), final ? "\n" : "");
  else std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

std::unique_ptr<ProgressBar> MakeProgressBar(bool enabled, std::string label, long long total,
                                             long long resumed_from) {
  return enabled ? std::make_unique<ProgressBar>(std::move(label), total, stderr, resumed_from) : nullptr;
}

}  // namespace agronav
