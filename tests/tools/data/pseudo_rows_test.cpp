// Rows and classes from a fused teacher: the trust rule by hand, the two
// looks with a teacher whose answers are set by the test, and the written
// set read back as training data.
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "agronav/error.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/image_io.hpp"
#include "agronav/results.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/pseudo_label.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;

constexpr ImageSize kSize{320, 240};
constexpr double kBottom = 239;
const Point kVanishingPoint{160, 10};

ScoredLine Row(double bottom_x, double score) {
  return {*ClipToImage({kVanishingPoint, {bottom_x, kBottom}}, kSize), score, {}};
}

// A teacher whose looks the test sets: the rows it sees on the frame as
// given and on the mirrored frame (which it tells apart by a marker pixel at
// the frame's top left), and its classes (vegetation where the green
// channel is above 128 in the left half of what it is given, else soil: a
// teacher that sees plants on one side only, so that its two looks differ).
class ScriptedTeacher : public FusedModel {
 public:
  ScriptedTeacher(std::vector<ScoredLine> direct, std::vector<ScoredLine> mirrored)
      : direct_(std::move(direct)), mirrored_(std::move(mirrored)) {}
  FusedAnalysis Analyse(const cv::Mat& bgr) const override {
    FusedAnalysis a;
    a.frame = {bgr.cols, bgr.rows};
    cv::Mat channels[3];
    cv::split(bgr, channels);
    a.labels = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(adaptation::kSoil));
    cv::Mat green = channels[1] > 128;
    green(cv::Rect(bgr.cols / 2, 0, bgr.cols - bgr.cols / 2, bgr.rows)).setTo(0);
    a.labels.setTo(adaptation::kVegetation, green);
    // The marker: red at the top left of the frame as given.
    a.hough = {cv::Mat(1, 1, CV_32F, cv::Scalar(bgr.at<cv::Vec3b>(0, 0)[2] > 128 ? 1.0 : 0.0))};
    return a;
  }
  std::vector<ScoredLine> Lines(const FusedAnalysis& a, const std::string& kind) const override {
    return Lines(a, kind, 0.2);
  }
  std::vector<ScoredLine> Lines(const FusedAnalysis& a, const std::string& kind, double) const override {
    EXPECT_EQ(kind, "row");
    std::vector<ScoredLine> lines = a.hough[0].at<float>(0, 0) > 0.5f ? direct_ : mirrored_;
    return lines;
  }
  const FusedModelInfo& info() const override { return info_; }

 private:
  std::vector<ScoredLine> direct_, mirrored_;
  FusedModelInfo info_;
};

cv::Mat MarkedFrame() {
  cv::Mat frame(kSize.height, kSize.width, CV_8UC3, cv::Scalar(60, 80, 100));
  frame.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  return frame;
}

RowPseudoLabelOptions TeacherOnly() {
  RowPseudoLabelOptions o;
  o.vegetation_rows = false;
  o.structure_rows = false;
  o.show_progress = false;
  return o;
}

TEST(TrustRows, AFieldOfRowsIsKeptAndItsMissedRowFilled) {
  // Rows 70 px apart at the bottom (20 .. 300), the one at 160 not seen.
  const std::vector<ScoredLine> seen = {Row(20, 0.5), Row(90, 0.6), Row(230, 0.4), Row(300, 0.5)};
  const RowPseudoLabel p = TrustRows(seen, kSize, TeacherOnly());
  ASSERT_TRUE(p.kept) << p.reason;
  ASSERT_EQ(p.rows.size(), 5u);
  EXPECT_NEAR(*XAtRow(p.rows[2].line, kBottom), 160, 1e-6);
  EXPECT_EQ(p.rows[2].score, 0);  // filled
  EXPECT_DOUBLE_EQ(p.rows[1].score, 0.6);
  EXPECT_EQ(p.lattice.filled(), 1);
}

TEST(TrustRows, TooFewRowsOrALatticeThatExplainsTooLittleIsRefused) {
  const RowPseudoLabel two = TrustRows({Row(90, 0.5), Row(230, 0.5)}, kSize, TeacherOnly());
  EXPECT_FALSE(two.kept);
  EXPECT_TRUE(two.rows.empty());
  // Two candidates cannot make a vanishing point (min_lines 3).
  EXPECT_NE(two.reason.find("vanishing point"), std::string::npos) << two.reason;
  RowPseudoLabelOptions three_lines = TeacherOnly();
  three_lines.min_seen_rows = 4;
  const RowPseudoLabel few = TrustRows({Row(20, 0.5), Row(90, 0.5), Row(160, 0.5)}, kSize, three_lines);
  EXPECT_FALSE(few.kept);
  EXPECT_EQ(few.reason, "3 rows seen (fewer than 4)");
  // Strong lines off the lattice: it explains 1.8 of 3.8.
  std::vector<ScoredLine> disagreeing = {Row(20, 0.6), Row(90, 0.6), Row(160, 0.6)};
  disagreeing.push_back({*ClipToImage({{0, 60}, {319, 200}}, kSize), 1.0, {}});
  disagreeing.push_back({*ClipToImage({{0, 200}, {319, 90}}, kSize), 1.0, {}});
  const RowPseudoLabel doubtful = TrustRows(disagreeing, kSize, TeacherOnly());
  EXPECT_FALSE(doubtful.kept);
  EXPECT_NEAR(doubtful.lattice.explained_share, 1.8 / 3.8, 1e-9);
  EXPECT_NE(doubtful.reason.find("explains 0.47"), std::string::npos) << doubtful.reason;
}

// Each look is judged on its own: one that sees nothing of the field (lines
// across the rows) does not veto one that sees its lattice; two that agree
// make one lattice together.
TEST(TrustLooks, ALookThatSeesNothingDoesNotVetoOneThatSeesTheField) {
  const std::vector<ScoredLine> field = {Row(20, 0.5), Row(90, 0.6), Row(230, 0.4), Row(300, 0.5)};
  const std::vector<ScoredLine> across = {{*ClipToImage({{0, 60}, {319, 200}}, kSize), 0.9, {}},
                                          {*ClipToImage({{0, 200}, {319, 90}}, kSize), 0.8, {}},
                                          {*ClipToImage({{0, 130}, {319, 150}}, kSize), 0.7, {}}};
  const RowPseudoLabel p = TrustLooks({{"network", across}, {"structure", field}}, kSize, TeacherOnly());
  ASSERT_TRUE(p.kept) << p.reason;
  EXPECT_EQ(p.looks, std::vector<std::string>{"structure"});
  EXPECT_EQ(p.rows.size(), 5u);
  // The same rows from two looks, on other score scales: one lattice, both looks.
  std::vector<ScoredLine> contrasts = {Row(20, 12), Row(160, 30), Row(300, 6)};
  const RowPseudoLabel both = TrustLooks({{"network", field}, {"vegetation", contrasts}}, kSize, TeacherOnly());
  ASSERT_TRUE(both.kept) << both.reason;
  EXPECT_EQ(both.looks, (std::vector<std::string>{"network", "vegetation"}));
  EXPECT_EQ(both.lattice.filled(), 0);  // the row at 160 the network missed, the vegetation saw
  ASSERT_EQ(both.rows.size(), 5u);
  EXPECT_NEAR(both.rows[2].score, 1.0, 1e-12);  // 30 of the vegetation's best 30
  // Nothing trusted: every look's reason.
  const RowPseudoLabel none = TrustLooks({{"network", across}, {"structure", {}}}, kSize, TeacherOnly());
  EXPECT_FALSE(none.kept);
  EXPECT_NE(none.reason.find("network: "), std::string::npos) << none.reason;
  EXPECT_NE(none.reason.find("structure: no rows"), std::string::npos) << none.reason;
}

// The mirrored look's rows come back mirrored and count as the frame's; its
// classes are kept where both looks agree.
TEST(PseudoLabelFrame, TheMirroredLookAddsItsRowsAndUnsureClassesAreIgnored) {
  // The direct look sees rows at 20 and 90; the mirrored one sees the rows
  // at 230 and 300 of the frame (at 89 and 19 of the mirrored image).
  const ScriptedTeacher teacher({Row(20, 0.5), Row(90, 0.5)},
                                {{FlipHorizontally(Row(230, 0.5).line, kSize.width), 0.5, {}}, {FlipHorizontally(Row(300, 0.5).line, kSize.width), 0.5, {}}});
  cv::Mat frame = MarkedFrame();
  // Green at the top left: the mirrored look has it on its right, where this teacher sees no plants.
  frame(cv::Rect(0, 0, 40, 10)).setTo(cv::Scalar(0, 200, 0));
  frame.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  const RowPseudoLabel p = PseudoLabelFrame(teacher, frame, TeacherOnly());
  ASSERT_TRUE(p.kept) << p.reason;
  EXPECT_EQ(p.lattice.seen(), 4);
  EXPECT_EQ(p.lattice.filled(), 1);
  ASSERT_EQ(p.labels.size(), frame.size());
  // The top left green in one look, soil in the other: ignore.
  EXPECT_EQ(p.labels.at<std::uint8_t>(5, 20), kIgnoreLabel);
  EXPECT_EQ(p.labels.at<std::uint8_t>(5, kSize.width - 1 - 20), adaptation::kSoil);
  EXPECT_EQ(p.labels.at<std::uint8_t>(100, 160), adaptation::kSoil);
  // Without the mirrored look: two rows, no lattice to trust.
  RowPseudoLabelOptions one_look = TeacherOnly();
  one_look.mirror = false;
  const RowPseudoLabel single = PseudoLabelFrame(teacher, frame, one_look);
  EXPECT_FALSE(single.kept);
  EXPECT_EQ(single.labels.at<std::uint8_t>(5, 20), adaptation::kVegetation);
}

TEST(PseudoLabelRows, WritesASetTheTrainerReadsAndARecordOfEveryFrame) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/frames");
  for (int i = 0; i < 3; ++i) cv::imwrite(dir + "/frames/f" + std::to_string(i) + ".png", MarkedFrame());
  const std::vector<ScoredLine> direct = {Row(20, 0.5), Row(90, 0.6), Row(230, 0.4), Row(300, 0.5)};
  const ScriptedTeacher teacher(direct, {});
  RowPseudoLabelOptions options = TeacherOnly();
  options.output_dir = dir + "/pseudo";
  options.every = 2;  // f0 and f2
  const RowPseudoLabelReport r = PseudoLabelRows(teacher, dir + "/frames", options);
  EXPECT_EQ(r.frames, 2);
  EXPECT_EQ(r.kept, 2);
  EXPECT_EQ(r.rows_seen, 8);
  EXPECT_EQ(r.rows_filled, 2);
  EXPECT_TRUE(fs::exists(r.contact_sheet));

  const auto set = OpenLineDataset(ParseDatasetSpec("pseudo-rows:" + dir + "/pseudo:train"));
  ASSERT_EQ(set->size(), 2u);
  EXPECT_EQ(set->line_kind(), "row");
  const LineSample s = set->Get(0);
  EXPECT_EQ(s.id, "f0");
  ASSERT_EQ(s.lines.size(), 5u);
  for (size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(*XAtRow(s.lines[i], kBottom), 20 + 70.0 * i, 0.02) << i;  // two decimals in the file
  ASSERT_EQ(s.labels.size(), s.image.size());
  EXPECT_EQ(cv::countNonZero(s.labels != adaptation::kSoil), 0);

  const std::vector<ResultRecord> records = ReadResultRecords(r.records);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].status, "ok");
  EXPECT_EQ(records[1].frame, 2);
  EXPECT_EQ(records[1].lines.size(), 5u);
}

TEST(PseudoLabelRows, RefusedFramesAreRecordedButNotWritten) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/frames");
  cv::imwrite(dir + "/frames/a.png", MarkedFrame());
  const ScriptedTeacher teacher({Row(90, 0.5)}, {});
  RowPseudoLabelOptions options = TeacherOnly();
  options.output_dir = dir + "/pseudo";
  const RowPseudoLabelReport r = PseudoLabelRows(teacher, dir + "/frames", options);
  EXPECT_EQ(r.kept, 0);
  EXPECT_FALSE(fs::exists(dir + "/pseudo/rows/a.txt"));
  const std::vector<ResultRecord> records = ReadResultRecords(r.records);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].status, "no_lane");
  EXPECT_TRUE(records[0].lines.empty());
  // A set with no trusted frame is no training source: refused by name.
  EXPECT_THROW(OpenLineDataset(ParseDatasetSpec("pseudo-rows:" + dir + "/pseudo:train")), InputError);
}

TEST(PseudoLabelRows, BadInputAndOptionsAreRefused) {
  const ScriptedTeacher teacher({}, {});
  RowPseudoLabelOptions options = TeacherOnly();
  options.output_dir = test::ScratchDir() + "/pseudo";
  EXPECT_THROW(PseudoLabelRows(teacher, "/nonexistent/frames", options), InputError);
  options.every = 0;
  EXPECT_THROW(PseudoLabelRows(teacher, "/nonexistent/frames", options), ConfigError);
  options = TeacherOnly();
  options.candidate_threshold = 1;
  EXPECT_THROW(options.Validate(), ConfigError);
  options = TeacherOnly();
  options.min_seen_rows = 1;
  EXPECT_THROW(options.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav
