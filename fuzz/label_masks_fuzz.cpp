// Label masks as each data set format decodes them: Agroscapes class
// indices or palette colours, CWFID / Peanut / CVAT colour masks,
// perspective-veg grey masks, CRDLD row masks. One tiny data set per format
// whose only label file is the input; its image is a valid picture.
#include <opencv2/imgcodecs.hpp>

#include "agronav/tools/datasets.hpp"
#include "fuzz_support.hpp"

namespace {
using namespace agronav;

struct Format {
  const char* kind;
  const char* image;  // paths inside the set's folder
  const char* label;
  bool lines;  // a line data set (CRDLD), else segmentation
};

const Format kFormats[] = {
    {"agroscapes", "images/x.png", "labels/x.png", false},
    {"cwfid", "images/001_image.png", "annotations/001_annotation.png", false},
    {"peanut", "images/x.png", "labels/x.png", false},
    {"perspective-veg", "x.jpg", "x.png", false},
    {"cvat", "JPEGImages/x.jpg", "SegmentationClass/x.png", false},
    {"crdld", "image/x.jpg", "label/x.jpg", true},
};
constexpr std::size_t kCount = sizeof(kFormats) / sizeof(kFormats[0]);

// The folder of format f, made once with its picture (and CVAT's labelmap).
std::string SetFolder(std::size_t f) {
  static std::string made[kCount];
  if (made[f].empty()) {
    const std::string folder = std::string("set-") + kFormats[f].kind;
    const cv::Mat picture(24, 32, CV_8UC3, cv::Scalar(40, 120, 60));
    std::vector<unsigned char> bytes;
    cv::imencode(std::filesystem::path(kFormats[f].image).extension().string(), picture, bytes);
    fuzz::WriteScratch(folder + "/" + kFormats[f].image, bytes.data(), bytes.size());
    const std::string labelmap = "background:0,0,0::\ncrop:0,255,0::\nweed:250,50,83::\n";
    fuzz::WriteScratch(folder + "/labelmap.txt", reinterpret_cast<const std::uint8_t*>(labelmap.data()), labelmap.size());
    made[f] = fuzz::ScratchDir() + "/" + folder;
  }
  return made[f];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t f = data[0] % kCount;
  const std::string folder = SetFolder(f);
  fuzz::WriteScratch(folder.substr(fuzz::ScratchDir().size() + 1) + "/" + kFormats[f].label, data + 1, size - 1);
  const DatasetSpec spec{kFormats[f].kind, folder, ""};
  fuzz::ExpectOnlyAgronavErrors([&] {
    if (kFormats[f].lines) {
      const auto set = OpenLineDataset(spec);
      if (set->size() > 0) set->Get(0);
    } else {
      const auto set = OpenSegDataset(spec);
      if (set->size() > 0) set->Get(0);
    }
  });
  return 0;
}
