#include "agronav/memory.hpp"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace agronav {
namespace {

// A block far above glibc's default mapping threshold (128 KB, at most
// 32 MB) comes from the heap, and the heap keeps it once freed.
TEST(KeepFreedMemory, LargeBlocksStayInTheHeap) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's allocator replaces glibc's, whose policy this is";
#endif
  KeepFreedMemory();
  constexpr size_t kBytes = 64u << 20;
  const size_t mapped_before = mallinfo2().hblkhd;
  char* block = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "the block got a mapping of its own";
  const size_t heap_in_use = mallinfo2().arena;
  EXPECT_GE(heap_in_use, kBytes);
  std::free(block);
  EXPECT_EQ(mallinfo2().arena, heap_in_use) << "the freed block went back to the system";
}

}  // namespace
}  // namespace agronav
