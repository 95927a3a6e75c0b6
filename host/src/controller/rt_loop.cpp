#include "controller/rt_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <memory>

#include "util/errors.hpp"

namespace rcal {

namespace {

std::int64_t clock_ns(const clockid_t clock)
{
    timespec ts{};
    clock_gettime(clock, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

timespec to_timespec(const std::int64_t ns)
{
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    return ts;
}

}  // namespace

std::int64_t monotonic_ns()
{
    return clock_ns(CLOCK_MONOTONIC);
}

std::int64_t realtime_ns()
{
    return clock_ns(CLOCK_REALTIME);
}

std::int64_t thread_cpu_ns()
{
    return clock_ns(CLOCK_THREAD_CPUTIME_ID);
}

std::string RealtimeSetup::describe() const
{
    std::string s;
    if (fifo) {
        s = "SCHED_FIFO priority " + std::to_string(priority);
    } else if (fifo_errno != 0) {
        s = "SCHED_FIFO refused (" + std::string(std::strerror(fifo_errno)) +
            "): normal scheduling, expect more jitter";
    } else {
        s = "normal scheduling (--priority 0)";
    }
    if (locked) {
        s += ", memory locked";
    } else if (lock_errno != 0) {
        s += ", mlockall refused (" + std::string(std::strerror(lock_errno)) + "): page faults possible";
    }
    return s;
}

RealtimeSetup make_realtime(const int priority, const bool lock_memory)
{
    RealtimeSetup r;
    r.priority = priority;
    if (priority > 0) {
        sched_param p{};
        p.sched_priority = priority;
        const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
        r.fifo = (e == 0);
        r.fifo_errno = e;
    }
    if (lock_memory) {
        r.locked = (mlockall(MCL_CURRENT | MCL_FUTURE) == 0);
        r.lock_errno = r.locked ? 0 : errno;
    }
    return r;
}

namespace {

void* thread_main(void* arg)
{
    const std::unique_ptr<std::function<void()>> fn(static_cast<std::function<void()>*>(arg));
    (*fn)();
    return nullptr;
}

}  // namespace

void Thread::start(std::function<void()> fn, const std::size_t stack_bytes)
{
    join();
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, std::max(stack_bytes, static_cast<std::size_t>(PTHREAD_STACK_MIN)));
    auto owned = std::make_unique<std::function<void()>>(std::move(fn));
    pthread_t t{};
    const int e = pthread_create(&t, &attr, thread_main, owned.get());
    pthread_attr_destroy(&attr);
    if (e != 0) {
        throw ComputeError(std::string("cannot start a thread: ") + std::strerror(e));
    }
    owned.release();  // thread_main owns it now
    handle_ = t;
    started_ = true;
}

void Thread::join()
{
    if (started_) {
        pthread_join(handle_, nullptr);
        started_ = false;
    }
}

std::uint64_t run_fixed_rate(const double rate_hz, const std::atomic<bool>& stop, const std::uint64_t max_ticks,
                             const std::function<void(const TickTiming&)>& tick)
{
    if (!(rate_hz >= 1.0 && rate_hz <= 100000.0)) {
        throw UsageError("the loop rate must be 1 to 100000 Hz");
    }
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
    TickTiming t;
    std::int64_t deadline = monotonic_ns() + period;
    std::int64_t previous_wake = 0;
    while (!stop.load(std::memory_order_relaxed) && (max_ticks == 0 || t.index < max_ticks)) {
        const timespec ts = to_timespec(deadline);
        // EINTR (a signal handler ran) just means: wait again for the same deadline.
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
        t.wake_ns = monotonic_ns();
        t.deadline_ns = deadline;
        t.late_ns = t.wake_ns - deadline;
        t.period_ns = previous_wake == 0 ? 0 : t.wake_ns - previous_wake;
        previous_wake = t.wake_ns;
        tick(t);
        ++t.index;
        // Next grid point still ahead of the end of this tick's work; every one passed
        // meanwhile is a missed deadline.
        const std::int64_t end = monotonic_ns();
        deadline += period;
        if (end > deadline) {
            const std::int64_t skipped = (end - deadline) / period + 1;
            t.missed += static_cast<std::uint64_t>(skipped);
            deadline += skipped * period;
        }
    }
    return t.missed;
}

}  // namespace rcal
