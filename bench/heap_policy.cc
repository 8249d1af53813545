#include "bench/heap_policy.h"

#include <cstdlib>

#include "common/heap.h"

namespace {

// Before main: the benchmarks' own allocations all come after it.
const bool kKept = std::getenv("WAYFINDER_DEFAULT_HEAP") == nullptr && wf::KeepFreedHeapMemory();

}  // namespace

bool BenchHeapKept() { return kKept; }
