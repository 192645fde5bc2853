// The closed-loop simulation: a drive down a short field steered by the
// navigator keeps to the lane and stops at the headland, raises no false
// stop on a clean field, is the same for the same seed, writes exactly the
// summary's keys, and refuses bad options. (Hazards need a segmentation that
// sees people and vehicles: the e2e tests drive the shipped model into them.)
#include "agronav/tools/simulation.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

SimOptions ShortClassicalDrive(std::uint32_t seed, const std::string& dir) {
  SimOptions o;
  o.output_dir = dir;
  o.seed = seed;
  o.length_m = 12;
  o.hazards = 0;
  o.size = {320, 180};
  o.write_video = false;
  o.show_progress = false;
  o.navigator.pipeline.method = Method::kClassical;
  return o;
}

TEST(RunSimulation, KeepsToTheLaneAndStopsAtTheHeadland) {
  for (std::uint32_t seed : {1u, 4u}) {
    const std::string dir = test::ScratchDir();
    const SimOptions o = ShortClassicalDrive(seed, dir);
    const SimSummary s = RunSimulation(o);
    EXPECT_EQ(s.false_stops, 0) << seed;
    EXPECT_EQ(s.departures, 0) << seed;
    // The stop comes with the headland within the lookahead, before the rows end.
    EXPECT_GT(s.distance_m, o.length_m - o.navigator.stops.lookahead_m - 1.5) << seed;
    EXPECT_LT(s.distance_m, o.length_m) << seed;
    EXPECT_LT(s.cross_track_m.mean, 0.05) << seed;
    EXPECT_LE(s.cross_track_m.p95, s.cross_track_m.max) << seed;
    EXPECT_LT(s.heading_deg.mean, 3.0) << seed;

    const auto summary = nlohmann::json::parse(std::ifstream(dir + "/summary.json"));
    std::vector<std::string> keys;
    for (const auto& [key, value] : summary.items()) keys.push_back(key);
    EXPECT_EQ(keys, (std::vector<std::string>{"cross_track_m", "departures", "distance_m", "false_stops", "hazards",
                                              "heading_deg"}));
    EXPECT_EQ(summary["cross_track_m"].size(), 3u);
    EXPECT_EQ(summary["heading_deg"].size(), 2u);
    EXPECT_EQ(summary["hazards"].size(), 3u);
    EXPECT_NEAR(summary["distance_m"].get<double>(), s.distance_m, 1e-4);
    // The records: one per frame, the last the stop at the end of the row.
    std::ifstream records(dir + "/results.jsonl");
    std::string line, last;
    int count = 0;
    while (std::getline(records, line)) {
      last = line;
      ++count;
    }
    EXPECT_GT(count, 50);
    const auto final_record = nlohmann::json::parse(last);
    EXPECT_EQ(final_record["state"], "stop");
    EXPECT_EQ(final_record["stop_reason"], "end of row");
    EXPECT_TRUE(final_record["ground"].is_object());  // the simulated camera is calibrated
    EXPECT_TRUE(std::filesystem::exists(dir + "/cross_track.png"));
  }
}

TEST(RunSimulation, TheSameSeedDrivesTheSame) {
  SimOptions a = ShortClassicalDrive(7, test::ScratchDir());
  a.length_m = 7;
  SimOptions b = a;
  b.output_dir = test::ScratchDir();
  const SimSummary x = RunSimulation(a), y = RunSimulation(b);
  EXPECT_EQ(x.distance_m, y.distance_m);
  EXPECT_EQ(x.cross_track_m.mean, y.cross_track_m.mean);
  EXPECT_EQ(x.heading_deg.p95, y.heading_deg.p95);
}

TEST(SampleSimField, SpreadsTheHazardsAlongTheRows) {
  SimOptions o;
  o.hazards = 4;
  const SimField f = SampleSimField(o);
  ASSERT_EQ(f.hazards.size(), 4u);
  for (size_t i = 0; i < f.hazards.size(); ++i) {
    EXPECT_GE(f.hazards[i].at_m, 10);
    EXPECT_LE(f.hazards[i].at_m, o.length_m - 15);
    if (i > 0) {
      EXPECT_GT(f.hazards[i].at_m, f.hazards[i - 1].at_m);
    }
  }
  EXPECT_EQ(f.scene.field.rows_end_m, o.length_m);
}

TEST(LoadSimOptions, ReadsTheShippedConfigAndRefusesTypos) {
  const SimOptions o = LoadSimOptions(std::string(AGRONAV_SOURCE_DIR) + "/configs/sim.yaml");
  EXPECT_EQ(o.length_m, 100);
  EXPECT_EQ(o.size.width, 640);
  EXPECT_EQ(o.navigator.stops.lookahead_m, 5.0);
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/sim.yaml") << "lenght_m: 20\n";
  try {
    LoadSimOptions(dir + "/sim.yaml");
    ADD_FAILURE() << "a typo was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("lenght_m"));
  }
  SimOptions bad;
  bad.speed_mps = 0;
  EXPECT_THROW(bad.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav
