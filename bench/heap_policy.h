// Every benchmark program runs with the wayfinder program's heap policy (common/heap.h), so that its
// figures are the program's: linked into each by wayfinder_bench() in bench/CMakeLists.txt. With
// WAYFINDER_DEFAULT_HEAP=1 in the environment, glibc's defaults instead (for comparison).
#pragma once

// Whether the policy is on in this process.
bool BenchHeapKept();
