# The stage of issue 38's leave-CRDLD-out measurement (configs/
# adapt_leave_crdld_out.yaml; scripts/adapt_leave_crdld_out.sh): the base
# was trained on the textured synthetic fields, so the replay is its
# recipe's (textured fields, CWFID, Peanut; CRDLD is left out by the
# command), at three times the shipped stage's learning rate and in
# rounds of 400 iterations (docs/results.md, session 29). Make the
# textured fields once:
#   agronav synth --count 3000 --out data/synth-fused-textured --preset mixed --seed 7 \
#     --textures cwfid:../shared/data/cwfid:train peanut:../shared/data/peanut:train dpa-maize:../shared/data/dpa-maize:train
# (adapt trains the base's own network whatever this names)
architecture: fused-mobilenetv3-small
numangle: 100
numrho: 100
input_size: [320, 320]
default_line_kind: row
sources:
  - {dataset: "crdld:../shared/data/crdld-train:train", weight: 1.0, pseudo_labels: excess-green}
  - {dataset: "synth:data/synth-fused-textured:train", weight: 1.0}
  - {dataset: "cwfid:../shared/data/cwfid:train", weight: 0.5}
  - {dataset: "peanut:../shared/data/peanut:train", weight: 0.5}
class_weights: {human: 3.0, vehicle: 2.0}
validation:
  lines: ["crdld:../shared/data/crdld-train:val"]
  seg: ["cwfid:../shared/data/cwfid:test"]
iterations: 400
batch_size: 8
optimizer: {lr: 0.0003, weight_decay: 0.0001, warmup: 25, poly_power: 0.9, min_lr: 0.000005}
line_loss_weight: 10
weight_average: 0.99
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
validate_every: 100000
checkpoint_every: 25
seed: 2071
output_dir: adapted/checkpoints
