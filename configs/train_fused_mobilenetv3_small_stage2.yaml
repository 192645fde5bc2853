# agronav train fused --config configs/train_fused_mobilenetv3_small_stage2.yaml
#
# The second stage of the default model (models/nav-fused-mobilenetv3-small.md):
# it starts from the first stage's best model
# (configs/train_fused_mobilenetv3_small.yaml, runs/fused-mobilenetv3-small)
# and trains on with a lower peak rate, because the first stage's validation
# curve was still rising when its schedule ended. The top-down vegetation
# sets (CWFID, Peanut) weigh twice what they did: their IoU fell over the
# first stage while the row sets took over.
architecture: fused-mobilenetv3-small
init_from: runs/fused-mobilenetv3-small/best.agronav
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 2.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused:train", weight: 1.0}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.5}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.5}
validation:
  lines: ["crdld:../shared/data/crdld-train:val", "synth:data/synth-fused:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test", "perspective-veg:../shared/data/perspective-veg"]
iterations: 2400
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
validate_every: 200
checkpoint_every: 100
seed: 2027
output_dir: runs/fused-mobilenetv3-small-stage2
