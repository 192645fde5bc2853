#include <cmath>
#include <filesystem>

#include "agronav/image_io.hpp"
#include "agronav/tools/synth.hpp"
#include "agronav/video_writer.hpp"

namespace agronav {
namespace fs = std::filesystem;

DemoInputs WriteDemoInputs(const std::string& dir, int frames, ImageSize size) {
  EnsureWritableDirectory(dir);
  DemoInputs inputs{(fs::path(dir) / "field.png").string(), (fs::path(dir) / "field.mp4").string()};
  FieldScene scene;
  scene.size = size;
  scene.seed = 7;
  scene.camera.pitch_deg = 14;  // the horizon and sky in view, as from a tractor cab

  AtomicVideoWriter writer(inputs.video, 10.0);
  for (int i = 0; i < frames; ++i) {
    // Half a metre per second at 10 fps, drifting 8 cm and turning 5 degrees.
    const double phase = 6.283185307179586 * i / std::max(1, frames);
    scene.camera.forward_m = 0.05 * i;
    scene.camera.lateral_offset_m = 0.08 * std::sin(phase);
    scene.camera.yaw_deg = 5.0 * std::sin(phase + 1.0);
    const RenderedField field = RenderFieldScene(scene);
    if (i == 0) WriteImageAtomic(inputs.image, field.image);
    writer.Write(field.image);
  }
  writer.Commit();
  return inputs;
}

}  // namespace agronav
