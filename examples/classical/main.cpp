// The classical method on agronav::core alone (no torch in the process):
// excess-green vegetation, crop rows voted on it, the lane they bound.
// Build against an installed agronav with pkg-config:
//   g++ -O2 examples/classical/main.cpp $(pkg-config --cflags --libs agronav-core) -o agronav_classical
//   ./agronav_classical field.mp4
#include <cstdio>

#include <agronav/classes.hpp>
#include <agronav/classical.hpp>
#include <agronav/error.hpp>
#include <agronav/frame_source.hpp>
#include <agronav/lane.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s INPUT  (a video, an image or a directory of images)\n", argv[0]);
    return 2;
  }
  try {
    const auto frames = agronav::OpenFrameSource(argv[1]);
    for (agronav::FrameItem item; frames->Next(item);) {
      if (!item.error.empty()) continue;
      const cv::Mat vegetation = agronav::SegmentExcessGreen(item.bgr, {}) == agronav::adaptation::kVegetation;
      const auto rows = agronav::DetectCropRows(vegetation, {});
      const agronav::LaneEstimate lane = agronav::EstimateLane(rows, {item.bgr.cols, item.bgr.rows}, {});
      if (lane.steering)
        std::printf("%lld offset %+.3f heading %+.1f deg\n", item.index, lane.steering->offset, lane.steering->heading_deg);
      else
        std::printf("%lld no lane: %s\n", item.index, lane.reason.c_str());
    }
  } catch (const agronav::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
