# agronav train fused --config configs/train_fused_mobilenetv3_small_os16_cab.yaml
#
# The stride-16 model's second stage: the same data as its first
# (configs/train_fused_mobilenetv3_small_os16.yaml) plus views from tractor
# cabs and tall robots (agronav synth --preset cab: 0.9-3 m up, pitched
# down less than half the field of view: the horizon in view), where the
# first stage finds too few rows among the far ones crowded together
# (models/nav-fused-mobilenetv3-small-os16.md).
architecture: fused-mobilenetv3-small-os16
init_from: models/nav-fused-mobilenetv3-small-os16.agronav
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 2.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused:train", weight: 1.0}
  - {dataset: "synth:data/synth-cab:train", weight: 1.0}
  - {dataset: "synth:data/synth-hazards:train", weight: 0.75}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.5}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.5}
class_weights: {human: 3.0, vehicle: 2.0}
validation:
  lines: ["crdld:../shared/data/crdld-train:val", "synth:data/synth-fused:val", "synth:data/synth-cab:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test", "perspective-veg:../shared/data/perspective-veg"]
  hazards: ["agroscapes:data/synth-hazards:val"]
iterations: 1500
batch_size: 8
optimizer: {lr: 0.0002, weight_decay: 0.0001, warmup: 50, poly_power: 0.9, min_lr: 0.000005}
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
seed: 2030
output_dir: runs/fused-mobilenetv3-small-os16-cab
