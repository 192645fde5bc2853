#include "agronav/image_io.hpp"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string Encoded(const cv::Mat& image, const std::string& ext) {
  std::vector<unsigned char> bytes;
  cv::imencode(ext, image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat Gradient(int type) {
  cv::Mat image(24, 32, type);
  cv::randu(image, 0, type == CV_16UC1 ? 65535 : 255);
  return image;
}

// Expects InputError whose message names the file and contains `problem`.
void ExpectInputError(const std::string& path, const std::string& problem, const ImageReadOptions& options = {}) {
  try {
    ReadImage(path, options);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr(problem));
  }
}

TEST(ReadImage, BadFilesAreNamedWithTheProblem) {
  const std::string dir = test::ScratchDir();
  ExpectInputError(dir + "/missing.jpg", "no such file");
  ExpectInputError(WriteBytes(dir + "/empty.jpg", ""), "empty file");
  ExpectInputError(WriteBytes(dir + "/text.png", "this is not an image"), "not an image");
  ExpectInputError(dir, "is a directory");

  const std::string jpeg = Encoded(Gradient(CV_8UC3), ".jpg");
  ExpectInputError(WriteBytes(dir + "/cut.jpg", jpeg.substr(0, jpeg.size() / 2)), "truncated JPEG");
  const std::string png = Encoded(Gradient(CV_8UC3), ".png");
  ExpectInputError(WriteBytes(dir + "/cut.png", png.substr(0, png.size() - 20)), "truncated PNG");

  WriteBytes(dir + "/big.png", png);
  ImageReadOptions small;
  small.max_pixels = 100;
  ExpectInputError(dir + "/big.png", "too large", small);
}

TEST(ReadImage, ConvertsEveryLayoutToEightBitBgr) {
  const std::string dir = test::ScratchDir();
  const cv::Mat gray = Gradient(CV_8UC1);
  const cv::Mat rgba = Gradient(CV_8UC4);
  const cv::Mat deep = Gradient(CV_16UC1);
  cv::imwrite(dir + "/gray.png", gray);
  cv::imwrite(dir + "/rgba.png", rgba);
  cv::imwrite(dir + "/deep.png", deep);
  WriteBytes(dir + "/padded.jpg", Encoded(Gradient(CV_8UC3), ".jpg") + std::string(100, '\0'));

  for (const char* name : {"gray.png", "rgba.png", "deep.png", "padded.jpg"}) {
    const cv::Mat image = ReadImage(dir + "/" + name);
    EXPECT_EQ(image.type(), CV_8UC3) << name;
    EXPECT_EQ(image.size(), cv::Size(32, 24)) << name;
  }
  EXPECT_EQ(ReadImage(dir + "/gray.png").at<cv::Vec3b>(3, 4)[1], gray.at<std::uint8_t>(3, 4));
  EXPECT_EQ(ReadImage(dir + "/deep.png").at<cv::Vec3b>(5, 6)[0], std::lround(deep.at<std::uint16_t>(5, 6) / 257.0));
  EXPECT_EQ(ReadImage(dir + "/rgba.png").at<cv::Vec3b>(1, 2), cv::Vec3b(rgba.at<cv::Vec4b>(1, 2)[0],
                                                                         rgba.at<cv::Vec4b>(1, 2)[1],
                                                                         rgba.at<cv::Vec4b>(1, 2)[2]));
}

TEST(WriteAtomic, LeavesNoPartialFileAndReplacesOldContent) {
  const std::string dir = test::ScratchDir();
  WriteTextAtomic(dir + "/a.txt", "first");
  WriteTextAtomic(dir + "/a.txt", "second");
  std::ifstream in(dir + "/a.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "second");
  EXPECT_FALSE(fs::exists(dir + "/a.txt.partial"));

  WriteImageAtomic(dir + "/b.png", Gradient(CV_8UC3));
  EXPECT_EQ(ReadImage(dir + "/b.png").size(), cv::Size(32, 24));
  EXPECT_THROW(WriteTextAtomic(dir + "/no/such/dir/c.txt", "x"), OutputError);
}

TEST(EnsureWritableDirectory, CreatesOrRefuses) {
  const std::string dir = test::ScratchDir();
  EnsureWritableDirectory(dir + "/new/nested");
  EXPECT_TRUE(fs::is_directory(dir + "/new/nested"));
  WriteBytes(dir + "/file", "x");
  EXPECT_THROW(EnsureWritableDirectory(dir + "/file/sub"), OutputError);
  if (geteuid() != 0) {  // root writes everywhere, so only a user sees permissions refuse
    fs::create_directories(dir + "/locked");
    fs::permissions(dir + "/locked", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(EnsureWritableDirectory(dir + "/locked"), OutputError);
    fs::permissions(dir + "/locked", fs::perms::owner_all);
  }
}

}  // namespace
}  // namespace agronav
