// A fixed-rate loop for Linux: absolute deadlines on CLOCK_MONOTONIC, each tick's
// wake-up lateness (jitter) and missed deadlines measured, and the real-time settings
// (SCHED_FIFO, locked memory) tried where the system permits them.
//
// Deadlines are a fixed grid, start + k * period, waited for with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): a late tick never shifts the ones
// after it, so the rate does not drift. A tick whose work ends after the next deadline
// misses it; the loop then skips to the next grid point still ahead and counts every
// grid point it skipped, so ticks + missed deadlines = elapsed time * rate.
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace rcal {

/// CLOCK_MONOTONIC and CLOCK_REALTIME now [ns].
std::int64_t monotonic_ns();
std::int64_t realtime_ns();
/// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID) [ns]: the work it did,
/// without the time other threads ran in between. A system call, about 0.5 us.
std::int64_t thread_cpu_ns();

/// What make_realtime could do; the errno of each refusal (EPERM without
/// CAP_SYS_NICE / CAP_IPC_LOCK or an rlimit, e.g. in a container).
struct RealtimeSetup {
    bool fifo = false;      ///< the calling thread runs SCHED_FIFO at priority
    int priority = 0;
    int fifo_errno = 0;     ///< why not (0 when not asked: priority 0)
    bool locked = false;    ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
    int lock_errno = 0;
    /// One line for stderr, e.g. "SCHED_FIFO 80, memory locked" or "SCHED_FIFO refused
    /// (Operation not permitted): normal scheduling, expect more jitter; ...".
    std::string describe() const;
};

/// Tries SCHED_FIFO at priority (1..99; 0: don't) for the calling thread and, when
/// lock_memory, mlockall of the whole process (no page faults in the loop). Never
/// throws: a refusal is reported in the result and the caller keeps going.
RealtimeSetup make_realtime(int priority, bool lock_memory);

/// A joinable POSIX thread with a small stack of its own: mlockall would lock the whole
/// default stack (8 MiB) of every thread. join() (also from the destructor) waits for
/// the function to return; exceptions must not leave it (they terminate).
class Thread {
public:
    Thread() = default;
    Thread(const Thread&) = delete;
    Thread& operator=(const Thread&) = delete;
    ~Thread() { join(); }
    /// Starts fn on a new thread; throws ComputeError if the system refuses.
    void start(std::function<void()> fn, std::size_t stack_bytes = 512 * 1024);
    void join();
    bool running() const { return started_; }

private:
    pthread_t handle_{};
    bool started_ = false;
};

/// The timing of one tick, as the loop measured it.
struct TickTiming {
    std::uint64_t index = 0;        ///< 0, 1, 2, ... (ticks that ran)
    std::int64_t deadline_ns = 0;   ///< the grid point it was due at [CLOCK_MONOTONIC ns]
    std::int64_t wake_ns = 0;       ///< when it started [CLOCK_MONOTONIC ns]
    std::int64_t late_ns = 0;       ///< wake_ns - deadline_ns >= 0: the jitter
    std::int64_t period_ns = 0;     ///< wake_ns - the previous tick's wake_ns (0 for the first)
    std::uint64_t missed = 0;       ///< deadlines missed before this tick, since start
};

/// Runs tick at rate_hz until stop is set (checked before each wait) or max_ticks
/// ticks ran (0: no limit). Returns the deadlines missed in all. The first deadline is
/// one period after the call. tick runs on the calling thread; keep it bounded.
/// Throws UsageError for a rate outside 1..100000 Hz.
std::uint64_t run_fixed_rate(double rate_hz, const std::atomic<bool>& stop, std::uint64_t max_ticks,
                             const std::function<void(const TickTiming&)>& tick);

}  // namespace rcal
