// Process-wide heap policy for the long-running programs (the CLI, the benchmarks).
#pragma once

namespace wf {

// Serves large buffers from the heap and keeps freed heap memory for reuse instead of handing it back
// to the kernel. Every pass over a 4-megapixel plan, and every camera frame, allocates fresh images;
// by default glibc maps big blocks on demand and unmaps them on free, so each pass pays a page fault
// per 4 KiB on first touch. In this project's VMs that was about a third of a plan parse (130 of
// 490 ms). The price: the process keeps its peak memory instead of shrinking after it.
//
// Call once, first thing in main (or from a static initialiser) before large allocations. Returns
// false where the C library does not take the settings (a non-glibc libc); nothing else changes then.
bool KeepFreedHeapMemory();

}  // namespace wf
