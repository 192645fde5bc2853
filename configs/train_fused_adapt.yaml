# The stage `agronav adapt` trains (configs/adapt.yaml names it): on from
# the base model (init_from is set by adapt), the pseudo-labelled frames of
# the user's field added as a source by adapt, and a replay of the default
# model's recipe (configs/train_fused_mobilenetv3_small_os16_hough_context.yaml)
# so that the fields it knew stay as good. Make the replay's synthetic data
# once (a few minutes):
#   agronav synth --count 3000 --out data/synth-fused --preset mixed --seed 7
#   agronav synth --count 1500 --out data/synth-hazards --preset ground --seed 31 --hazards
# A short stage at a third of the recipe's learning rate: adaptation moves
# the model towards one field, not away from the others. CWFID and Peanut
# keep the recipe's weights (0.25 each lost 0.03 of their vegetation IoU in
# a leave-CRDLD-out adaptation: docs/results.md, session 28).
architecture: fused-mobilenetv3-small-os16-hough-context
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 1.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused:train", weight: 1.0}
  - {dataset: "synth:data/synth-hazards:train", weight: 0.5}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.5}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.5}
class_weights: {human: 3.0, vehicle: 2.0}
validation:
  lines: ["crdld:../shared/data/crdld-train:val"]
  seg: ["cwfid:../shared/data/cwfid:test"]
iterations: 600
batch_size: 8
optimizer: {lr: 0.0001, weight_decay: 0.0001, warmup: 25, poly_power: 0.9, min_lr: 0.000005}
line_loss_weight: 10
weight_average: 0.99
augment:
  crop_probability: 0.6
  crop_min_scale: 0.55
  flip: true
  photometric: true
  low_resolution_probability: 0.25
  blur_probability: 0.2
  jpeg_probability: 0.3
max_side: 640
threshold: 0.1
validate_every: 100000
checkpoint_every: 25
seed: 2071
output_dir: adapted/checkpoints
