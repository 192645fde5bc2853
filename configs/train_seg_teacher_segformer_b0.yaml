# agronav train seg --config configs/train_seg_teacher_segformer_b0.yaml
#
# The teacher of the domain-adaptation recipe (the paper's ViT-Adapter role):
# a SegFormer-B0 transformer trained on what has labels (synthetic fields with
# every class, then the real manual labels), to label unlabelled field frames
# with `agronav pseudo-label`. Make the synthetic fields first:
#   agronav synth --count 1500 --out data/synth-mixed --preset mixed --seed 1
# Then label CRDLD's training frames (configs/train_seg_student_pseudo.yaml).
architecture: segformer-b0
classes: adaptation
stages:
  - name: synthetic
    iterations: 1200
    lr: 0.01
    sources:
      - {dataset: "agroscapes:data/synth-mixed:train", weight: 1.0}
  - name: manual
    iterations: 600
    lr: 0.01
    sources:
      - {dataset: "cwfid:../shared/data/cwfid:train", weight: 1.0}
      - {dataset: "peanut:../shared/data/peanut:train", weight: 1.0}
      - {dataset: "agroscapes:data/synth-mixed:train", weight: 0.5}
validation:
  - "cwfid:../shared/data/cwfid:test"
  - "peanut:../shared/data/peanut:test"
batch_size: 8
crop: [256, 256]
base_short_side: 360
scale: [0.5, 2.0]
cat_max_ratio: 0.75
flip: true
photometric: true
optimizer: {momentum: 0.9, weight_decay: 0.0005, poly_power: 0.9, min_lr: 0.0001}
class_weights: []
validate_every: 300
checkpoint_every: 50
validation_width: 512
seed: 0
output_dir: runs/seg-teacher-b0
