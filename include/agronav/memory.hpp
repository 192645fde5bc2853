// Process-wide memory settings for inference, called once at start.
#pragma once

namespace agronav {

// libtorch frees each feature map after use and allocates it anew for the
// next frame. glibc serves blocks above its threshold with fresh mappings and
// gives freed memory back to the system, so every frame the kernel faults in
// and zeroes the same pages again: measured, 2.4 million page faults in one
// `agronav bench seg` of MobileNetV3 (160 thousand without them) and
// 1280x720 frames 25% slower. Keeps freed memory in the process (the heap
// grows to the largest frame's working set and stays there).
void KeepFreedMemory();

}  // namespace agronav
