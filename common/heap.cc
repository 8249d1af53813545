#include "common/heap.h"

#include <cstdlib>  // defines __GLIBC__ on glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace wf {

bool KeepFreedHeapMemory() {
#if defined(__GLIBC__)
  // Blocks up to 512 MiB come from the heap (no mmap per image), and the heap's free top is never
  // trimmed back to the kernel. Setting either also turns off glibc's adaptive thresholds.
  constexpr int kLarge = 512 << 20;
  return mallopt(M_MMAP_THRESHOLD, kLarge) == 1 && mallopt(M_TRIM_THRESHOLD, kLarge) == 1;
#else
  return false;
#endif
}

}  // namespace wf
