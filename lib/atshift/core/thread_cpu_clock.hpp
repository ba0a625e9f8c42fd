#pragma once
// The CPU time of the calling thread: what a solve's time limit and a result's time budget
// are counted in. Not wall time, which a loaded machine stretches (a sweep beside a build buys
// fewer iterations with the same budget), and not the process's CPU time
// (getrusage, Ipopt's max_cpu_time), which would count every thread of a parallel sweep.
// The solve runs in its calling thread: MUMPS is Debian's sequential build and the BLAS
// single-threaded, so this thread's time is all of a solve's.

namespace atshift {

/// Seconds of CPU time the calling thread has used (POSIX CLOCK_THREAD_CPUTIME_ID).
double threadCpuSeconds();

}  // namespace atshift
