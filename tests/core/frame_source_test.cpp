#include "agronav/frame_source.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

TEST(NaturalLess, OrdersDigitRunsByValue) {
  std::vector<std::string> names = {"10.jpg", "2.jpg", "1.jpg", "a10b", "a9b", "007.png", "b.jpg"};
  std::sort(names.begin(), names.end(), NaturalLess);
  EXPECT_EQ(names, (std::vector<std::string>{"1.jpg", "2.jpg", "007.png", "10.jpg", "a9b", "a10b", "b.jpg"}));
}

TEST(OpenFrameSource, DirectorySkipsBadItemsAndKeepsOrder) {
  const std::string dir = test::ScratchDir();
  cv::imwrite(dir + "/10.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(dir + "/2.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)));
  std::ofstream(dir + "/5.jpg") << "not a jpeg";
  std::ofstream(dir + "/notes.txt") << "ignored";
  auto source = OpenFrameSource(dir);
  EXPECT_EQ(source->Total(), 3);
  EXPECT_FALSE(source->IsStream());
  FrameItem item;
  std::vector<std::string> order, errors;
  while (source->Next(item)) {
    order.push_back(std::filesystem::path(item.source).filename().string());
    if (!item.error.empty()) errors.push_back(item.error);
    else EXPECT_EQ(item.bgr.type(), CV_8UC3);
  }
  EXPECT_EQ(order, (std::vector<std::string>{"2.png", "5.jpg", "10.png"}));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_THAT(errors[0], HasSubstr("5.jpg"));
}

TEST(OpenFrameRange, GivesThePartOfADriveAtItsPositions) {
  const std::string dir = test::ScratchDir();
  for (int i = 0; i < 6; ++i) cv::imwrite(dir + "/" + std::to_string(i) + ".png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(i)));
  auto part = OpenFrameRange(OpenFrameSource(dir), 2, 5);
  EXPECT_EQ(part->Total(), 3);
  FrameItem item;
  std::vector<long long> indices;
  while (part->Next(item)) {
    indices.push_back(item.index);
    EXPECT_EQ(item.bgr.at<cv::Vec3b>(0, 0)[0], item.index);
  }
  EXPECT_EQ(indices, (std::vector<long long>{2, 3, 4}));
  auto rest = OpenFrameRange(OpenFrameSource(dir), 4, -1);
  EXPECT_EQ(rest->Total(), 2);
  EXPECT_EQ(OpenFrameRange(OpenFrameSource(dir), 9, -1)->Total(), 0);
  EXPECT_FALSE(OpenFrameRange(OpenFrameSource(dir), 9, -1)->Next(item));
  EXPECT_THROW(OpenFrameRange(OpenFrameSource(dir), 3, 2), ConfigError);
  EXPECT_THROW(OpenFrameRange(OpenFrameSource(dir), -1, 2), ConfigError);
}

TEST(OpenFrameSource, InputsThatCannotBeOpenedThrow) {
  const std::string dir = test::ScratchDir();
  EXPECT_THROW(OpenFrameSource(dir + "/missing"), InputError);
  std::filesystem::create_directories(dir + "/empty");
  try {
    OpenFrameSource(dir + "/empty");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no images"));
  }
  std::ofstream(dir + "/broken.mp4") << "garbage, not a video";
  EXPECT_THROW(
      {
        auto source = OpenFrameSource(dir + "/broken.mp4");
        FrameItem item;
        source->Next(item);
      },
      InputError);
  EXPECT_THROW(OpenFrameSource("97"), InputError);  // no such camera
}

// Six 64x48 frames at 5 frames/s.
std::string WriteClip() {
  const std::string path = test::ScratchDir() + "/clip.avi";
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5, cv::Size(64, 48));
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < 6; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 40, 0, 0)));
  return path;
}

TEST(OpenFrameSource, VideoFramesAndCount) {
  auto source = OpenFrameSource(WriteClip());
  EXPECT_TRUE(source->IsStream());
  EXPECT_EQ(source->Total(), 6);
  EXPECT_NEAR(source->Fps(), 5, 1e-6);
  FrameItem item;
  int n = 0;
  while (source->Next(item)) {
    EXPECT_EQ(item.index, n++);
    EXPECT_EQ(item.bgr.size(), cv::Size(64, 48));
  }
  EXPECT_EQ(n, 6);
  EXPECT_TRUE(source->EndNote().empty());
}

// `run --max-frames 2` on a long video said it was truncated.
TEST(OpenFrameSource, AVideoReadOnlyInPartIsNotCalledTruncated) {
  auto source = OpenFrameSource(WriteClip());
  FrameItem item;
  ASSERT_TRUE(source->Next(item));
  ASSERT_TRUE(source->Next(item));
  EXPECT_TRUE(source->EndNote().empty());
}

}  // namespace
}  // namespace agronav
