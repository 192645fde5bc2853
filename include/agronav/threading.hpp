// One place that sets the worker threads of OpenCV and, once the learned
// models are in the process, of libtorch. libtorch starts with a single
// thread on our targets, so every command calls this.
#pragma once

namespace agronav {

// The machine's core count (at least 1).
int AvailableCores();

// The most threads ConfigureThreads accepts: 4 per core, at least 16 (more
// only oversubscribes the cores, and a huge count makes the thread pools
// hang while they start).
int MaxThreads();

// Sets OpenCV's threads and libtorch's intra-op threads to `threads`
// (0 = AvailableCores()); returns the number set. Throws ConfigError outside
// [0, MaxThreads()]. libtorch, loaded later (a learned model's first Load),
// starts with the number set last.
int ConfigureThreads(int threads);

// The number ConfigureThreads set last; 0 before its first call.
int ConfiguredThreads();

}  // namespace agronav
