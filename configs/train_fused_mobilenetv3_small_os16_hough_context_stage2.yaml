# agronav train fused --config configs/train_fused_mobilenetv3_small_os16_hough_context_stage2.yaml
#
# The default model's second stage (models/nav-fused-mobilenetv3-small-os16-hough-context.md):
# on from the first (configs/train_fused_mobilenetv3_small_os16_hough_context.yaml,
# whose last weights it reads), at half its peak rate, with CRDLD's rows
# weighed 2.5 instead of 2. Run the first stage before it.
architecture: fused-mobilenetv3-small-os16-hough-context
init_from: runs/fused-mobilenetv3-small-os16-hough-context/last.agronav
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 2.5, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused:train", weight: 1.0}
  - {dataset: "synth:data/synth-hazards:train", weight: 0.75}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.5}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.5}
class_weights: {human: 3.0, vehicle: 2.0}
validation:
  lines: ["crdld:../shared/data/crdld-train:val", "synth:data/synth-fused:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test", "perspective-veg:../shared/data/perspective-veg"]
  hazards: ["agroscapes:data/synth-hazards:val"]
iterations: 1800
batch_size: 8
optimizer: {lr: 0.00015, weight_decay: 0.0001, warmup: 100, poly_power: 0.9, min_lr: 0.000005}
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
validate_every: 150
checkpoint_every: 100
seed: 2043
output_dir: runs/fused-mobilenetv3-small-os16-hough-context-stage2
