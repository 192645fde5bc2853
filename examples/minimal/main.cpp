// The smallest agronav program: the default (fused) model steering from a
// video, one line per frame. Build against an installed agronav:
//   cmake -S examples/minimal -B build-minimal -DCMAKE_PREFIX_PATH=/usr/local && cmake --build build-minimal
//   build-minimal/agronav_minimal field.mp4 [model.agronav]
#include <cstdio>

#include <agronav/error.hpp>
#include <agronav/frame_source.hpp>
#include <agronav/pipeline.hpp>
#include <agronav/process.hpp>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s VIDEO [MODEL]  (MODEL: default $AGRONAV_MODEL or the installed one)\n", argv[0]);
    return 2;
  }
  try {
    agronav::SetUpProcess({});
    agronav::PipelineOptions options;  // method fused: one network, segmentation and lines
    if (argc == 3) options.model = argv[2];
    const agronav::Pipeline pipeline(options);
    const auto frames = agronav::OpenFrameSource(argv[1]);
    for (agronav::FrameItem item; frames->Next(item);) {
      if (!item.error.empty()) continue;
      const agronav::FrameResult r = pipeline.Process(item.bgr);
      if (r.lane.steering)
        std::printf("%lld offset %+.3f heading %+.1f deg\n", item.index, r.lane.steering->offset, r.lane.steering->heading_deg);
      else
        std::printf("%lld no lane: %s\n", item.index, r.lane.reason.c_str());
    }
  } catch (const agronav::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
