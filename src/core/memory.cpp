#include "agronav/memory.hpp"

#include <malloc.h>

namespace agronav {

void KeepFreedMemory() {
  // No mappings of their own for large blocks: every block comes from the
  // heap, whose free top goes back to the system only above 1 GB.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace agronav
