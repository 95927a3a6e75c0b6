// Index-parallel loops over a fixed split of the work: the caller decides what each
// index covers (a chunk of blocks, a slab of poses), so results that are summed over
// the indices in index order do not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace rcal {

/// A thread count as the options give it: threads, or every core for threads <= 0.
inline int thread_count(const int threads)
{
    return threads > 0 ? threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

/// The threads parallel_for runs count indices on: thread_count(threads), at most
/// count, at least 1.
inline int worker_count(const size_t count, const int threads)
{
    return static_cast<int>(std::max<size_t>(1, std::min(static_cast<size_t>(thread_count(threads)), count)));
}

/// Runs fn(i, w) for every i in [0, count), each once, on worker_count(count, threads)
/// threads (the caller's among them); w in [0, worker_count) names the thread running
/// it, so a caller can keep scratch per worker. Indices are taken in increasing order
/// as threads come free. If fn throws, the remaining indices still run and the first
/// exception is rethrown once every thread has joined.
template <typename Fn>
void parallel_for(const size_t count, const int threads, Fn&& fn)
{
    std::atomic<size_t> next{0};
    std::exception_ptr error;
    std::atomic<bool> errored{false};
    const auto worker = [&](const int w) {
        for (size_t i = next++; i < count; i = next++) {
            try {
                fn(i, w);
            } catch (...) {
                if (!errored.exchange(true)) {
                    error = std::current_exception();
                }
            }
        }
    };
    const int workers = worker_count(count, threads);
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(workers - 1));
    for (int w = 1; w < workers; ++w) {
        pool.emplace_back(worker, w);
    }
    worker(0);
    for (std::thread& t : pool) {
        t.join();
    }
    if (error) {
        std::rethrow_exception(error);
    }
}

}  // namespace rcal
