# agronav train seg --config configs/train_seg_student_pseudo.yaml
#
# The paper's domain adaptation with a teacher: the student (MobileNetV3-Small
# LR-ASPP) trains first on the teacher's confident labels of unlabelled field
# frames (plus synthetic fields, which keep the classes CRDLD frames lack),
# then fine-tunes on the manual labels. The budget is that of
# configs/train_seg_mobilenetv3_small.yaml (900 + 500 iterations), so the two
# compare. Before it:
#   agronav train seg --config configs/train_seg_teacher_segformer_b0.yaml
#   mkdir -p data/crdld-train-frames && for f in ../shared/data/crdld-train/image/*.jpg; do
#     case $(basename $f .jpg) in *7) ;; *) ln -sf ../../$f data/crdld-train-frames/ ;; esac; done
#   agronav pseudo-label --model runs/seg-teacher-b0/last.agronav --images data/crdld-train-frames \
#     --out data/pseudo-crdld --top-fraction 0.6
# (CRDLD's validation frames, ids ending in 7, stay out: they score the rows.)
architecture: mobilenetv3-small-lraspp
classes: adaptation
stages:
  - name: pseudo
    iterations: 900
    lr: 0.01
    sources:
      - {dataset: "agroscapes:data/pseudo-crdld:train", weight: 1.0}
      - {dataset: "agroscapes:data/synth-mixed:train", weight: 0.5}
  - name: manual
    iterations: 500
    lr: 0.01
    sources:
      - {dataset: "cwfid:../shared/data/cwfid:train", weight: 1.0}
      - {dataset: "peanut:../shared/data/peanut:train", weight: 1.0}
      - {dataset: "agroscapes:data/pseudo-crdld:train", weight: 0.5}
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
validate_every: 200
checkpoint_every: 50
validation_width: 512
seed: 0
output_dir: runs/seg-student-pseudo
