// A model for the user's own field from an unlabelled drive through it
// (the paper's domain adaptation, on the robot's CPU):
//
//   agronav adapt --input drive.mp4 --output adapted/ [--model BASE] [--minutes 20] [--config configs/adapt.yaml]
//
// The drive is split by time: its first part (adapt_share) is labelled by
// the base model made stronger (pseudo_label.hpp: rows it is sure of, one
// lattice over several looks; classes where two looks agree), a stage from
// the base trains on those labels with a replay of the base recipe's data
// (the training config's sources, so that other fields stay as good), and
// the stage labels them again for the next round; its last part checks. The adapted model is kept only when, on the check
// frames, it finds a lane in no fewer frames, stops in no more, steers no
// less steadily (and is better in one of them), and loses at most
// `max_loss` on each guard set (CRDLD val rows F, CWFID / Peanut vegetation
// IoU); otherwise the base stays and the card says why. Writes, in the
// output directory:
//   model.agronav   the adapted model (only when kept)
//   model.md        its card: base, frames, time, settings, every number, the decision
//   report.html     before / after on the check frames, with annotated frames side by side
//   round-N/        each round's labels (pseudo/, the pseudo-rows layout) and stage (checkpoints/, resumable)
//   check/, guards/ the runs and evaluations behind the numbers
//   progress.json   what is done so far (what --resume continues from)
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "agronav/tools/fused_training.hpp"
#include "agronav/tools/pseudo_label.hpp"

namespace agronav {

struct AdaptOptions {
  std::string input;       // a video or a folder of frames in time order
  std::string output_dir;
  std::string base_model;  // a fused model; empty: the default model
  // The stage's schedule and its replay sources (the network, init_from and
  // output_dir are the base's and set here, the pseudo-labelled frames
  // added as a source).
  FusedTrainConfig training;
  double pseudo_weight = 2.0;  // the pseudo-labelled frames' share against the replay's
  double minutes = 20;         // training time at most (all rounds)
  // Rounds of self-training: each round's model labels the adaptation
  // frames again for the next (a round that trusts too few frames ends them).
  int rounds = 2;
  double adapt_share = 0.6;    // the first share of the frames adapts, the rest checks
  int min_frames = 20;         // fewer frames in the input: refused
  int min_trusted_frames = 10; // fewer trusted adaptation frames: the base stays
  RowPseudoLabelOptions pseudo;
  std::vector<std::string> guard_lines;  // row sets: mean F of the EA score
  std::vector<std::string> guard_seg;    // segmentation sets: vegetation IoU
  double max_loss = 0.02;                // on each guard set
  // The adapted model's share of each weight, tried in turn until the rule
  // keeps one: blended back with the base (fused_blend.hpp), a model keeps
  // more of what the base knew for some of what the stage learned.
  std::vector<double> blend_shares = {1.0, 0.5};
  bool resume = false;     // continue in output_dir from its progress.json, repeating nothing done
  // Set (by Ctrl-C) to end the adaptation at its next safe point (a stage's
  // checkpoint, the end of a labelling or check run): Adapt throws
  // Interrupted and a resume loses nothing.
  const std::atomic<bool>* interrupt = nullptr;
  bool show_progress = true;

  // Throws ConfigError naming the field and the rule.
  void Validate() const;
};

// Reads configs/adapt.yaml: its keys, and `training`, the path of a fused
// training config (from the working directory, else beside this file).
AdaptOptions LoadAdaptOptions(const std::string& path);

// How a model drives over the check frames, and its guard scores.
struct AdaptMeasures {
  long long frames = 0;
  long long lane_frames = 0;  // with a lane of their own
  long long stop_frames = 0;  // drive state stop
  double heading_change_p95_deg = 0;  // the tracked heading, frame to frame
  // The lane on each frame against the lane on its mirror image (whose
  // offset and heading are negated): medians over the frames where both
  // have one. A model that reads a field right agrees with itself; a label-
  // free measure of how well, that moves as the error against truth does.
  long long mirror_frames = 0;
  double mirror_offset_p50 = 0;       // a share of the image width
  double mirror_heading_p50_deg = 0;
  std::vector<double> guard_scores;   // guard_lines, then guard_seg
};

struct AdaptDecision {
  bool keep_adapted = false;
  std::string reason;
};

// The rule (written in the card): no fewer lane frames, no more stop
// frames, a p95 heading change and a mirror disagreement (offset, heading)
// at most 10% above the base's (+0.1 deg, +0.002 W), and better in one
// (more lane frames, fewer stop frames, or one of those at least 10% lower);
// every guard score at least the base's less max_loss.
AdaptDecision DecideAdaptation(const AdaptMeasures& base, const AdaptMeasures& adapted,
                               const std::vector<std::string>& guard_names, double max_loss);

struct AdaptRound {
  RowPseudoLabelReport pseudo;  // this round's teacher on the adaptation frames
  bool trained = false;
  int iterations = 0;
  double train_seconds = 0;
};

// One model the rule judged: the adapted weights blended with the base's.
struct AdaptCandidate {
  double share = 1;  // of the adapted weights (1: the stage's model itself)
  AdaptMeasures measures;
  AdaptDecision decision;
};

struct AdaptReport {
  long long frames = 0, adapt_frames = 0, check_frames = 0;
  std::vector<AdaptRound> rounds;
  AdaptMeasures base;
  std::vector<AdaptCandidate> candidates;  // in the order judged (blend_shares), once a stage was trained
  AdaptDecision decision;  // the kept candidate's, else why the base stays
  bool trained() const { return !rounds.empty() && rounds.front().trained; }
  std::string model, card, report;  // model: empty when the base stays
};

// Throws InputError for an input that cannot be read or is too short (the
// output directory gets nothing then), ConfigError for bad options or a
// resume that names another base or input, Interrupted at the request.
AdaptReport Adapt(const AdaptOptions& options);

}  // namespace agronav
