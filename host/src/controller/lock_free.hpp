// Wait-free hand-over between exactly two threads, for the controller's real-time
// loop: neither side ever blocks, locks or allocates, so the loop thread can use them
// at every tick.
//
//   SpscRing<T, N>  a queue of up to N values from one producer to one consumer (the
//                   loop hands every tick's record to the publisher thread);
//   Mailbox<T>      the latest value from one writer to one reader, older ones dropped
//                   (the LCM thread hands the newest joint target to the loop).
//
// T must be trivially copyable: values are copied whole into and out of the slots.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace rcal {

/// Bytes between two independently written atomics, so producer and consumer do not
/// share a cache line (std::hardware_destructive_interference_size is not in gcc 12's
/// headers for every target; 64 bytes is right for x86-64 and Cortex-A).
inline constexpr std::size_t kCacheLine = 64;

/// Single-producer single-consumer ring of N slots (N a power of two). push() only from
/// the producer thread, pop() only from the consumer thread; both are wait-free: a
/// few loads and one release store. The producer's write of a slot happens-before the
/// consumer's read of it (release store of head_, acquire load in pop), and the
/// consumer's read before the producer reuses the slot (release store of tail_).
template <class T, std::size_t N>
class SpscRing {
    static_assert(std::is_trivially_copyable_v<T>, "SpscRing copies values whole");
    static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");

public:
    /// Appends v; false (v dropped, nothing changed) when the ring is full.
    bool push(const T& v)
    {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        if (head - tail_cache_ == N) {
            tail_cache_ = tail_.load(std::memory_order_acquire);
            if (head - tail_cache_ == N) {
                return false;
            }
        }
        slots_[head & (N - 1)] = v;
        head_.store(head + 1, std::memory_order_release);
        return true;
    }

    /// Takes the oldest value into *out; false (out untouched) when the ring is empty.
    bool pop(T* out)
    {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_cache_) {
            head_cache_ = head_.load(std::memory_order_acquire);
            if (tail == head_cache_) {
                return false;
            }
        }
        *out = slots_[tail & (N - 1)];
        tail_.store(tail + 1, std::memory_order_release);
        return true;
    }

    static constexpr std::size_t capacity() { return N; }

private:
    // Counters run freely (size_t wraps after 2^64 pushes, never reached); index =
    // counter mod N. Each side caches the other's counter to touch its line rarely.
    alignas(kCacheLine) std::atomic<std::size_t> head_{0};  // written by the producer
    std::size_t tail_cache_ = 0;                             // the producer's copy of tail_
    alignas(kCacheLine) std::atomic<std::size_t> tail_{0};  // written by the consumer
    std::size_t head_cache_ = 0;                             // the consumer's copy of head_
    alignas(kCacheLine) std::array<T, N> slots_{};
};

/// The latest value from one writer thread to one reader thread (a triple buffer):
/// write() never waits for the reader and read() never waits for the writer; the
/// reader gets the newest complete value, never a torn one. Three slots: the writer
/// owns one (back), the reader one (front), and the third (middle) is exchanged
/// atomically, with a flag saying whether it holds a value the reader has not seen.
template <class T>
class Mailbox {
    static_assert(std::is_trivially_copyable_v<T>, "Mailbox copies values whole");

public:
    /// Publishes v (writer thread only).
    void write(const T& v)
    {
        slots_[back_] = v;
        // acq_rel: release publishes this slot; acquire takes the slot the reader left
        // in the middle, whose reads then happen-before our next write to it.
        const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
        back_ = old & kIndex;
    }

    /// Copies the newest value written into *out and returns true, or returns false
    /// (out untouched) if nothing was written since the last read that returned true
    /// (reader thread only).
    bool read(T* out)
    {
        if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) {
            return false;
        }
        const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
        front_ = old & kIndex;
        *out = slots_[front_];
        return true;
    }

private:
    static constexpr std::uint8_t kIndex = 3;
    static constexpr std::uint8_t kFresh = 4;
    std::array<T, 3> slots_{};
    std::uint8_t back_ = 0;   // the writer's slot
    std::uint8_t front_ = 1;  // the reader's slot
    alignas(kCacheLine) std::atomic<std::uint8_t> middle_{2};
};

}  // namespace rcal
