// One place that sets the worker threads of libtorch and OpenCV. libtorch
// starts with a single thread on our targets, so every command calls this.
#pragma once

namespace agronav {

// The machine's core count (at least 1).
int AvailableCores();

// Sets libtorch's intra-op threads and OpenCV's threads to `threads`
// (0 = AvailableCores()); returns the number set. Throws ConfigError for < 0.
int ConfigureThreads(int threads);

}  // namespace agronav
