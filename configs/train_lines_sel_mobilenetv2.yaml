# agronav train lines --config configs/train_lines_sel_mobilenetv2.yaml
#
# The Deep Hough Transform recipe (algorithms.md, section 3) on the SEL
# semantic-line set: 400x400 input, 100x100 bins, BCE with logits, Adam
# 2e-4 at a constant rate, horizontal flip. Validation: SEL ids ending in 0
# (docs/datasets.md), scored by the mean F over the 99 EA thresholds.
backbone: mobilenetv2      # mobilenetv2 | resnet18 | resnet50 (the reference)
numangle: 100
numrho: 100
input_size: [400, 400]     # [height, width]
input: raw                 # raw | overlay (SEL is generic photos: no overlay)
train: ["sel:../shared/data/sel-train:train"]
validation: ["sel:../shared/data/sel-train:val"]
iterations: 1500           # ~8.6 epochs of 1388 images at batch 8 (the reference: 30)
batch_size: 8
lr: 0.0002
flip: true
prior_bias: true           # fusion bias starts at the logit of the targets' mean (from scratch; the reference starts from ImageNet)
threshold: 0.01            # the DHT paper's decoding threshold for SEL
validate_every: 250
checkpoint_every: 100
seed: 1997
output_dir: runs/lines-sel-mobilenetv2
