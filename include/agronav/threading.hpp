// One place that sets the worker threads of libtorch and OpenCV. libtorch
// starts with a single thread on our targets, so every command calls this.
#pragma once

namespace agronav {

// The machine's core count (at least 1).
int AvailableCores();

// The most threads ConfigureThreads accepts: 4 per core, at least 16 (more
// only oversubscribes the cores, and a huge count makes the thread pools
// hang while they start).
int MaxThreads();

// Sets libtorch's intra-op threads and OpenCV's threads to `threads`
// (0 = AvailableCores()); returns the number set. Throws ConfigError outside
// [0, MaxThreads()].
int ConfigureThreads(int threads);

}  // namespace agronav
