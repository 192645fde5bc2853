// Thread pools of the libraries above core (libtorch's, through agronav_nn),
// which ConfigureThreads sets too once they are in the process: core itself
// links no torch.
#pragma once

namespace agronav {

// Called as such a library loads: `set_threads` runs now with the count
// ConfigureThreads last set (if any), and on every later call. Returns true.
bool RegisterThreadPool(void (*set_threads)(int));

}  // namespace agronav
