# agronav train fused --config configs/train_fused_mobilenetv3_small_os16_hough_context_fields_textured.yaml
#
# Issue 37's second stage towards any field: the first fields stage
# (..._fields.yaml) learned canopy, mulch, seedlings and DPA maize but lost
# on CRDLD, CWFID and perspective-veg. This one starts from the default
# again with surfaces textured from real training images, wide lenses, half
# the learning rate and the real sets weighed more. Make the data first:
#   agronav synth --count 3000 --out data/synth-fused-textured --preset mixed --seed 7 \
#     --textures cwfid:../shared/data/cwfid:train peanut:../shared/data/peanut:train dpa-maize:../shared/data/dpa-maize:train
#   agronav synth --count 1500 --out data/synth-hazards --preset ground --seed 31 --hazards
#   agronav synth --count 2400 --out data/synth-fields-tex --preset mixed --field mixed --seed 41 --lens-distortion 0.1 --textures (as above)
#   agronav synth --count 1200 --out data/synth-fields-cab-tex --preset cab --field mixed --seed 43 --lens-distortion 0.1 --textures (as above)
architecture: fused-mobilenetv3-small-os16-hough-context
init_from: models/nav-fused-mobilenetv3-small-os16-hough-context.agronav
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 3.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused-textured:train", weight: 1.0}
  - {dataset: "synth:data/synth-hazards:train", weight: 0.75}
  - {dataset: "synth:data/synth-fields-tex:train", weight: 1.5}
  - {dataset: "synth:data/synth-fields-cab-tex:train", weight: 1.0}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.75}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.75}
  - {dataset: "dpa-maize:../shared/data/dpa-maize:train", weight: 0.5}
class_weights: {human: 3.0, vehicle: 2.0}
validation:
  lines: ["crdld:../shared/data/crdld-train:val", "synth:data/synth-fields-tex:val", "synth:data/synth-fields-cab-tex:val"]
  seg: ["cwfid:../shared/data/cwfid:test", "peanut:../shared/data/peanut:test", "perspective-veg:../shared/data/perspective-veg", "dpa-maize:../shared/data/dpa-maize:test"]
  hazards: ["agroscapes:data/synth-hazards:val"]
iterations: 1800
batch_size: 8
optimizer: {lr: 0.0001, weight_decay: 0.0001, warmup: 100, poly_power: 0.9, min_lr: 0.000005}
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
validate_every: 300
checkpoint_every: 100
seed: 2051
output_dir: runs/fused-fields-tex
