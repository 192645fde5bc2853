# agronav train fused --config configs/train_fused_mobilenetv3_small_stage3.yaml
#
# The third stage of the default model (models/nav-fused-mobilenetv3-small.md):
# it starts from the second stage's best model
# (configs/train_fused_mobilenetv3_small_stage2.yaml, whose row and
# vegetation curves had flattened) and teaches the classes the stops read.
# People and vehicles were rare and far in the synthetic fields (0.1% of the
# pixels) and the second stage never predicted them; here a set with a
# person or a vehicle in or near the path of every frame joins the mix
# (agronav synth --hazards), their classes weigh more in the cross-entropy,
# and their IoU on that set's validation split joins the metric.
architecture: fused-mobilenetv3-small
init_from: runs/fused-mobilenetv3-small-stage2/best.agronav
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
iterations: 1500
batch_size: 8
optimizer: {lr: 0.0002, weight_decay: 0.0001, warmup: 100, poly_power: 0.9, min_lr: 0.000005}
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
seed: 2028
output_dir: runs/fused-mobilenetv3-small-stage3
