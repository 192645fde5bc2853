# Issue 38's leave-CRDLD-out measurement (scripts/adapt_leave_crdld_out.sh):
#   agronav adapt --input CRDLD_TRAIN_IMAGES --output OUT --model BASE_WITHOUT_CRDLD \
#     --config configs/adapt_leave_crdld_out.yaml --leave-out crdld
# configs/adapt.yaml with three rounds and the textured replay of a base
# trained on the textured fields.
# The stage: its schedule and the replay of the base recipe's data.
training: train_fused_adapt_textured.yaml   # beside this file
pseudo_weight: 2.0        # the field's pseudo-labelled frames against the replay
minutes: 24               # training time at most (8 a round)
adapt_share: 0.6          # the drive's first 60% adapts, the last 40% checks (split by time)
min_frames: 20            # a shorter input is refused
min_trusted_frames: 10    # fewer trusted frames: nothing to learn, the base stays (or the rounds end)
rounds: 3                 # each round labels the frames again (41 -> 87 -> 127 trusted of 225)
# Which rows the base is sure of (pseudo_label.hpp); fixed, not tuned per field.
pseudo_labels: {candidate_threshold: 0.05, min_seen_rows: 3, min_explained_share: 0.7, every: 1}
# The adapted model may lose at most max_loss on each (rows F, vegetation IoU).
guards:
  lines: ["crdld:../shared/data/crdld-train:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test"]
  max_loss: 0.02
  # The adapted weights' share in a blend with the base's, judged in turn
  # (the first the rule keeps is written): 1 is the stage's model itself.
  blend_shares: [1.0, 0.5]
