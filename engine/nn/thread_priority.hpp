#pragma once
// Scheduling of the threads that share the machine with the 10 Hz loops
// (issue 22). Training takes every core; a late control tick is a jerk on
// the real arm. So a thread that only trains runs behind everything else,
// and a loop on the wall clock asks for real-time scheduling
// (engine/recorder.hpp, LoopPriority). Linux: both act on the calling
// thread only (a thread it creates afterwards inherits them).
#include <string>

namespace bc::nn {

/// Puts the calling thread behind every normal thread: SCHED_BATCH (it never
/// preempts a waking thread) at nice 19. Lowering is always permitted and
/// cannot be undone without CAP_SYS_NICE, so call it only on a thread that
/// does nothing but train (a WorkerPool's worker, the console's training
/// thread). Returns what the thread now runs at (ThisThreadScheduling), with
/// the reason when the kernel refused a part of it. Never throws.
std::string LowerThisThreadForTraining();

/// The calling thread's policy and nice value, e.g. "SCHED_BATCH nice 19" or
/// "SCHED_FIFO priority 10".
std::string ThisThreadScheduling();

}  // namespace bc::nn
