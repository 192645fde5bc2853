# agronav train seg --config configs/train_seg_mobilenetv3_small.yaml
# (the recipe of train_seg_mobilenetv3.yaml with MobileNetV3-Small and 1400
# iterations instead of 6000, to fit a few CPU hours; models/seg-mobilenetv3-small.md)
#
# The paper's two-stage recipe on data this project has: stage 1 on many
# synthetic fields (every class labelled exactly; make them first with
#   agronav synth --count 1500 --out data/synth-mixed --preset mixed --seed 1),
# stage 2 fine-tuning on the real manual labels (CWFID and Peanut train
# splits: soil, crop, weed). Validation: the held-out real test splits.
# With pseudo-labels (agronav pseudo-label), put them in stage 1 instead.
architecture: mobilenetv3-small-lraspp
classes: adaptation                      # 8 classes: soil, vegetation, sky, human, vehicle, building, fence, other
stages:
  - name: synthetic
    iterations: 900
    lr: 0.01
    sources:
      - {dataset: "agroscapes:data/synth-mixed:train", weight: 1.0}
  - name: manual
    iterations: 500
    lr: 0.01
    sources:
      - {dataset: "cwfid:../shared/data/cwfid:train", weight: 1.0}
      - {dataset: "peanut:../shared/data/peanut:train", weight: 1.0}
      - {dataset: "agroscapes:data/synth-mixed:train", weight: 0.5}   # keeps sky, people, vehicles in view
validation:
  - "cwfid:../shared/data/cwfid:test"
  - "peanut:../shared/data/peanut:test"
batch_size: 8
crop: [256, 256]
base_short_side: 360      # images are first brought to this scale
scale: [0.5, 2.0]         # then rescaled at random (the reference's ratio range)
cat_max_ratio: 0.75
flip: true
photometric: true
optimizer: {momentum: 0.9, weight_decay: 0.0005, poly_power: 0.9, min_lr: 0.0001}
class_weights: []
validate_every: 200
checkpoint_every: 100
validation_width: 512
seed: 0
output_dir: runs/seg-mobilenetv3-small
