// agronav adapt: the rule that keeps or refuses an adapted model, by hand;
// bad input refused before anything is written; a drive the base cannot
// read leaves the base with its card and page.
#include "agronav/tools/adaptation.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/tools/synth.hpp"
#include "models/fused/fused_model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

AdaptMeasures Drive(long long lanes, long long stops, double p95, std::vector<double> guards,
                    double mirror_offset = 0.01, double mirror_heading = 1.0) {
  AdaptMeasures m;
  m.frames = 100;
  m.lane_frames = lanes;
  m.stop_frames = stops;
  m.heading_change_p95_deg = p95;
  m.mirror_frames = lanes;
  m.mirror_offset_p50 = mirror_offset;
  m.mirror_heading_p50_deg = mirror_heading;
  m.guard_scores = std::move(guards);
  return m;
}

TEST(DecideAdaptation, KeepsAModelThatDrivesBetterAndLosesLittleElsewhere) {
  const std::vector<std::string> guards = {"crdld val", "cwfid test"};
  const AdaptMeasures base = Drive(80, 5, 2.0, {0.85, 0.82});
  const AdaptDecision more_lanes = DecideAdaptation(base, Drive(95, 5, 2.0, {0.84, 0.81}), guards, 0.02);
  EXPECT_TRUE(more_lanes.keep_adapted);
  EXPECT_THAT(more_lanes.reason, HasSubstr("95 against 80"));
  EXPECT_TRUE(DecideAdaptation(base, Drive(80, 2, 2.0, {0.85, 0.82}), guards, 0.02).keep_adapted);
  EXPECT_TRUE(DecideAdaptation(base, Drive(80, 5, 1.8, {0.85, 0.82}), guards, 0.02).keep_adapted);  // 10% steadier
}

TEST(DecideAdaptation, RefusesAModelThatIsWorseAnywhereOrNoBetter) {
  const std::vector<std::string> guards = {"crdld val", "cwfid test"};
  const AdaptMeasures base = Drive(80, 5, 2.0, {0.85, 0.82});
  const AdaptDecision forgot = DecideAdaptation(base, Drive(99, 0, 1.0, {0.82, 0.82}), guards, 0.02);
  EXPECT_FALSE(forgot.keep_adapted);
  EXPECT_THAT(forgot.reason, HasSubstr("crdld val"));
  EXPECT_THAT(forgot.reason, HasSubstr("0.030"));
  // Exactly max_loss lower is allowed.
  EXPECT_TRUE(DecideAdaptation(base, Drive(90, 5, 2.0, {0.83, 0.80}), guards, 0.02).keep_adapted);
  EXPECT_FALSE(DecideAdaptation(base, Drive(79, 0, 1.0, {0.85, 0.82}), guards, 0.02).keep_adapted);  // a lane lost
  EXPECT_FALSE(DecideAdaptation(base, Drive(90, 6, 1.0, {0.85, 0.82}), guards, 0.02).keep_adapted);  // a stop more
  const AdaptDecision shaky = DecideAdaptation(base, Drive(90, 5, 2.31, {0.85, 0.82}), guards, 0.02);
  EXPECT_FALSE(shaky.keep_adapted);  // p95 above 1.1 x 2.0 + 0.1
  EXPECT_THAT(shaky.reason, HasSubstr("steadily"));
  EXPECT_TRUE(DecideAdaptation(base, Drive(90, 5, 2.29, {0.85, 0.82}), guards, 0.02).keep_adapted);
  const AdaptDecision same = DecideAdaptation(base, Drive(80, 5, 1.9, {0.85, 0.82}), guards, 0.02);
  EXPECT_FALSE(same.keep_adapted);
  EXPECT_THAT(same.reason, HasSubstr("no better"));
}

// The lane against its mirror image's: a 10% closer agreement (offset or
// heading) is better; more than 10% (and 0.002 W / 0.1 deg) further is worse.
TEST(DecideAdaptation, AgreementWithTheMirrorImageCounts) {
  const std::vector<std::string> guards = {"crdld val"};
  const AdaptMeasures base = Drive(80, 0, 2.0, {0.85}, 0.010, 1.0);
  const AdaptDecision offset = DecideAdaptation(base, Drive(80, 0, 2.0, {0.85}, 0.009, 1.0), guards, 0.02);
  EXPECT_TRUE(offset.keep_adapted);
  EXPECT_THAT(offset.reason, HasSubstr("mirror"));
  EXPECT_THAT(offset.reason, HasSubstr("0.0090 W against 0.0100"));
  EXPECT_TRUE(DecideAdaptation(base, Drive(80, 0, 2.0, {0.85}, 0.010, 0.9), guards, 0.02).keep_adapted);
  EXPECT_FALSE(DecideAdaptation(base, Drive(80, 0, 2.0, {0.85}, 0.0095, 0.95), guards, 0.02).keep_adapted);  // < 10%
  const AdaptDecision worse = DecideAdaptation(base, Drive(90, 0, 2.0, {0.85}, 0.0131, 1.0), guards, 0.02);
  EXPECT_FALSE(worse.keep_adapted);  // 0.0131 > 1.1 x 0.010 + 0.002, more lanes notwithstanding
  EXPECT_THAT(worse.reason, HasSubstr("agrees less"));
  EXPECT_TRUE(DecideAdaptation(base, Drive(90, 0, 2.0, {0.85}, 0.0129, 1.19), guards, 0.02).keep_adapted);
  EXPECT_FALSE(DecideAdaptation(base, Drive(90, 0, 2.0, {0.85}, 0.010, 1.21), guards, 0.02).keep_adapted);
}

// The shipped config: its rules and the stage beside it; an unknown key is refused by name.
TEST(LoadAdaptOptions, TheShippedConfigAndItsStage) {
  const AdaptOptions o = LoadAdaptOptions(std::string(AGRONAV_SOURCE_DIR) + "/configs/adapt.yaml");
  EXPECT_DOUBLE_EQ(o.adapt_share, 0.6);
  EXPECT_EQ(o.rounds, 2);
  EXPECT_EQ(o.min_trusted_frames, 10);
  EXPECT_DOUBLE_EQ(o.max_loss, 0.02);
  EXPECT_EQ(o.pseudo.min_seen_rows, 3);
  EXPECT_EQ(o.guard_lines, std::vector<std::string>{"crdld:../shared/data/crdld-train:val"});
  EXPECT_EQ(o.training.architecture, "fused-mobilenetv3-small-os16-hough-context");  // train_fused_adapt.yaml
  EXPECT_FALSE(o.training.sources.empty());
  EXPECT_EQ(o.blend_shares, (std::vector<double>{1.0, 0.5}));
  AdaptOptions increasing = o;
  increasing.input = increasing.output_dir = "x";
  increasing.blend_shares = {0.5, 1.0};
  EXPECT_THROW(increasing.Validate(), ConfigError);
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/stage.yaml") << test::ReadText(std::string(AGRONAV_SOURCE_DIR) + "/configs/train_fused_adapt.yaml");
  std::ofstream(dir + "/adapt.yaml") << "training: stage.yaml\nrounds: 3\nround_count: 2\n";
  try {
    LoadAdaptOptions(dir + "/adapt.yaml");
    FAIL() << "an unknown key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("round_count"));
  }
}

// A tiny base model, replay and guard set made here.
struct Tiny {
  std::string dir, base, synth;
  AdaptOptions options;
};

Tiny MakeTiny(int frames) {
  Tiny t;
  t.dir = test::ScratchDir();
  SynthOptions s;
  s.output_dir = t.dir + "/synth";
  s.count = 12;
  s.size = {160, 96};
  s.seed = 3;
  s.show_progress = false;
  WriteSynthDataset(s);
  t.synth = s.output_dir;
  SynthOptions drive = s;
  drive.output_dir = t.dir + "/drive";
  drive.count = frames;
  drive.seed = 9;
  drive.sequence = true;
  WriteSynthDataset(drive);
  FusedModelInfo info;
  info.numangle = 16;
  info.numrho = 20;
  info.input = {64, 64};
  torch::manual_seed(4);
  t.base = t.dir + "/base.agronav";
  SaveFusedModel(MakeFusedModel(info), t.base);
  AdaptOptions& o = t.options;
  o.input = t.dir + "/drive/sequence.mp4";
  o.output_dir = t.dir + "/adapted";
  o.base_model = t.base;
  o.training.numangle = 16;
  o.training.numrho = 20;
  o.training.input = {64, 64};
  o.training.sources = {{"synth:" + t.synth, 1.0, ""}};
  o.training.validation_lines = {"synth:" + t.synth + ":val"};
  o.training.iterations = 2;
  o.training.batch_size = 2;
  o.training.warmup = 1;
  o.guard_lines = {"synth-rows:" + t.synth + ":val"};
  o.min_frames = 10;
  o.show_progress = false;
  return t;
}

TEST(Adapt, AShortOrMissingInputIsRefusedAndNothingWritten) {
  Tiny t = MakeTiny(6);
  try {
    Adapt(t.options);
    FAIL() << "6 frames were adapted on";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("6 frames"));
    EXPECT_THAT(e.what(), HasSubstr("at least 10"));
  }
  EXPECT_FALSE(fs::exists(t.options.output_dir));
  t.options.input = t.dir + "/no-such-drive.mp4";
  EXPECT_THROW(Adapt(t.options), InputError);
  EXPECT_FALSE(fs::exists(t.options.output_dir));
  t.options.input = t.dir + "/drive/sequence.mp4";
  t.options.min_frames = 2;                                                // long enough now, but
  t.options.guard_lines = {"synth-rows:" + t.dir + "/no-such-set:val"};  // a guard set that is not there
  try {
    Adapt(t.options);
    FAIL() << "a missing guard set was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no-such-set"));
  }
  EXPECT_FALSE(fs::exists(t.options.output_dir));
  t.options.adapt_share = 1;
  EXPECT_THROW(Adapt(t.options), ConfigError);
}

// An untrained base sees no field's rows: nothing to learn, the base stays,
// and the card and the page say why; no model file.
TEST(Adapt, ADriveTheBaseCannotReadKeepsTheBaseAndSaysWhy) {
  Tiny t = MakeTiny(12);
  const AdaptReport r = Adapt(t.options);
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(r.adapt_frames, 7);
  EXPECT_EQ(r.check_frames, 5);
  ASSERT_EQ(r.rounds.size(), 1u);  // the first round trusted nothing: no second
  EXPECT_EQ(r.rounds[0].pseudo.frames, 7);
  EXPECT_FALSE(r.trained());
  EXPECT_FALSE(r.decision.keep_adapted);
  EXPECT_THAT(r.decision.reason, HasSubstr("nothing to learn"));
  EXPECT_TRUE(r.model.empty());
  EXPECT_FALSE(fs::exists(t.options.output_dir + "/model.agronav"));
  EXPECT_EQ(r.base.frames, 5);
  EXPECT_LE(r.base.mirror_frames, r.base.lane_frames);
  ASSERT_EQ(r.base.guard_scores.size(), 1u);
  ASSERT_TRUE(fs::exists(r.card));
  ASSERT_TRUE(fs::exists(r.report));
  std::ifstream card(r.card);
  const std::string text((std::istreambuf_iterator<char>(card)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("not kept"));
  EXPECT_THAT(text, HasSubstr("nothing to learn"));
  EXPECT_THAT(text, HasSubstr("synth-rows:"));
}

// The bundled default model is sure of a synthetic drive's rows: a round
// labels, trains (a few iterations of the base's own network) and checks.
// Interrupted while its stage trains (as Ctrl-C does) and resumed, it ends
// exactly as the run that was not: the same weights, the same decision,
// and the labels made before the interruption are not made again.
TEST(Adapt, InterruptedAndResumedItEndsAsTheRunThatWasNot) {
  Tiny t = MakeTiny(12);
  SynthOptions drive;
  drive.output_dir = t.dir + "/field";
  drive.count = 12;
  drive.size = {320, 180};
  drive.seed = 9;
  drive.preset = Preset::kGround;
  drive.sequence = true;
  drive.show_progress = false;
  WriteSynthDataset(drive);
  AdaptOptions& o = t.options;
  o.input = drive.output_dir + "/sequence.mp4";
  o.base_model = DefaultModelPath();
  o.rounds = 1;
  o.min_trusted_frames = 3;
  o.minutes = 60;  // the schedule ends the stage, not the clock
  o.training.iterations = 3;
  o.training.checkpoint_every = 1;

  o.output_dir = t.dir + "/straight";
  const AdaptReport straight = Adapt(o);
  ASSERT_TRUE(straight.trained());
  EXPECT_GE(straight.rounds[0].pseudo.kept, 3);
  EXPECT_EQ(straight.rounds[0].iterations, 3);
  // The default model finds a lane in the check frames and their mirror images.
  EXPECT_GT(straight.base.mirror_frames, 0);
  EXPECT_LE(straight.base.mirror_frames, straight.check_frames);
  EXPECT_GE(straight.base.mirror_offset_p50, 0);
  EXPECT_LT(straight.base.mirror_offset_p50, 0.25);
  // The stage's model, then its blend with the base, judged in turn: only
  // the last judged can be kept, and what is written is that model.
  ASSERT_FALSE(straight.candidates.empty());
  for (size_t i = 0; i < straight.candidates.size(); ++i) {
    EXPECT_EQ(straight.candidates[i].share, o.blend_shares.at(i));
    if (i + 1 < straight.candidates.size()) EXPECT_FALSE(straight.candidates[i].decision.keep_adapted);
  }
  const AdaptCandidate& last = straight.candidates.back();
  EXPECT_EQ(straight.decision.keep_adapted, last.decision.keep_adapted);
  EXPECT_EQ(fs::exists(t.dir + "/straight/model.agronav"), last.decision.keep_adapted);
  if (last.decision.keep_adapted) {
    const std::string judged = last.share == 1 ? t.dir + "/straight/round-1/checkpoints/last.agronav"
                                               : t.dir + "/straight/candidates/blend-0.50.agronav";
    EXPECT_EQ(test::ReadText(judged), test::ReadText(t.dir + "/straight/model.agronav"));
  } else {
    EXPECT_EQ(straight.candidates.size(), o.blend_shares.size());  // every share was judged
  }

  o.output_dir = t.dir + "/interrupted";
  std::atomic<bool> interrupt{false}, done{false};
  o.interrupt = &interrupt;
  std::thread user([&] {  // presses Ctrl-C once the stage has its first checkpoint
    while (!done && !fs::exists(o.output_dir + "/round-1/checkpoints/checkpoint.pt"))
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    interrupt = true;
  });
  EXPECT_THROW(Adapt(o), Interrupted);
  done = true;
  user.join();
  ASSERT_TRUE(fs::exists(o.output_dir + "/progress.json"));
  EXPECT_FALSE(fs::exists(o.output_dir + "/model.md"));  // not a result yet
  const std::string records = o.output_dir + "/round-1/pseudo/records.jsonl";
  const auto labelled_at = fs::last_write_time(records);
  // Asked again without --resume: refused, nothing touched.
  interrupt = false;
  EXPECT_THROW(Adapt(o), ConfigError);
  o.resume = true;
  AdaptOptions elsewhere = o;  // a resume of another drive is refused
  elsewhere.input = t.dir + "/drive/sequence.mp4";
  EXPECT_THROW(Adapt(elsewhere), ConfigError);
  AdaptOptions more_guards = o;  // nor one with other guard sets than its base was scored on
  more_guards.guard_seg = {"cwfid:" + test::SharedData("cwfid") + ":test"};
  try {
    Adapt(more_guards);
    FAIL() << "a resume with other guard sets was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1 guard sets, the config now names 2"));
  }
  const AdaptReport resumed = Adapt(o);
  EXPECT_EQ(fs::last_write_time(records), labelled_at);  // not labelled again
  EXPECT_EQ(resumed.rounds[0].pseudo.kept, straight.rounds[0].pseudo.kept);
  EXPECT_EQ(resumed.rounds[0].iterations, 3);
  EXPECT_EQ(resumed.decision.keep_adapted, straight.decision.keep_adapted);
  EXPECT_EQ(resumed.decision.reason, straight.decision.reason);
  EXPECT_EQ(resumed.base.lane_frames, straight.base.lane_frames);
  ASSERT_EQ(resumed.candidates.size(), straight.candidates.size());
  EXPECT_EQ(resumed.candidates.back().measures.guard_scores, straight.candidates.back().measures.guard_scores);
  const FusedModelFile a = LoadFusedModel(t.dir + "/straight/round-1/checkpoints/last.agronav");
  const FusedModelFile b = LoadFusedModel(o.output_dir + "/round-1/checkpoints/last.agronav");
  for (const auto& p : a.network->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), b.network->named_parameters()[p.key()])) << p.key();
  for (const auto& buffer : a.network->named_buffers())
    EXPECT_TRUE(torch::equal(buffer.value(), b.network->named_buffers()[buffer.key()])) << buffer.key();
}

}  // namespace
}  // namespace agronav
