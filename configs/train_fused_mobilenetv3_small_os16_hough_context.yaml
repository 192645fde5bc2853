# agronav train fused --config configs/train_fused_mobilenetv3_small_os16_hough_context.yaml
#
# The default model with two Hough context blocks in its line head
# (fused-mobilenetv3-small-os16-hough-context: residual separable 3x3
# convolutions, dilations 2 and 4, over both levels' votes before the
# fusion), for issue 16's CRDLD rows: the default's train F equals its val F
# (0.838 / 0.840), so the line head underfits, and decoding moved neither.
# The blocks start as the identity, so this stage starts from the default
# model and runs its own stage's recipe (the stride-8 model's third-stage
# data and weights). Make the data first:
#   agronav synth --count 3000 --out data/synth-fused --preset mixed --seed 7
#   agronav synth --count 1500 --out data/synth-hazards --preset ground --seed 31 --hazards
architecture: fused-mobilenetv3-small-os16-hough-context
init_from: models/nav-fused-mobilenetv3-small-os16.agronav
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 2.0, pseudo_labels: excess-green}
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
optimizer: {lr: 0.0003, weight_decay: 0.0001, warmup: 100, poly_power: 0.9, min_lr: 0.000005}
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
seed: 2041
output_dir: runs/fused-mobilenetv3-small-os16-hough-context
