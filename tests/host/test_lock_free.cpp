// The loop's wait-free hand-overs: the SPSC ring keeps order and loses nothing it
// accepted, refuses when full; the mailbox gives the newest whole value. Both under a
// producer and a consumer thread running flat out.
#include <atomic>
#include <cstdint>
#include <thread>

#include "controller/lock_free.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_ring_keeps_order_and_refuses_when_full(void**)
{
    static rcal::SpscRing<int, 8> ring;
    int v = -1;
    assert_false(ring.pop(&v));
    assert_int_equal(v, -1);
    for (int i = 0; i < 8; ++i) {
        assert_true(ring.push(i));
    }
    assert_false(ring.push(8));  // full: dropped, nothing changed
    for (int i = 0; i < 8; ++i) {
        assert_true(ring.pop(&v));
        assert_int_equal(v, i);
    }
    assert_false(ring.pop(&v));
    // around the end of the slots many times
    for (int i = 0; i < 100; ++i) {
        assert_true(ring.push(i));
        assert_true(ring.push(i + 1000));
        assert_true(ring.pop(&v));
        assert_int_equal(v, i);
        assert_true(ring.pop(&v));
        assert_int_equal(v, i + 1000);
    }
}

struct Record {
    std::uint64_t n;
    std::uint64_t check[7];  // n * (k + 1): a torn copy shows
};

void test_ring_two_threads_lose_nothing_accepted(void**)
{
    static rcal::SpscRing<Record, 1024> ring;
    constexpr std::uint64_t kCount = 300'000;
    std::atomic<std::uint64_t> refused{0};
    std::thread producer([&] {
        for (std::uint64_t n = 0; n < kCount;) {
            Record r{n, {}};
            for (std::uint64_t k = 0; k < 7; ++k) {
                r.check[k] = n * (k + 1);
            }
            if (ring.push(r)) {
                ++n;
            } else {
                refused.fetch_add(1, std::memory_order_relaxed);
            }
        }
    });
    std::uint64_t expected = 0;
    std::uint64_t torn = 0;
    while (expected < kCount) {
        Record r{};
        if (!ring.pop(&r)) {
            continue;
        }
        torn += (r.n != expected) ? 1 : 0;
        for (std::uint64_t k = 0; k < 7; ++k) {
            torn += (r.check[k] != r.n * (k + 1)) ? 1 : 0;
        }
        expected = r.n + 1;
    }
    producer.join();
    print_message("    %llu records, the producer found the ring full %llu times\n",
                  static_cast<unsigned long long>(kCount), static_cast<unsigned long long>(refused.load()));
    assert_int_equal(torn, 0);
    Record r{};
    assert_false(ring.pop(&r));
}

void test_mailbox_gives_the_newest_value_once(void**)
{
    static rcal::Mailbox<Record> box;
    Record r{};
    assert_false(box.read(&r));
    box.write(Record{1, {}});
    box.write(Record{2, {}});
    assert_true(box.read(&r));
    assert_int_equal(r.n, 2);  // the older one was dropped
    r.n = 99;
    assert_false(box.read(&r));  // nothing new: untouched
    assert_int_equal(r.n, 99);
    box.write(Record{3, {}});
    assert_true(box.read(&r));
    assert_int_equal(r.n, 3);
}

void test_mailbox_two_threads_never_tear_or_go_back(void**)
{
    static rcal::Mailbox<Record> box;
    constexpr std::uint64_t kCount = 300'000;
    std::atomic<bool> done{false};
    std::thread writer([&] {
        for (std::uint64_t n = 1; n <= kCount; ++n) {
            Record r{n, {}};
            for (std::uint64_t k = 0; k < 7; ++k) {
                r.check[k] = n * (k + 1);
            }
            box.write(r);
        }
        done.store(true);
    });
    std::uint64_t last = 0;
    std::uint64_t bad = 0;
    std::uint64_t reads = 0;
    for (;;) {
        const bool finished = done.load();
        Record r{};
        if (box.read(&r)) {
            ++reads;
            bad += (r.n <= last) ? 1 : 0;
            for (std::uint64_t k = 0; k < 7; ++k) {
                bad += (r.check[k] != r.n * (k + 1)) ? 1 : 0;
            }
            last = r.n;
        }
        if (finished && !box.read(&r)) {
            break;
        }
        if (finished) {
            bad += (r.n <= last) ? 1 : 0;
            last = r.n;
        }
    }
    writer.join();
    print_message("    %llu fresh reads of %llu writes\n", static_cast<unsigned long long>(reads),
                  static_cast<unsigned long long>(kCount));
    assert_int_equal(bad, 0);
    assert_int_equal(last, kCount);  // the newest value arrives in the end
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ring_keeps_order_and_refuses_when_full),
        cmocka_unit_test(test_ring_two_threads_lose_nothing_accepted),
        cmocka_unit_test(test_mailbox_gives_the_newest_value_once),
        cmocka_unit_test(test_mailbox_two_threads_never_tear_or_go_back),
    };
    return cmocka_run_group_tests_name("lock_free", tests, nullptr, nullptr);
}
