# agronav train lines --config configs/train_lines_crdld_overlay.yaml
#
# Crop-row lines on CRDLD (row masks -> straight row lines, docs/datasets.md),
# the paper's raw-versus-overlay comparison: this config trains on the
# overlays (image blended with the classical excess-green mask); configs/train_lines_crdld_raw.yaml on raw images.
# The two differ only in `input`. Validation: CRDLD ids ending in 7.
backbone: mobilenetv2
numangle: 100
numrho: 100
input_size: [400, 400]
input: overlay
overlay: {method: classical}   # with input: overlay; or learned (seg_model: models/....agronav), or labels (the set's class masks: synthetic sets)
line_kind: row
train: ["crdld:../shared/data/crdld-train:train"]
validation: ["crdld:../shared/data/crdld-train:val"]
iterations: 500            # ~10.7 epochs of 375 images at batch 8
batch_size: 8
lr: 0.0002
flip: true
prior_bias: true           # fusion bias starts at the logit of the targets' mean (from scratch; the reference starts from ImageNet)
threshold: 0.1             # Agronav's decoding threshold
validate_every: 100
checkpoint_every: 50
seed: 1997
output_dir: runs/lines-crdld-overlay
