#!/usr/bin/env python3
"""Independent reference for agronav's MobileNetV3 LR-ASPP networks (Large and
Small, the mmsegmentation variant of algorithms.md section 6), in Debian's
python3-torch, written from that description and mmseg's layer tables apart
from the C++ code: plain eval-mode layers, BatchNorm unfolded, NCHW, float32.

It reads an agronav model file (the torch archive's `weights/...` buffers), a
raw float32 input [1, 3, H, W] and agronav's raw float32 logits [1, C, H, W]
for that input (written by tests/seg/lraspp_reference_test.cpp after its own
inference form: folded norms, merged head, NHWC, its own kernels), computes
the logits here and compares.

Known deviation from mmseg, kept here as in agronav: the stem's padding is
symmetric (mmseg pads TF-style, which only matters for mmseg's weights).

Usage: lraspp_reference.py MODEL ARCH H W CLASSES INPUT LOGITS
Exit 0: relative L2 error below 1e-5 (printed; float32 re-association gives
about 2e-7); 1: above; 77: no torch. Checked to fail: one dilation wrong
gives 6e-4, align_corners = True 4e-2. Loose spot: with random weights the
head's gate is nearly flat over the map (a constant gate scores 5e-6), so its
pooling window and stride are checked only loosely.
"""
import sys

try:
    import torch
    import torch.nn.functional as F
except ImportError:
    print("python3-torch is not installed")
    sys.exit(77)

# mmseg MobileNetV3 tables: kernel, expanded channels, out channels, SE, activation, stride.
LARGE = [(3, 16, 16, False, "relu", 1), (3, 64, 24, False, "relu", 2), (3, 72, 24, False, "relu", 1),
         (5, 72, 40, True, "relu", 2), (5, 120, 40, True, "relu", 1), (5, 120, 40, True, "relu", 1),
         (3, 240, 80, False, "hswish", 2), (3, 200, 80, False, "hswish", 1), (3, 184, 80, False, "hswish", 1),
         (3, 184, 80, False, "hswish", 1), (3, 480, 112, True, "hswish", 1), (3, 672, 112, True, "hswish", 1),
         (5, 672, 160, True, "hswish", 2), (5, 960, 160, True, "hswish", 1), (5, 960, 160, True, "hswish", 1)]
SMALL = [(3, 16, 16, True, "relu", 2), (3, 72, 24, False, "relu", 2), (3, 88, 24, False, "relu", 1),
         (5, 96, 40, True, "hswish", 2), (5, 240, 40, True, "hswish", 1), (5, 240, 40, True, "hswish", 1),
         (5, 120, 48, True, "hswish", 1), (5, 144, 48, True, "hswish", 1), (5, 288, 96, True, "hswish", 2),
         (5, 576, 96, True, "hswish", 1), (5, 576, 96, True, "hswish", 1)]


def act(x, name):
    return {"relu": F.relu, "hswish": F.hardswish, "hsigmoid": F.hardsigmoid, "none": lambda v: v}[name](x)


class Weights:
    def __init__(self, path):
        archive = torch.jit.load(path)
        self.w = {k[len("weights/"):]: v.float() for k, v in archive.named_buffers() if k.startswith("weights/")}

    def conv(self, x, name, stride=1, dilation=1, groups=1, bias=False):
        w = self.w[name + ".weight"]
        pad = (w.shape[-1] - 1) // 2 * dilation
        return F.conv2d(x, w, self.w[name + ".bias"] if bias else None, stride, pad, dilation, groups)

    def bn(self, x, name):
        return F.batch_norm(x, self.w[name + ".running_mean"], self.w[name + ".running_var"],
                            self.w[name + ".weight"], self.w[name + ".bias"], False, 0.0, 1e-5)

    def conv_bn_act(self, x, name, a, **kw):
        return act(self.bn(self.conv(x, name + ".conv", **kw), name + ".bn"), a)


def backbone(W, x, arch):
    table = LARGE if arch == "large" else SMALL
    # mmseg's d8 variant: these layers lose their stride; dilation 2 from the
    # first, 4 from the second (counting the stem as layer 0).
    first, second = (7, 13) if arch == "large" else (4, 9)
    out_indices = (1, 3, 16) if arch == "large" else (0, 1, 12)
    outs = []
    x = W.conv_bn_act(x, "backbone.layers.0", "hswish", stride=2)
    if 0 in out_indices:
        outs.append(x)
    in_ch = 16
    for i, (k, mid, out, se, a, stride) in enumerate(table, start=1):
        dilation = 4 if i >= second else 2 if i >= first else 1
        if i in (first, second):
            stride = 1
        name = f"backbone.layers.{i}"
        y = x
        if mid != in_ch:
            y = W.conv_bn_act(y, name + ".expand_conv", a)
        y = W.conv_bn_act(y, name + ".depthwise_conv", a, stride=stride, dilation=dilation, groups=mid)
        if se:
            s = F.adaptive_avg_pool2d(y, 1)
            s = F.relu(W.conv(s, name + ".se.conv1.conv", bias=True))
            s = F.hardsigmoid(W.conv(s, name + ".se.conv2.conv", bias=True))
            y = y * s
        y = W.bn(W.conv(y, name + ".linear_conv.conv"), name + ".linear_conv.bn")
        x = x + y if (stride == 1 and in_ch == out) else y
        in_ch = out
        if i in out_indices:
            outs.append(x)
    last = len(table) + 1
    x = W.conv_bn_act(x, f"backbone.layers.{last}", "hswish")
    if last in out_indices:
        outs.append(x)
    return outs


def up(x, size):
    return F.interpolate(x, size=size, mode="bilinear", align_corners=False)


def head(W, feats):
    f2, f4, f8 = feats
    h = "decode_head."
    pooled = F.avg_pool2d(f8, (min(49, f8.shape[2]), min(49, f8.shape[3])), (16, 20))
    gate = torch.sigmoid(W.conv(pooled, h + "image_pool.conv"))
    x = W.conv_bn_act(f8, h + "aspp_conv", "relu") * up(gate, f8.shape[2:])
    x = W.conv(x, h + "conv_up_input", bias=True)
    x = torch.cat([up(x, f4.shape[2:]), W.conv(f4, h + "convs1")], 1)
    x = W.conv_bn_act(x, h + "conv_ups1", "relu")
    x = torch.cat([up(x, f2.shape[2:]), W.conv(f2, h + "convs0")], 1)
    x = W.conv_bn_act(x, h + "conv_ups0", "relu")
    return W.conv(x, h + "conv_seg", bias=True)


def main():
    model, arch, h, w, classes, input_path, logits_path = sys.argv[1:8]
    h, w, classes = int(h), int(w), int(classes)
    W = Weights(model)
    x = torch.from_file(input_path, size=3 * h * w, dtype=torch.float32).view(1, 3, h, w)
    theirs = torch.from_file(logits_path, size=classes * h * w, dtype=torch.float32).view(1, classes, h, w)
    with torch.no_grad():
        ours = up(head(W, backbone(W, x, arch)), (h, w))
    error = ((ours - theirs).norm() / ours.norm()).item()
    agree = (ours.argmax(1) == theirs.argmax(1)).float().mean().item()
    print(f"{arch}: relative L2 error {error:.2e}, argmax agreement {agree:.5f}")
    sys.exit(0 if error < 1e-5 else 1)


if __name__ == "__main__":
    main()
