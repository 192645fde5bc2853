// Internal: which loop a hand-written inference kernel runs, so that the
// tests exercise each on a CPU that has the fastest.
#pragma once

namespace agronav::nn {

// kFastest: AVX-512 where the CPU has it; kPortable: the plain loop that
// CPUs without it run.
enum class KernelLoop { kFastest, kPortable };

}  // namespace agronav::nn
