// Reading frames safely and writing outputs atomically.
#pragma once

#include <fstream>
#include <string>

#include <opencv2/core.hpp>

namespace agronav {

struct ImageReadOptions {
  // Larger images are refused (a decompression bomb or a wrong file).
  long long max_pixels = 100LL * 1000 * 1000;
};

// Reads an image file as 8-bit BGR. Grayscale, RGBA and 16-bit images are
// converted. Missing, empty, truncated, non-image and oversized files throw
// InputError naming the file and the problem.
cv::Mat ReadImage(const std::string& path, const ImageReadOptions& options = {});

// Reads a label image of class indices as stored: it must be 8-bit and
// single-channel; anything else throws InputError naming the file.
cv::Mat ReadLabelImage(const std::string& path);

// Converts any 1-, 3- or 4-channel 8- or 16-bit image to 8-bit BGR; `what`
// names the source in the error message.
cv::Mat ToBgr8(const cv::Mat& image, const std::string& what);

// Whether the file name has an image extension OpenCV reads.
bool HasImageExtension(const std::string& path);

// Writes to "<path>.partial" and renames over `path`, so that a reader never
// sees a half-written file. Throws OutputError.
void WriteImageAtomic(const std::string& path, const cv::Mat& image);
void WriteTextAtomic(const std::string& path, const std::string& text);

// Renames a finished partial file onto `path`, the last step of every
// atomic write. Throws OutputError.
void CommitPartial(const std::string& partial, const std::string& path);

// A text file written line by line as "<path>.partial" (flushed each line)
// and renamed onto `path` by Commit; removed if never committed. Throws
// OutputError when it cannot be written.
class PartialTextFile {
 public:
  explicit PartialTextFile(std::string path);
  ~PartialTextFile();
  PartialTextFile(const PartialTextFile&) = delete;
  PartialTextFile& operator=(const PartialTextFile&) = delete;
  void WriteLine(const std::string& line);
  void Commit();

 private:
  std::string path_;
  std::string partial_;
  std::ofstream out_;
  bool committed_ = false;
};

// Throws OutputError unless `dir` exists (it is created) and is writable.
void EnsureWritableDirectory(const std::string& dir);

}  // namespace agronav
