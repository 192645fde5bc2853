# agronav train fused --config configs/train_fused_mobilenetv3_small.yaml
#
# The default model (models/nav-fused-mobilenetv3-small.md): one network for
# the segmentation and both line kinds, from scratch, on everything the
# project has. Make the synthetic fields first:
#   agronav synth --count 3000 --out data/synth-fused --preset mixed --seed 7
# Sources supervise what they have: CRDLD its crop rows, the synthetic fields
# classes, rows and lane boundaries, CWFID and Peanut their vegetation masks;
# CRDLD frames also learn soil / vegetation / sky from excess-green
# pseudo-labels, and weigh twice (the only real row set).
# Validation holds out whole sets besides the splits: perspective-veg (two
# ground-level views of another crop) is never trained on.
architecture: fused-mobilenetv3-small
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 2.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused:train", weight: 1.0}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.25}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.25}
validation:
  lines: ["crdld:../shared/data/crdld-train:val", "synth:data/synth-fused:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test", "perspective-veg:../shared/data/perspective-veg"]
iterations: 3400
batch_size: 8
optimizer: {lr: 0.001, weight_decay: 0.0001, warmup: 200, poly_power: 0.9, min_lr: 0.00001}
line_loss_weight: 10
weight_average: 0.998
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
validate_every: 250
checkpoint_every: 100
seed: 2026
output_dir: runs/fused-mobilenetv3-small
