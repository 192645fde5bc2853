#include "agronav/tools/datasets.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

template <class F>
void ExpectInputError(F&& f, const std::string& a, const std::string& b = "") {
  try {
    f();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(a));
    EXPECT_THAT(e.what(), HasSubstr(b));
  }
}

std::string Write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
  return path;
}

TEST(ParseDatasetSpec, KindPathAndSplit) {
  DatasetSpec s = ParseDatasetSpec("crdld:../shared/data/crdld-train:val");
  EXPECT_EQ(s.kind, "crdld");
  EXPECT_EQ(s.path, "../shared/data/crdld-train");
  EXPECT_EQ(s.split, "val");
  s = ParseDatasetSpec("perspective-veg:/data/pv/");
  EXPECT_EQ(s.path, "/data/pv");
  EXPECT_EQ(s.split, "");
  EXPECT_THROW(ParseDatasetSpec("crdld"), ConfigError);
  EXPECT_THROW(ParseDatasetSpec(":x"), ConfigError);
  EXPECT_THROW(OpenLineDataset({"lines", "/tmp", ""}), ConfigError);
  EXPECT_THROW(OpenSegDataset({"coco", "/tmp", ""}), ConfigError);
}

TEST(ReadNklLines, ParsesClampsAndRejects) {
  const std::string dir = test::ScratchDir();
  const auto lines = ReadNklLines(Write(dir + "/a.txt", "2 0 10 99 10 50 -5 50 120\n"), {100, 100});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].p2.x, 99);
  EXPECT_EQ(lines[1].p1.y, 0);   // clamped from -5
  EXPECT_EQ(lines[1].p2.y, 99);  // clamped from 120
  ExpectInputError([&] { ReadNklLines(Write(dir + "/b.txt", "2 0 10 99 10\n"), {100, 100}); }, "b.txt",
                   "says 2 lines");
  ExpectInputError([&] { ReadNklLines(Write(dir + "/c.txt", "1 0 1 2 3 4\n"), {100, 100}); }, "c.txt", "more");
  ExpectInputError([&] { ReadNklLines(Write(dir + "/d.txt", "lines\n"), {100, 100}); }, "d.txt", "line count");
  ExpectInputError([&] { ReadNklLines(dir + "/none.txt", {100, 100}); }, "none.txt");
}

TEST(ReadSelLines, ScalesFromItsFrame) {
  const std::string dir = test::ScratchDir();
  const auto lines = ReadSelLines(Write(dir + "/a.txt", "1.0, 186.7, 400.0, 96.5, 400.0, 400.0\n\n"), {800, 400});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_DOUBLE_EQ(lines[0].p1.x, 2.0);
  EXPECT_DOUBLE_EQ(lines[0].p1.y, 186.7);
  EXPECT_DOUBLE_EQ(lines[0].p2.x, 799.0);  // 800, clamped to the last column
  ExpectInputError([&] { ReadSelLines(Write(dir + "/b.txt", "1, 2, 3\n"), {400, 400}); }, "b.txt:1", "x1, y1");
}

// Checked by eye (docs/datasets.md shows them): five rows each, every fitted
// line on its polyline below 0.3 H (above, the rows converge).
TEST(RowLinesFromMask, CrdldRowsBecomeStraightLinesOnThePolylines) {
  for (const char* id : {"0", "105", "502", "777"}) {
    const cv::Mat label = cv::imread(test::SharedData(std::string("crdld-train/label/") + id + ".jpg"), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(label.empty()) << id;
    const std::vector<Line> rows = RowLinesFromMask(label);
    EXPECT_EQ(rows.size(), 5u) << id;
    cv::Mat distance;
    cv::distanceTransform(label < 128, distance, cv::DIST_L2, 3);
    double previous = -1e9;
    for (const Line& row : rows) {
      double sum = 0;
      int n = 0;
      for (int y = label.rows * 3 / 10; y < label.rows; y += 4) {
        const int x = static_cast<int>(std::lround(*XAtRow(row, y)));
        if (x < 0 || x >= label.cols) continue;
        sum += distance.at<float>(y, x);
        ++n;
      }
      ASSERT_GT(n, 5) << id;
      EXPECT_LT(sum / n, 2.0) << id;
      const double bottom = *XAtRow(row, label.rows - 1.0);
      EXPECT_GT(bottom, previous) << "sorted by x at the bottom";
      previous = bottom;
    }
  }
  EXPECT_TRUE(RowLinesFromMask(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0))).empty());
}

TEST(CrdldDataset, FixedSplitIsDisjointAndComplete) {
  const std::string root = test::SharedData("crdld-train");
  const auto all = OpenLineDataset({"crdld", root, ""});
  const auto val = OpenLineDataset({"crdld", root, "val"});
  const auto train = OpenLineDataset({"crdld", root, "train"});
  EXPECT_EQ(all->size(), 499u);
  EXPECT_EQ(val->size(), 124u);  // ids ending in 7
  EXPECT_EQ(train->size() + val->size(), all->size());
  EXPECT_EQ(val->line_kind(), "row");
  const LineSample s = val->Get(0);
  EXPECT_EQ(s.id, "7");
  EXPECT_EQ(s.image.size(), cv::Size(512, 512));
  EXPECT_GE(s.lines.size(), 2u);
  EXPECT_THROW(OpenLineDataset({"crdld", root, "test"}), InputError);
}

// Found by fuzz/label_masks_fuzz.cpp: a file not named by its number threw
// std::invalid_argument out of std::stol, not a message.
TEST(CrdldDataset, AFileNotNamedByItsNumberIsNamedInTheError) {
  const std::string root = test::ScratchDir();
  std::filesystem::create_directories(root + "/image");
  std::filesystem::create_directories(root + "/label");
  cv::imwrite(root + "/image/x.jpg", cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 90, 0)));
  cv::imwrite(root + "/label/x.jpg", cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));
  test::ExpectInputError([](const std::string& r) { OpenLineDataset({"crdld", r, "val"}); }, root,
                         "label/x.jpg: the file name should start with the sample's number");
}

TEST(SelDataset, HoldsOutEveryTenthId) {
  const auto val = OpenLineDataset({"sel", test::SharedData("sel-train"), "val"});
  const auto train = OpenLineDataset({"sel", test::SharedData("sel-train"), "train"});
  EXPECT_EQ(val->size() + train->size(), 1540u);
  EXPECT_EQ(val->size(), 152u);  // the ids ending in 0
  const LineSample s = val->Get(0);
  EXPECT_EQ(s.image.size(), cv::Size(400, 400));
  EXPECT_FALSE(s.lines.empty());
}

TEST(SegDatasets, SharedDataSetsOpenWithTheirSplits) {
  const auto cwfid_test = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "test"});
  const auto cwfid_train = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "train"});
  EXPECT_EQ(cwfid_test->size(), 21u);
  EXPECT_EQ(cwfid_train->size(), 40u);  // the official lists share image 28
  const SegSample c = cwfid_test->Get(0);
  EXPECT_EQ(c.labels.size(), c.image.size());
  std::set<int> values;
  for (int y = 0; y < c.labels.rows; y += 7)
    for (int x = 0; x < c.labels.cols; x += 7) values.insert(c.labels.at<std::uint8_t>(y, x));
  EXPECT_TRUE(values.count(agroscapes::kSoil));
  EXPECT_TRUE(values.count(agroscapes::kCrop) || values.count(agroscapes::kWeed));

  const auto peanut = OpenSegDataset({"peanut", test::SharedData("peanut"), "test"});
  EXPECT_EQ(peanut->size(), 12u);
  EXPECT_EQ(OpenSegDataset({"peanut", test::SharedData("peanut"), "train"})->size(), 46u);

  const auto pv = OpenSegDataset({"perspective-veg", test::SharedData("perspective-veg"), ""});
  ASSERT_EQ(pv->size(), 2u);
  EXPECT_EQ(pv->classes(), ClassSet::kAdaptation);
  const SegSample p = pv->Get(0);
  EXPECT_EQ(cv::countNonZero(p.labels > adaptation::kVegetation), 0);
  EXPECT_THROW(OpenSegDataset({"perspective-veg", test::SharedData("perspective-veg"), "train"}), InputError);
}

TEST(DpaMaizeDataset, TheSharedSetSplitsOneInFiveAndReadsPlantMasks) {
  const auto test_split = OpenSegDataset({"dpa-maize", test::SharedData("dpa-maize"), "test"});
  const auto train = OpenSegDataset({"dpa-maize", test::SharedData("dpa-maize"), "train"});
  EXPECT_EQ(test_split->size(), 10u);  // 50 pairs, every fifth by name
  EXPECT_EQ(train->size(), 40u);
  EXPECT_EQ(train->classes(), ClassSet::kAdaptation);
  const SegSample s = test_split->Get(0);
  EXPECT_EQ(s.labels.size(), s.image.size());
  const double plant = cv::countNonZero(s.labels == adaptation::kVegetation) / double(s.labels.total());
  EXPECT_GT(plant, 0.001);  // seedlings and weeds: a small share, never none
  EXPECT_LT(plant, 0.8);
  EXPECT_EQ(cv::countNonZero((s.labels != adaptation::kVegetation) & (s.labels != adaptation::kSoil)), 0);
}

TEST(DpaMaizeDataset, AMadeLayoutPairsByNameAndThresholdsAt128) {
  const std::string root = test::ScratchDir();
  fs::create_directories(root + "/images");
  fs::create_directories(root + "/masks");
  for (const char* stem : {"a", "b", "c", "d", "e", "f"}) {
    cv::imwrite(root + "/images/" + stem + ".jpg", cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
    cv::Mat mask(6, 8, CV_8UC1, cv::Scalar(0));
    mask(cv::Rect(0, 0, 4, 6)).setTo(127);
    mask(cv::Rect(4, 0, 4, 6)).setTo(128);
    cv::imwrite(root + "/masks/" + stem + ".png", mask);
  }
  const auto test_split = OpenSegDataset({"dpa-maize", root, "test"});
  ASSERT_EQ(test_split->size(), 2u);  // a and f
  EXPECT_EQ(test_split->Get(1).id, "f");
  const SegSample a = test_split->Get(0);
  EXPECT_EQ(a.labels.at<std::uint8_t>(2, 3), adaptation::kSoil);
  EXPECT_EQ(a.labels.at<std::uint8_t>(2, 4), adaptation::kVegetation);
  EXPECT_EQ(OpenSegDataset({"dpa-maize", root, ""})->size(), 6u);
  ExpectInputError([&] { OpenSegDataset({"dpa-maize", root, "val"}); }, "dpa-maize", "no split 'val'");
  fs::remove(root + "/images/c.jpg");
  ExpectInputError([&] { OpenSegDataset({"dpa-maize", root, "train"}); }, "masks/c.png", "no image");
}

TEST(AgroscapesDataset, ReadsAndValidatesALayoutMadeHere) {
  const std::string root = test::ScratchDir();
  fs::create_directories(root + "/images");
  fs::create_directories(root + "/labels");
  for (const char* stem : {"a", "b", "c"}) {
    cv::imwrite(root + "/images/" + stem + ".JPG", cv::Mat(20, 30, CV_8UC3, cv::Scalar(10, 20, 30)));
    cv::Mat labels(20, 30, CV_8UC1, cv::Scalar(agroscapes::kCrop));
    labels.row(0).setTo(kIgnoreLabel);
    cv::imwrite(root + "/labels/" + stem + ".png", labels);
  }
  Write(root + "/splits/val.txt", "b\n c \n\n");
  const auto val = OpenSegDataset({"agroscapes", root, "val"});
  ASSERT_EQ(val->size(), 2u);
  EXPECT_EQ(val->Get(1).id, "c");
  EXPECT_EQ(val->Get(0).labels.at<std::uint8_t>(5, 5), agroscapes::kCrop);
  EXPECT_EQ(OpenSegDataset({"agroscapes", root, ""})->size(), 3u);

  cv::imwrite(root + "/labels/c.png", cv::Mat(20, 30, CV_8UC1, cv::Scalar(12)));
  ExpectInputError([&] { val->Get(1); }, "c.png", "label value 12");
  cv::imwrite(root + "/labels/c.png", cv::Mat(10, 30, CV_8UC1, cv::Scalar(0)));
  ExpectInputError([&] { val->Get(1); }, "c.png", "differs from image size");
  cv::Mat deep(20, 30, CV_16UC1, cv::Scalar(1));
  cv::imwrite(root + "/labels/c.png", deep);
  ExpectInputError([&] { val->Get(1); }, "c.png", "8-bit single-channel");
  fs::remove(root + "/labels/b.png");
  ExpectInputError([&] { OpenSegDataset({"agroscapes", root, "val"}); }, "b.png", "missing label");
  ExpectInputError([&] { OpenSegDataset({"agroscapes", root, "test"}); }, "test.txt");
}

TEST(CvatDataset, ColourMasksThroughTheLabelmap) {
  const std::string root = test::ScratchDir();
  Write(root + "/labelmap.txt", "# label:color_rgb:parts:actions\nbackground:0,0,0::\nCrop:0,255,0::\nweed:250,50,83::\n");
  fs::create_directories(root + "/SegmentationClass");
  fs::create_directories(root + "/JPEGImages");
  cv::Mat mask(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  mask.colRange(0, 3).setTo(cv::Scalar(0, 255, 0));
  mask.colRange(3, 5).setTo(cv::Scalar(83, 50, 250));  // BGR of (250, 50, 83)
  cv::imwrite(root + "/SegmentationClass/f1.png", mask);
  cv::imwrite(root + "/JPEGImages/f1.jpg", cv::Mat(10, 10, CV_8UC3, cv::Scalar(9, 9, 9)));
  const auto data = OpenSegDataset({"cvat", root, ""});
  const SegSample s = data->Get(0);
  EXPECT_EQ(s.labels.at<std::uint8_t>(4, 1), agroscapes::kCrop);
  EXPECT_EQ(s.labels.at<std::uint8_t>(4, 4), agroscapes::kWeed);
  EXPECT_EQ(s.labels.at<std::uint8_t>(4, 8), kIgnoreLabel);  // background

  mask.at<cv::Vec3b>(2, 7) = cv::Vec3b(1, 2, 3);
  cv::imwrite(root + "/SegmentationClass/f1.png", mask);
  ExpectInputError([&] { data->Get(0); }, "f1.png", "not in the palette");
  Write(root + "/labelmap.txt", "tree:1,2,3::\n");
  ExpectInputError([&] { OpenSegDataset({"cvat", root, ""}); }, "labelmap.txt:1", "'tree' is not an Agroscapes class");
}

TEST(CityscapesDataset, ReorganizesLabelIds) {
  const std::string root = test::ScratchDir();
  fs::create_directories(root + "/gtFine/val/ulm");
  fs::create_directories(root + "/leftImg8bit/val/ulm");
  cv::Mat ids(8, 8, CV_8UC1, cv::Scalar(7));  // road
  ids.row(0).setTo(23);                        // sky
  ids.row(1).setTo(26);                        // car
  ids.row(2).setTo(0);                         // unlabeled
  cv::imwrite(root + "/gtFine/val/ulm/ulm_000001_000019_gtFine_labelIds.png", ids);
  cv::imwrite(root + "/leftImg8bit/val/ulm/ulm_000001_000019_leftImg8bit.png", cv::Mat(8, 8, CV_8UC3));
  const auto data = OpenSegDataset({"cityscapes", root, "val"});
  ASSERT_EQ(data->size(), 1u);
  const SegSample s = data->Get(0);
  EXPECT_EQ(s.labels.at<std::uint8_t>(0, 3), adaptation::kSky);
  EXPECT_EQ(s.labels.at<std::uint8_t>(1, 3), adaptation::kVehicle);
  EXPECT_EQ(s.labels.at<std::uint8_t>(2, 3), kIgnoreLabel);
  EXPECT_EQ(s.labels.at<std::uint8_t>(5, 3), adaptation::kSoil);
  EXPECT_THROW(OpenSegDataset({"cityscapes", root, ""}), InputError);
}

TEST(VegetationLabels, MergesCropAndWeed) {
  cv::Mat labels = (cv::Mat_<std::uint8_t>(1, 4) << agroscapes::kCrop, agroscapes::kWeed, agroscapes::kSky, 255);
  const cv::Mat veg = VegetationLabels(labels, ClassSet::kAgroscapes);
  EXPECT_EQ(veg.at<std::uint8_t>(0, 0), 1);
  EXPECT_EQ(veg.at<std::uint8_t>(0, 1), 1);
  EXPECT_EQ(veg.at<std::uint8_t>(0, 2), 0);
  EXPECT_EQ(veg.at<std::uint8_t>(0, 3), 255);
}

}  // namespace
}  // namespace agronav
