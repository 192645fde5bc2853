#include <cmath>
#include <filesystem>

#include <opencv2/videoio.hpp>

#include "agronav/error.hpp"
#include "agronav/synth.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace fs = std::filesystem;

DemoInputs WriteDemoInputs(const std::string& dir, int frames, ImageSize size) {
  EnsureWritableDirectory(dir);
  DemoInputs inputs{(fs::path(dir) / "field.png").string(), (fs::path(dir) / "field.mp4").string()};
  FieldScene scene;
  scene.size = size;
  scene.seed = 7;
  scene.camera.pitch_deg = 14;  // the horizon and sky in view, as from a tractor cab

  const std::string partial = (fs::path(dir) / ".field.partial.mp4").string();
  cv::VideoWriter writer(partial, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10.0, cv::Size(size.width, size.height));
  if (!writer.isOpened()) throw OutputError(inputs.video + ": cannot open video writer (mp4v)");
  for (int i = 0; i < frames; ++i) {
    // Half a metre per second at 10 fps, drifting 8 cm and turning 5 degrees.
    const double phase = 6.283185307179586 * i / std::max(1, frames);
    scene.camera.forward_m = 0.05 * i;
    scene.camera.lateral_offset_m = 0.08 * std::sin(phase);
    scene.camera.yaw_deg = 5.0 * std::sin(phase + 1.0);
    const RenderedField field = RenderFieldScene(scene);
    if (i == 0) WriteImageAtomic(inputs.image, field.image);
    writer.write(field.image);
  }
  writer.release();
  std::error_code ec;
  fs::rename(partial, inputs.video, ec);
  if (ec) throw OutputError(inputs.video + ": cannot rename from " + partial + " (" + ec.message() + ")");
  return inputs;
}

}  // namespace agronav
