// Process-wide set-up for a program that embeds agronav: once, at start,
// before the first model is loaded (libtorch and oneDNN fix their kernels
// when they first run). The agronav program calls it in main().
//
//   const agronav::ProcessSettings s = agronav::SetUpProcess({});
//   std::fprintf(stderr, "%s, %d threads\n", s.report.c_str(), s.threads);
//
// Without it, agronav runs correctly but slower: libtorch starts with one
// thread on our targets, large frames pay for fresh memory every frame
// (memory.hpp) and libtorch keeps its AVX-512 element-wise kernels off.
// Precisions the CPU would emulate fall back by themselves (Pipeline).
#pragma once

#include <string>

#include "agronav/cpu_isa.hpp"

namespace agronav {

struct ProcessOptions {
  // libtorch's and OpenCV's worker threads (threading.hpp); 0 = every core.
  // ConfigureThreads changes it later, between frames.
  int threads = 0;
  // Keep freed memory in the process (memory.hpp): 1280x720 frames 25% faster.
  bool keep_freed_memory = true;
  // The highest kernel route: portable, avx2 or avx512 (cpu_isa.hpp); empty:
  // $AGRONAV_ISA, else the CPU's best.
  std::string isa;
};

struct ProcessSettings {
  int threads = 0;    // as set
  Isa isa = Isa::kPortable;  // the route the kernels take
  std::string report;        // IsaReport(): the CPU, its ISA, the route
};

// Throws ConfigError for a bad value, or when `isa` asks for a route other
// than the one an earlier call (or a model already run) has fixed.
ProcessSettings SetUpProcess(const ProcessOptions& options);

}  // namespace agronav
