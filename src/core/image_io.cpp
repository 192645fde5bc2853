#include "agronav/image_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

std::vector<unsigned char> ReadBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw InputError(path + ": empty file");
  return bytes;
}

bool StartsWith(const std::vector<unsigned char>& b, std::initializer_list<unsigned char> magic) {
  return b.size() >= magic.size() && std::equal(magic.begin(), magic.end(), b.begin());
}

// Whether `marker` occurs in the last `tail` bytes.
bool EndsNear(const std::vector<unsigned char>& b, std::initializer_list<unsigned char> marker, size_t tail) {
  const auto from = b.size() > tail ? b.end() - static_cast<long>(tail) : b.begin();
  return std::search(from, b.end(), marker.begin(), marker.end()) != b.end();
}

// libjpeg and libpng decode truncated files with only a warning, filling the
// missing part with grey; so check that the file's end marker is there
// (allowing the trailing padding some cameras append).
void CheckComplete(const std::vector<unsigned char>& b, const std::string& path) {
  if (StartsWith(b, {0xFF, 0xD8}) && !EndsNear(b, {0xFF, 0xD9}, 4096))
    throw InputError(path + ": truncated JPEG (no end-of-image marker)");
  if (StartsWith(b, {0x89, 'P', 'N', 'G'}) && !EndsNear(b, {'I', 'E', 'N', 'D'}, 64))
    throw InputError(path + ": truncated PNG (no IEND chunk)");
}

}  // namespace

bool HasImageExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* kExtensions[] = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

cv::Mat ToBgr8(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw InputError(what + ": empty image");
  cv::Mat eight;
  switch (image.depth()) {
    case CV_8U: eight = image; break;
    case CV_16U: image.convertTo(eight, CV_8U, 1.0 / 257); break;
    case CV_32F: image.convertTo(eight, CV_8U, 255.0); break;
    default: throw InputError(what + ": unsupported pixel depth (expected 8- or 16-bit)");
  }
  cv::Mat bgr;
  switch (eight.channels()) {
    case 1: cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR); break;
    case 3: bgr = eight; break;
    case 4: cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR); break;
    default: throw InputError(what + ": unsupported channel count " + std::to_string(eight.channels()));
  }
  return bgr;
}

cv::Mat ReadImage(const std::string& path, const ImageReadOptions& options) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  CheckComplete(bytes, path);
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.msg + ")");
  }
  if (image.empty()) throw InputError(path + ": not an image OpenCV can decode");
  if (static_cast<long long>(image.total()) > options.max_pixels)
    throw InputError(path + ": image too large (" + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " exceeds " + std::to_string(options.max_pixels) + " pixels)");
  return ToBgr8(image, path);
}

cv::Mat ReadLabelImage(const std::string& path) {
  const std::vector<unsigned char> bytes = ReadBytes(path);
  CheckComplete(bytes, path);
  const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(path + ": cannot decode label image");
  if (image.depth() != CV_8U || image.channels() != 1)
    throw InputError(path + ": expected an 8-bit single-channel image of class indices, got " +
                     std::to_string(image.channels()) + " channel(s) of " + (image.depth() == CV_8U ? "8" : "16") +
                     " bits");
  return image;
}

void WriteImageAtomic(const std::string& path, const cv::Mat& image) {
  const std::string ext = fs::path(path).extension().string();
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(ext, image, bytes)) throw OutputError(path + ": cannot encode image as " + ext);
  } catch (const cv::Exception& e) {
    throw OutputError(path + ": cannot encode image (" + e.msg + ")");
  }
  WriteTextAtomic(path, std::string(bytes.begin(), bytes.end()));
}

void WriteTextAtomic(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(partial, ec);
      throw OutputError(path + ": write failed (disk full?)");
    }
  }
  CommitPartial(partial, path);
}

void CommitPartial(const std::string& partial, const std::string& path) {
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw OutputError(path + ": cannot rename from " + partial + " (" + ec.message() + ")");
}

PartialTextFile::PartialTextFile(std::string path)
    : path_(std::move(path)), partial_(path_ + ".partial"), out_(partial_) {
  if (!out_) throw OutputError(path_ + ": cannot write");
}

PartialTextFile::~PartialTextFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

void PartialTextFile::WriteLine(const std::string& line) {
  // The line and its newline in one piece, flushed at once: one write() to
  // the file, so that a kill leaves whole lines only.
  const std::string whole = line + '\n';
  out_.write(whole.data(), static_cast<std::streamsize>(whole.size()));
  out_.flush();
  if (!out_) throw OutputError(path_ + ": write failed (disk full?)");
}

void PartialTextFile::Commit() {
  out_.close();
  CommitPartial(partial_, path_);
  committed_ = true;
}

void EnsureWritableDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw OutputError(dir + ": cannot create output directory (" + ec.message() + ")");
  const fs::path probe = fs::path(dir) / ".agronav-write-test";
  {
    std::ofstream out(probe);
    if (!out) throw OutputError(dir + ": output directory is not writable");
  }
  fs::remove(probe, ec);
}

}  // namespace agronav
