/* The calibration slot: install / acquire / release, every rejection leaving the
 * slot as it was (memcmp), RCAL_E_BUSY while a reader holds the spare buffer, and a
 * threaded stress test: one thread installs alternating calibrations as fast as it
 * can while another reads about 10^6 times and checks that every record it gets is
 * whole (bytewise one of the installed records, sequence aside) and never older than
 * the one before. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <string.h>
#include <time.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_models.h"

typedef struct {
    rcal_slot_t slot;
    uint32_t guard[4];
    rcal_model_t robot;
    rcal_calibration_t a; /* two different valid calibrations of the robot */
    rcal_calibration_t b;
    rcal_calibration_t identity;
} fixture_t;

static fixture_t fixture;
static const uint64_t hash = UINT64_C(0x0123456789ABCDEF);

static void make_calibration(rcal_calibration_t* cal, const uint64_t seed, const uint32_t g)
{
    static rcal_test_chain_t nominal;
    static rcal_test_chain_t truth;
    rcal_test_chain_from_dh(&nominal, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = seed;
    rcal_test_chain_perturb(&nominal, &rng, 1e-3, 1e-3, &truth);
    rcal_test_calibration(cal, &fixture.robot, &nominal, &truth, g, hash);
    for (int i = 0; i < 6; ++i) {
        cal->max_correction[i] = (rcal_real_t)(0.01 * (double)(i + 1) + 1e-3 * (double)seed);
    }
}

static int setup(void** state)
{
    (void)state;
    memset(&fixture, 0, sizeof(fixture));
    make_calibration(&fixture.a, 1, 6U);
    make_calibration(&fixture.b, 2, 5U);
    rcal_calibration_init(&fixture.identity, &fixture.robot, hash);
    assert_int_equal(rcal_slot_init(&fixture.slot, &fixture.robot, hash, NULL), RCAL_OK);
    for (int i = 0; i < 4; ++i) {
        fixture.guard[i] = RCAL_GUARD_WORD;
    }
    return 0;
}

static void check_guards(void)
{
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
}

/* The active record, checked bytewise against want. */
static void expect_active(const rcal_calibration_t* want)
{
    const rcal_calibration_t* cal = rcal_slot_acquire(&fixture.slot);
    assert_non_null(cal);
    assert_memory_equal(cal, want, sizeof(*want));
    rcal_slot_release(&fixture.slot, cal);
    uint64_t sequence = UINT64_MAX;
    uint64_t h = 0U;
    rcal_slot_identity(&fixture.slot, &sequence, &h);
    assert_true(sequence == want->sequence);
    assert_true((h >> 32) == (want->model_hash >> 32));
    assert_true((h & 0xFFFFFFFFU) == (want->model_hash & 0xFFFFFFFFU));
}

static void test_slot_init_makes_identity_calibration_active(void** state)
{
    (void)state;
    expect_active(&fixture.identity);
    assert_int_equal(fixture.slot.counters.installed, 0);
    /* A correction with the identity record leaves the target alone. */
    static rcal_correction_data_t data;
    rcal_correction_data_init(&data, &fixture.robot);
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    const rcal_real_t q_d[6] = {RCAL_REAL_C(0.1), RCAL_REAL_C(0.2), RCAL_REAL_C(0.3),
                                RCAL_REAL_C(0.4), RCAL_REAL_C(0.5), RCAL_REAL_C(0.6)};
    rcal_real_t q_c[6];
    const rcal_calibration_t* cal = rcal_slot_acquire(&fixture.slot);
    assert_int_equal(rcal_correct_joints(cal, &config, &data, q_d, q_c), RCAL_OK);
    rcal_slot_release(&fixture.slot, cal);
    assert_memory_equal(q_c, q_d, sizeof(q_d));
    check_guards();
}

static void test_slot_init_rejects_bad_robot_and_limits(void** state)
{
    (void)state;
    static rcal_slot_t slot;
    rcal_model_t robot = fixture.robot;
    robot.link[2].p[0] = (rcal_real_t)NAN;
    assert_int_equal(rcal_slot_init(&slot, &robot, hash, NULL), RCAL_E_NONFINITE);
    robot = fixture.robot;
    robot.joint_count = 0U;
    assert_int_equal(rcal_slot_init(&slot, &robot, hash, NULL), RCAL_E_ARG);
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    limits.max_link_translation_m = RCAL_REAL_C(-1.0);
    assert_int_equal(rcal_slot_init(&slot, &fixture.robot, hash, &limits), RCAL_E_ARG);
    rcal_calibration_limits_init(&limits);
    limits.max_link_translation_m = RCAL_REAL_C(0.1);
    assert_int_equal(rcal_slot_init(&slot, &fixture.robot, hash, &limits), RCAL_OK);
    RCAL_ASSERT_NEAR(slot.limits.max_link_translation_m, 0.1, 0.0, 1e-7);
    /* The limits a link reads (rcal_slot_limits): the ones given, else the defaults. */
    RCAL_ASSERT_NEAR(rcal_slot_limits(&slot)->max_link_translation_m, 0.1, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(rcal_slot_limits(&slot)->max_link_rotation_rad, 3.0 * 3.14159265358979323846 / 180.0, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(rcal_slot_limits(&fixture.slot)->max_link_translation_m, 0.025, 0.0, 1e-7);
}

static void test_slot_install_makes_record_active(void** state)
{
    (void)state;
    fixture.a.sequence = 1U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    expect_active(&fixture.a);
    fixture.b.sequence = 7U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK);
    expect_active(&fixture.b);
    fixture.a.sequence = 8U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    expect_active(&fixture.a);
    assert_int_equal(fixture.slot.counters.installed, 3);
    assert_int_equal(fixture.slot.counters.rejected, 0);
    assert_int_equal(fixture.slot.counters.last, RCAL_OK);
    check_guards();
}

/* Installs bad and returns its status, checking the slot did not change at all. */
static rcal_status_t install_rejected(const rcal_calibration_t* bad)
{
    static rcal_calibration_t buffers[2];
    memcpy(buffers, fixture.slot.buffer, sizeof(buffers));
    const uint32_t state = fixture.slot.state;
    const uint32_t rejected = fixture.slot.counters.rejected;
    const rcal_status_t s = rcal_slot_install(&fixture.slot, bad);
    assert_memory_equal(buffers, fixture.slot.buffer, sizeof(buffers));
    assert_int_equal(fixture.slot.state, state);
    assert_int_equal(fixture.slot.counters.rejected, rejected + ((s == RCAL_E_BUSY) ? 0U : 1U));
    assert_int_equal(fixture.slot.counters.last, s);
    check_guards();
    return s;
}

static void test_slot_rejects_bad_calibrations_and_keeps_active(void** state)
{
    (void)state;
    fixture.a.sequence = 5U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    static rcal_calibration_t bad;

    bad = fixture.b;
    bad.sequence = 6U;
    bad.calibrated.link[3].R[4] = (rcal_real_t)NAN;
    assert_int_equal(install_rejected(&bad), RCAL_E_NONFINITE);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.calibrated.link[1].R[0] = (rcal_real_t)(bad.calibrated.link[1].R[0] + 0.01);
    assert_int_equal(install_rejected(&bad), RCAL_E_RANGE);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.calibrated.joint_count = 5U;
    bad.nominal.joint_count = 5U;
    assert_int_equal(install_rejected(&bad), RCAL_E_MISMATCH);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.calibrated.joint_type[0] = RCAL_JOINT_PRISMATIC;
    bad.nominal.joint_type[0] = RCAL_JOINT_PRISMATIC;
    assert_int_equal(install_rejected(&bad), RCAL_E_MISMATCH);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.model_hash &= ~UINT64_C(0xFFFFFFFF);
    assert_int_equal(install_rejected(&bad), RCAL_E_MISMATCH);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.calibrated.link[2].p[2] = (rcal_real_t)(bad.calibrated.link[2].p[2] + 0.1); /* axis moved by 10 cm */
    assert_int_equal(install_rejected(&bad), RCAL_E_BOUNDS);

    bad = fixture.b;
    bad.sequence = 6U;
    bad.task_dim = 2U;
    assert_int_equal(install_rejected(&bad), RCAL_E_ARG);

    bad = fixture.b;
    bad.sequence = 5U; /* the active one's */
    assert_int_equal(install_rejected(&bad), RCAL_E_STALE);
    bad.sequence = 4U;
    assert_int_equal(install_rejected(&bad), RCAL_E_STALE);
    bad.sequence = 0U;
    assert_int_equal(install_rejected(&bad), RCAL_E_STALE);

    expect_active(&fixture.a);
    assert_int_equal(fixture.slot.counters.rejected, 10);
    assert_int_equal(fixture.slot.counters.installed, 1);
    /* And a good one still goes in afterwards. */
    fixture.b.sequence = 6U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK);
    expect_active(&fixture.b);
}

/* Sequences are 64-bit numbers in two halves: the high half decides first, and the
 * publish times in us since 1970 that `rcal publish` uses (beyond 2^32) order right. */
static void test_slot_compares_sequences_as_64_bit_numbers(void** state)
{
    (void)state;
    fixture.a.sequence = UINT64_C(0x100000000); /* 2^32: {1, 0} */
    assert_true((fixture.a.sequence >> 32) == 1U);
    assert_true((fixture.a.sequence & 0xFFFFFFFFU) == 0U);
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    fixture.b.sequence = UINT64_C(0xFFFFFFFF); /* {0, 2^32 - 1}: older */
    assert_int_equal(install_rejected(&fixture.b), RCAL_E_STALE);
    fixture.b.sequence = UINT64_C(0x100000000);
    assert_int_equal(install_rejected(&fixture.b), RCAL_E_STALE);
    fixture.b.sequence = UINT64_C(0x100000001);
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK);
    expect_active(&fixture.b);
    /* A publish time, 2026-12-13T09:00:00Z in us, and one us later. */
    const uint64_t t = UINT64_C(1797152400000000);
    fixture.a.sequence = t;
    assert_true(fixture.a.sequence == t);
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    fixture.b.sequence = t - 1U;
    assert_int_equal(install_rejected(&fixture.b), RCAL_E_STALE);
    fixture.b.sequence = t + 1U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK);
    uint64_t sequence = 0U;
    uint64_t h = 0U;
    rcal_slot_identity(&fixture.slot, &sequence, &h);
    assert_true(sequence == t + 1U);
    check_guards();
}

/* A reader that still holds the record an install replaced blocks the next install
 * (which would overwrite it) but nothing else; readers of the active record never do. */
static void test_slot_busy_while_reader_holds_the_spare_buffer(void** state)
{
    (void)state;
    fixture.a.sequence = 1U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    const rcal_calibration_t* old = rcal_slot_acquire(&fixture.slot);
    const rcal_calibration_t* also = rcal_slot_acquire(&fixture.slot); /* a second reader */
    assert_ptr_equal(old, also);
    fixture.b.sequence = 2U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK); /* into the other buffer */
    assert_memory_equal(old, &fixture.a, sizeof(fixture.a));                /* held record intact */
    /* A new reader meanwhile gets the new record at once. */
    const rcal_calibration_t* now = rcal_slot_acquire(&fixture.slot);
    assert_memory_equal(now, &fixture.b, sizeof(fixture.b));
    rcal_slot_release(&fixture.slot, now);
    fixture.a.sequence = 3U;
    assert_int_equal(install_rejected(&fixture.a), RCAL_E_BUSY);
    rcal_slot_release(&fixture.slot, old);
    assert_int_equal(install_rejected(&fixture.a), RCAL_E_BUSY); /* one holder left */
    rcal_slot_release(&fixture.slot, also);
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.a), RCAL_OK);
    expect_active(&fixture.a);
    assert_int_equal(fixture.slot.counters.busy, 2);
    assert_int_equal(fixture.slot.counters.rejected, 0);
    assert_int_equal(fixture.slot.counters.installed, 3);
    /* Holding the active record never blocks an install. */
    const rcal_calibration_t* active = rcal_slot_acquire(&fixture.slot);
    fixture.b.sequence = 4U;
    assert_int_equal(rcal_slot_install(&fixture.slot, &fixture.b), RCAL_OK);
    assert_memory_equal(active, &fixture.a, sizeof(fixture.a));
    rcal_slot_release(&fixture.slot, active);
    check_guards();
}

/* --- threaded stress test ---------------------------------------------------------- */

#define READS 1000000L

typedef struct {
    int stop;           /* set by the reader when done (atomic) */
    uint32_t installs;  /* successful installs by the writer */
    uint32_t busy;      /* RCAL_E_BUSY returns */
    rcal_status_t bad;  /* any other status the writer saw (should stay RCAL_OK) */
} writer_state_t;

static writer_state_t writer_state;

/* The record the writer installs with sequence s: a (odd s) or b (even s), every link
 * of the calibrated chain shifted and every correction bound changed by amounts that
 * follow from s, so that a mix of two records never passes for either; s = 0 is the
 * identity record of rcal_slot_init. */
static void record_for(const uint32_t sequence, rcal_calibration_t* out)
{
    if (sequence == 0U) {
        *out = fixture.identity;
        return;
    }
    *out = (sequence & 1U) ? fixture.a : fixture.b;
    out->sequence = sequence;
    const rcal_real_t shift = (rcal_real_t)(1e-7 * (double)(sequence % 1024U));
    for (uint32_t k = 0U; k <= 6U; ++k) {
        out->calibrated.link[k].p[k % 3U] += shift;
    }
    for (uint32_t i = 0U; i < 6U; ++i) {
        out->max_correction[i] += shift;
    }
}

static void* writer(void* arg)
{
    (void)arg;
    static rcal_calibration_t next;
    uint32_t sequence = 1U;
    while (!__atomic_load_n(&writer_state.stop, __ATOMIC_ACQUIRE)) {
        record_for(sequence, &next);
        const rcal_status_t s = rcal_slot_install(&fixture.slot, &next);
        if (s == RCAL_OK) {
            ++sequence;
            __atomic_store_n(&writer_state.installs, sequence - 1U, __ATOMIC_RELEASE);
        } else if (s == RCAL_E_BUSY) {
            ++writer_state.busy;
            sched_yield();
        } else {
            writer_state.bad = s;
            break;
        }
    }
    return NULL;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void test_slot_readers_see_whole_records_under_concurrent_installs(void** state)
{
    (void)state;
    memset(&writer_state, 0, sizeof(writer_state));
    pthread_t thread;
    assert_int_equal(pthread_create(&thread, NULL, writer, NULL), 0);
    static rcal_calibration_t copy;
    static rcal_calibration_t want;
    uint32_t last = 0U;
    uint32_t distinct = 0U;
    long torn = 0;
    long older = 0;
    long reads = 0;
    const double start = now_s();
    /* 10^6 reads, and (on a loaded machine, for at most 30 s) until at least 200
     * different records were seen, so that reads really interleaved with installs. */
    while (((reads < READS) || (distinct < 200U)) && (now_s() - start < 30.0)) {
        const rcal_calibration_t* cal = rcal_slot_acquire(&fixture.slot);
        memcpy(&copy, cal, sizeof(copy));
        rcal_slot_release(&fixture.slot, cal);
        const uint32_t seen = (uint32_t)copy.sequence;
        record_for(seen, &want);
        torn += (memcmp(&copy, &want, sizeof(copy)) != 0) ? 1 : 0;
        older += (seen < last) ? 1 : 0;
        distinct += (seen != last) ? 1U : 0U;
        last = seen;
        ++reads;
    }
    __atomic_store_n(&writer_state.stop, 1, __ATOMIC_RELEASE);
    assert_int_equal(pthread_join(thread, NULL), 0);
    print_message("    %ld reads in %.2f s, %u installs, %u busy, %u distinct records seen\n", reads, now_s() - start,
                  writer_state.installs, writer_state.busy, distinct);
    assert_int_equal(writer_state.bad, RCAL_OK);
    assert_int_equal(torn, 0);
    assert_int_equal(older, 0);
    assert_true(reads >= READS);
    assert_true(distinct >= 200U);
    /* Afterwards: the last install is active and no hold is left over. */
    uint64_t sequence = 0U;
    uint64_t h = 0U;
    rcal_slot_identity(&fixture.slot, &sequence, &h);
    assert_true(sequence == writer_state.installs);
    assert_int_equal(fixture.slot.state >> 1, 0U);
    check_guards();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_slot_init_makes_identity_calibration_active, setup),
        cmocka_unit_test_setup(test_slot_init_rejects_bad_robot_and_limits, setup),
        cmocka_unit_test_setup(test_slot_install_makes_record_active, setup),
        cmocka_unit_test_setup(test_slot_rejects_bad_calibrations_and_keeps_active, setup),
        cmocka_unit_test_setup(test_slot_compares_sequences_as_64_bit_numbers, setup),
        cmocka_unit_test_setup(test_slot_busy_while_reader_holds_the_spare_buffer, setup),
        cmocka_unit_test_setup(test_slot_readers_see_whole_records_under_concurrent_installs, setup),
    };
    return cmocka_run_group_tests_name("slot", tests, NULL, NULL);
}
