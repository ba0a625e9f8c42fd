#pragma once
// Process-wide allocator policy for processes that run large solves.
//
// MUMPS, inside Ipopt, allocates its factor workspace (megabytes at N = 800 intervals) for every
// factorisation and frees it afterwards. glibc serves large blocks by mmap and unmaps them on
// free, and trims the top of the heap; the next factorisation then page-faults the whole
// workspace in again, kernel time that grows with the factor (the measurement at N = 800:
// benchmarks/RESULTS.md, "Allocator policy").
// Programs that solve (the CLI, the benchmarks) call this once at start; a program that embeds
// the library decides for its own process.

namespace atshift {

/// Keeps freed memory in the process: large blocks come from the heap (up to glibc's 32 MB
/// ceiling for that threshold) and the heap is not trimmed. Returns false where the C library
/// offers no such control (non-glibc); nothing changes then.
bool keepFreedMemoryInProcess();

}  // namespace atshift
