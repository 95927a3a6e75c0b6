/* The controller's end of the calibration link: rcal_params_to_calibration (the
 * record a verified message becomes, under the controller's correction ceilings) and
 * rcal_link_receive (verify -> convert -> install, which validates the record once,
 * under the tighter of the message's link bounds and the controller's). Messages are
 * encoded by LCM's own generated C encoder; every bad message class is rejected, counted
 * under its own reason, and leaves the slot bytewise as it was. */
#include <math.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_messages.h"
#include "rcal_test_models.h"
#include "rcalmsg_calibration_t.h"

/* This robot's model hash: the top bit set, so the uint64 -> int64 carriage shows. */
#define HASH UINT64_C(0xF00DFACE12345678)
/* A publish time in us since 1970: beyond 2^32, as `rcal publish` numbers messages. */
#define T0 INT64_C(1797152400000000)
#define FILL 0xA5

typedef struct {
    rcal_calibration_t cal;
    uint32_t guard[4];
} record_out_t;

static struct {
    rcal_hmac_key_t key;
    rcal_hmac_key_t other_key;
    rcal_model_t robot;
    rcal_model_t calibrated;
    rcal_model_t calibrated2;
    rcal_slot_t slot;
    rcal_link_t link;
    rcalmsg_calibration_t msg;
    uint8_t buf[RCAL_PARAMS_SIZE + 8];
    rcal_params_t params;
    record_out_t out;
    record_out_t pattern;
    /* the wait function's state */
    int waits;
    int release_after; /* release the held record at this wait call (0: never) */
    const rcal_calibration_t* held;
} fx;


static int setup(void** state)
{
    (void)state;
    memset(&fx, 0, sizeof(fx));
    rcal_test_key(&fx.key);
    rcal_test_other_key(&fx.other_key);
    rcal_test_model_from_dh(&fx.robot, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = 5;
    rcal_test_perturb_model(&fx.calibrated, &fx.robot, &rng, 0.002, 0.001);
    rcal_test_perturb_model(&fx.calibrated2, &fx.robot, &rng, 0.002, 0.001);
    assert_int_equal(rcal_slot_init(&fx.slot, &fx.robot, HASH, NULL), RCAL_OK);
    rcal_link_init(&fx.link, &fx.slot, &fx.key, NULL, NULL);
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated, T0, HASH);
    memset(&fx.pattern, FILL, sizeof(fx.pattern));
    for (int i = 0; i < 4; ++i) {
        fx.pattern.guard[i] = RCAL_GUARD_WORD;
    }
    return 0;
}

static void encode(const rcal_hmac_key_t* key)
{
    assert_int_equal(rcal_test_message_encode(&fx.msg, key, fx.buf), (int)RCAL_PARAMS_SIZE);
}

/* fx.msg, signed with the right key, through rcal_params_verify into fx.params. */
static void verified(void)
{
    encode(&fx.key);
    assert_int_equal(rcal_params_verify(&fx.key, HASH, 0, fx.buf, RCAL_PARAMS_SIZE, &fx.params), RCAL_OK);
}

static void check_guards(void)
{
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(fx.out.guard[i], RCAL_GUARD_WORD);
    }
}

static rcal_status_t convert(const rcal_calibration_limits_t* limits)
{
    fx.out = fx.pattern;
    const rcal_status_t s = rcal_params_to_calibration(&fx.params, limits, &fx.out.cal);
    check_guards();
    if (s != RCAL_OK) {
        assert_memory_equal(&fx.out, &fx.pattern, sizeof(fx.out));
    }
    return s;
}

/* --- rcal_params_to_calibration ------------------------------------------------------ */

static void test_convert_copies_chains_and_splits_the_64_bit_numbers(void** state)
{
    (void)state;
    verified();
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    assert_int_equal(convert(&limits), RCAL_OK);
    const rcal_calibration_t* cal = &fx.out.cal;
    assert_memory_equal(&cal->nominal, &fx.robot, sizeof(fx.robot));
    assert_memory_equal(&cal->calibrated, &fx.calibrated, sizeof(fx.calibrated));
    assert_int_equal(cal->task_dim, 6);
    assert_true(cal->sequence == (uint64_t)T0);
    assert_true((cal->sequence >> 32) == ((uint64_t)T0 >> 32));
    assert_true((cal->sequence & 0xFFFFFFFFU) == ((uint64_t)T0 & 0xFFFFFFFFU));
    assert_true((cal->model_hash >> 32) == (HASH >> 32));
    assert_true((cal->model_hash & 0xFFFFFFFFU) == (HASH & 0xFFFFFFFFU));
    /* The message asks for 0.1 rad per joint, the controller allows 5 deg: 5 deg wins. */
    for (int i = 0; i < 6; ++i) {
        RCAL_ASSERT_NEAR(cal->max_correction[i], 0.08726646259971647, 0.0, RCAL_TOL(1e-15, 1e-7));
    }
    /* The robot's joint limits, as the message carries them (version 2). */
    for (int i = 0; i < 6; ++i) {
        assert_true(cal->joint_min[i] == RCAL_REAL_C(-3.0) && cal->joint_max[i] == RCAL_REAL_C(2.5));
    }
    for (int i = 6; i < RCAL_MAX_JOINTS; ++i) {
        assert_true(cal->max_correction[i] == RCAL_REAL_C(0.0));
        assert_true(cal->joint_min[i] == RCAL_REAL_C(0.0) && cal->joint_max[i] == RCAL_REAL_C(0.0));
    }
    /* The record passes the controller's own install validation. */
    assert_int_equal(rcal_calibration_validate(cal, &fx.robot, HASH, &limits), RCAL_OK);
}

static void test_convert_takes_the_tighter_joint_bound(void** state)
{
    (void)state;
    fx.msg.max_correction[0] = 0.01;  /* tighter than the controller's 5 deg */
    fx.msg.max_correction[3] = 0.3;   /* looser */
    verified();
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    limits.max_correction_revolute = RCAL_REAL_C(0.05);
    assert_int_equal(convert(&limits), RCAL_OK);
    RCAL_ASSERT_NEAR(fx.out.cal.max_correction[0], 0.01, 0.0, RCAL_TOL(1e-15, 1e-7));
    RCAL_ASSERT_NEAR(fx.out.cal.max_correction[3], 0.05, 0.0, RCAL_TOL(1e-15, 1e-7));
    RCAL_ASSERT_NEAR(fx.out.cal.max_correction[5], 0.05, 0.0, RCAL_TOL(1e-15, 1e-7));
}

static void test_convert_prismatic_joints_use_the_length_ceiling(void** state)
{
    (void)state;
    static const rcal_test_dh_t scara[4] = {
        {RCAL_JOINT_REVOLUTE, 0.0, 0.4, 0.35, 0.0},
        {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.3, 0.0},
        {RCAL_JOINT_PRISMATIC, 0.0, 0.0, 0.0, 0.0},
        {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, 0.0},
    };
    rcal_test_model_from_dh(&fx.robot, scara, 4, NULL, NULL);
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.robot, 7, HASH);
    fx.msg.max_correction[2] = 0.02;
    verified();
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    limits.max_correction_prismatic = RCAL_REAL_C(0.01);
    assert_int_equal(convert(&limits), RCAL_OK);
    RCAL_ASSERT_NEAR(fx.out.cal.max_correction[2], 0.01, 0.0, RCAL_TOL(1e-15, 1e-7));
    RCAL_ASSERT_NEAR(fx.out.cal.max_correction[1], 0.08726646259971647, 0.0, RCAL_TOL(1e-15, 1e-7));
}

/* fx.msg through the receive path of a fresh controller with limits. */
static rcal_status_t receive_under(const rcal_calibration_limits_t* limits)
{
    assert_int_equal(rcal_slot_init(&fx.slot, &fx.robot, HASH, limits), RCAL_OK);
    rcal_link_init(&fx.link, &fx.slot, &fx.key, NULL, NULL);
    encode(&fx.key);
    return rcal_link_receive(&fx.link, fx.buf, RCAL_PARAMS_SIZE);
}

/* The calibrated chain in fx.msg moves a link by `moved` (a translation [m] or a
 * rotation [rad]); message_bound points at the message's bound of that kind and
 * limit at the controller's. Whichever of the two is tighter decides, at install (the
 * one validation of the record); the conversion itself checks no chain. */
static void expect_tighter_bound_decides(const double moved, double* const message_bound,
                                         rcal_calibration_limits_t* const limits, rcal_real_t* const limit)
{
    *message_bound = 0.9 * moved;
    verified();
    assert_int_equal(convert(limits), RCAL_OK);
    assert_int_equal(receive_under(limits), RCAL_E_BOUNDS);
    *message_bound = 1.1 * moved;
    verified();
    assert_int_equal(convert(limits), RCAL_OK);
    assert_int_equal(receive_under(limits), RCAL_OK);
    *limit = (rcal_real_t)(0.9 * moved);
    assert_int_equal(receive_under(limits), RCAL_E_BOUNDS);
}

static void test_convert_enforces_the_message_link_bounds_when_tighter(void** state)
{
    (void)state;
    rcal_calibration_limits_t limits;
    /* Move link 2 of the calibrated chain by 3 mm (the controller allows 25 mm). */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.robot, T0, HASH);
    fx.msg.calibrated_link[2][10] += 0.003;
    rcal_calibration_limits_init(&limits);
    expect_tighter_bound_decides(0.003, &fx.msg.max_link_translation_m, &limits, &limits.max_link_translation_m);
    /* Turn link 4 by 0.01 rad about z (the controller allows 3 deg). */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.robot, T0, HASH);
    const double c = cos(0.01);
    const double s = sin(0.01);
    for (int r = 0; r < 3; ++r) {
        double* row = &fx.msg.calibrated_link[4][3 * r];
        const double x = row[0];
        const double y = row[1];
        row[0] = c * x + s * y;
        row[1] = -s * x + c * y;
    }
    rcal_calibration_limits_init(&limits);
    expect_tighter_bound_decides(0.01, &fx.msg.max_link_rotation_rad, &limits, &limits.max_link_rotation_rad);
}

static void test_convert_rejects_a_sequence_not_above_zero(void** state)
{
    (void)state;
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    /* Verified against an active sequence below zero, which no slot has. */
    const int64_t sequences[] = {0, -1, INT64_MIN};
    for (size_t i = 0; i < sizeof(sequences) / sizeof(sequences[0]); ++i) {
        fx.msg.sequence = sequences[i];
        encode(&fx.key);
        assert_int_equal(rcal_params_verify(&fx.key, HASH, INT64_MIN, fx.buf, RCAL_PARAMS_SIZE, &fx.params),
                         sequences[i] == INT64_MIN ? RCAL_E_STALE : RCAL_OK);
        if (sequences[i] != INT64_MIN) {
            assert_int_equal(convert(&limits), RCAL_E_STALE);
        }
    }
    fx.params.calibration.sequence = (uint64_t)INT64_MIN;
    assert_int_equal(convert(&limits), RCAL_E_STALE);
    fx.params.calibration.sequence = (uint64_t)INT64_MAX;
    assert_int_equal(convert(&limits), RCAL_OK);
    assert_true(fx.out.cal.sequence == (uint64_t)INT64_MAX);
}

/* --- rcal_link_receive --------------------------------------------------------------- */

static struct {
    rcal_calibration_t buffers[2];
    uint32_t state;
    rcal_link_counters_t counters;
} before;

static void remember(void)
{
    memcpy(before.buffers, fx.slot.buffer, sizeof(before.buffers));
    before.state = fx.slot.state;
    before.counters = fx.link.counters;
}

/* fx.buf (size bytes) is rejected with want, counted under its reason, and the slot
 * is bytewise unchanged. */
static void expect_rejected(const size_t size, const rcal_status_t want, const uint32_t reason, const char* what)
{
    remember();
    const rcal_status_t got = rcal_link_receive(&fx.link, fx.buf, size);
    if (got != want) {
        fail_msg("%s: got '%s', want '%s'", what, rcal_status_str(got), rcal_status_str(want));
    }
    assert_int_equal(rcal_params_reject_index(got), reason);
    assert_memory_equal(before.buffers, fx.slot.buffer, sizeof(before.buffers));
    assert_int_equal(fx.slot.state, before.state);
    assert_int_equal(fx.link.counters.received, before.counters.received + 1U);
    assert_int_equal(fx.link.counters.accepted, before.counters.accepted);
    for (uint32_t i = 0; i < RCAL_PARAMS_REJECT_COUNT; ++i) {
        assert_int_equal(fx.link.counters.rejected[i], before.counters.rejected[i] + ((i == reason) ? 1U : 0U));
    }
    assert_int_equal(fx.link.counters.last_error, want);
}

static uint64_t active_sequence(void)
{
    uint64_t sequence = 0U;
    uint64_t h = 0U;
    rcal_slot_identity(&fx.slot, &sequence, &h);
    return sequence;
}

static void accept(const int64_t sequence, const rcal_model_t* calibrated)
{
    rcal_test_message_fill(&fx.msg, &fx.robot, calibrated, sequence, HASH);
    encode(&fx.key);
    const uint32_t accepted = fx.link.counters.accepted;
    assert_int_equal(rcal_link_receive(&fx.link, fx.buf, RCAL_PARAMS_SIZE), RCAL_OK);
    assert_int_equal(fx.link.counters.accepted, accepted + 1U);
    assert_true(active_sequence() == (uint64_t)sequence);
    const rcal_calibration_t* cal = rcal_slot_acquire(&fx.slot);
    assert_memory_equal(&cal->calibrated, calibrated, sizeof(*calibrated));
    rcal_slot_release(&fx.slot, cal);
}

static void test_link_valid_message_becomes_active(void** state)
{
    (void)state;
    assert_true(active_sequence() == 0U);
    accept(T0, &fx.calibrated);
    accept(T0 + 1, &fx.calibrated2);
    assert_int_equal(fx.link.counters.received, 2);
    assert_int_equal(fx.link.counters.last_error, RCAL_OK);
    for (uint32_t i = 0; i < RCAL_PARAMS_REJECT_COUNT; ++i) {
        assert_int_equal(fx.link.counters.rejected[i], 0);
    }
    /* A correction with the active record moves the command. */
    static rcal_correction_data_t data;
    rcal_correction_data_init(&data, &fx.robot);
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    const rcal_real_t q_d[6] = {RCAL_REAL_C(0.1), RCAL_REAL_C(-0.7), RCAL_REAL_C(0.3),
                                RCAL_REAL_C(0.4), RCAL_REAL_C(0.5), RCAL_REAL_C(0.6)};
    rcal_real_t q_c[6];
    const rcal_calibration_t* cal = rcal_slot_acquire(&fx.slot);
    assert_int_equal(rcal_correct_joints(cal, &config, &data, q_d, q_c), RCAL_OK);
    rcal_slot_release(&fx.slot, cal);
    assert_true(memcmp(q_c, q_d, sizeof(q_d)) != 0);
}

static void test_link_every_bad_class_is_counted_under_its_reason(void** state)
{
    (void)state;
    accept(T0, &fx.calibrated);
    const rcalmsg_calibration_t valid = fx.msg;
    uint8_t old[RCAL_PARAMS_SIZE];
    memcpy(old, fx.buf, sizeof(old));

    /* truncated, extended, empty */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated2, T0 + 10, HASH);
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE - 1U, RCAL_E_MSG_FORMAT, RCAL_PARAMS_REJECT_FORMAT, "truncated");
    expect_rejected(100U, RCAL_E_MSG_FORMAT, RCAL_PARAMS_REJECT_FORMAT, "truncated to 100");
    expect_rejected(RCAL_PARAMS_SIZE + 1U, RCAL_E_MSG_FORMAT, RCAL_PARAMS_REJECT_FORMAT, "extended");
    expect_rejected(0U, RCAL_E_MSG_FORMAT, RCAL_PARAMS_REJECT_FORMAT, "empty");
    /* bit flips: in the fingerprint, the version, the body, the tag */
    const size_t bits[] = {3U, 8U * 9U + 1U, 8U * 500U + 4U, 8U * (RCAL_PARAMS_SIZE - 1U)};
    const rcal_status_t flips[] = {RCAL_E_MSG_FORMAT, RCAL_E_MSG_VERSION, RCAL_E_MSG_AUTH, RCAL_E_MSG_AUTH};
    const uint32_t flip_reasons[] = {RCAL_PARAMS_REJECT_FORMAT, RCAL_PARAMS_REJECT_VERSION, RCAL_PARAMS_REJECT_AUTH,
                                     RCAL_PARAMS_REJECT_AUTH};
    for (size_t i = 0; i < 4; ++i) {
        fx.buf[bits[i] / 8U] ^= (uint8_t)(1U << (bits[i] % 8U));
        expect_rejected(RCAL_PARAMS_SIZE, flips[i], flip_reasons[i], "bit flip");
        fx.buf[bits[i] / 8U] ^= (uint8_t)(1U << (bits[i] % 8U));
    }
    /* forged: signed with another key */
    encode(&fx.other_key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_MSG_AUTH, RCAL_PARAMS_REJECT_AUTH, "wrong key");
    /* another version, correctly signed */
    fx.msg.version = 1; /* the layout before joint limits */
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_MSG_VERSION, RCAL_PARAMS_REJECT_VERSION, "version 1");
    /* replayed: the very message accepted before, and an older sequence */
    memcpy(fx.buf, old, sizeof(old));
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_STALE, RCAL_PARAMS_REJECT_REPLAY, "replayed");
    fx.msg = valid;
    fx.msg.sequence = T0 - 1;
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_STALE, RCAL_PARAMS_REJECT_REPLAY, "older sequence");
    /* another robot: other model hash, correctly signed */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated2, T0 + 11, HASH ^ 1U);
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_MISMATCH, RCAL_PARAMS_REJECT_ROBOT, "other model hash");
    /* the right hash but another nominal chain (the slot's robot check) */
    static rcal_model_t other;
    other = fx.robot;
    other.link[1].p[0] = (rcal_real_t)(other.link[1].p[0] + 0.001);
    rcal_test_message_fill(&fx.msg, &other, &other, T0 + 12, HASH);
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_MISMATCH, RCAL_PARAMS_REJECT_ROBOT, "other nominal chain");
    /* invalid content: a non-finite bound, a chain beyond the controller's limits */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated2, T0 + 13, HASH);
    fx.msg.max_correction[2] = NAN;
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_NONFINITE, RCAL_PARAMS_REJECT_INVALID, "NaN bound");
    /* joint limits the wrong way round, or not finite: refused at install */
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated2, T0 + 13, HASH);
    fx.msg.joint_min[1] = 2.5;
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_ARG, RCAL_PARAMS_REJECT_INVALID, "joint_min >= joint_max");
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated2, T0 + 13, HASH);
    fx.msg.joint_max[4] = INFINITY;
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_NONFINITE, RCAL_PARAMS_REJECT_INVALID, "infinite joint limit");
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.robot, T0 + 14, HASH);
    fx.msg.calibrated_link[3][11] += 0.03; /* 30 mm: within the message's 50, beyond the slot's 25 */
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_BOUNDS, RCAL_PARAMS_REJECT_INVALID, "beyond the limits");
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.robot, T0 + 15, HASH);
    fx.msg.calibrated_link[3][11] += 0.01;
    fx.msg.max_link_translation_m = 0.005; /* the message's own, tighter bound */
    encode(&fx.key);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_BOUNDS, RCAL_PARAMS_REJECT_INVALID, "beyond its own bound");

    /* Through all of it the first calibration stayed active, and still a newer one
     * goes in. */
    assert_true(active_sequence() == (uint64_t)T0);
    assert_int_equal(fx.link.counters.accepted, 1);
    accept(T0 + 20, &fx.calibrated2);
    assert_int_equal(fx.link.counters.last_error, RCAL_E_BOUNDS); /* the last rejection's */
}

static void wait_then_release(void* context)
{
    assert_ptr_equal(context, &fx);
    fx.waits++;
    if ((fx.release_after != 0) && (fx.waits == fx.release_after) && (fx.held != NULL)) {
        rcal_slot_release(&fx.slot, fx.held);
        fx.held = NULL;
    }
}

/* A reader holds the record two installs back: the spare buffer. */
static void hold_the_spare_buffer(void)
{
    accept(T0, &fx.calibrated);
    fx.held = rcal_slot_acquire(&fx.slot);
    accept(T0 + 1, &fx.calibrated2);
    rcal_test_message_fill(&fx.msg, &fx.robot, &fx.calibrated, T0 + 2, HASH);
    encode(&fx.key);
}

static void test_link_retries_while_a_reader_holds_the_spare_buffer(void** state)
{
    (void)state;
    rcal_link_init(&fx.link, &fx.slot, &fx.key, wait_then_release, &fx);
    assert_int_equal(fx.link.install_attempts, RCAL_LINK_INSTALL_ATTEMPTS);
    hold_the_spare_buffer();
    fx.release_after = 3;
    assert_int_equal(rcal_link_receive(&fx.link, fx.buf, RCAL_PARAMS_SIZE), RCAL_OK);
    assert_int_equal(fx.waits, 3);
    assert_int_equal(fx.link.counters.busy, 3);
    assert_int_equal(fx.link.counters.accepted, 3);
    assert_true(active_sequence() == (uint64_t)(T0 + 2));
}

static void test_link_gives_up_after_its_attempts(void** state)
{
    (void)state;
    rcal_link_init(&fx.link, &fx.slot, &fx.key, wait_then_release, &fx);
    fx.link.install_attempts = 4U;
    hold_the_spare_buffer();
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_BUSY, RCAL_PARAMS_REJECT_OTHER, "held throughout");
    assert_int_equal(fx.waits, 3);
    assert_int_equal(fx.link.counters.busy, 4);
    assert_true(active_sequence() == (uint64_t)(T0 + 1));
    /* Without a wait function there is one attempt. */
    rcal_link_init(&fx.link, &fx.slot, &fx.key, NULL, NULL);
    assert_int_equal(fx.link.install_attempts, 1);
    expect_rejected(RCAL_PARAMS_SIZE, RCAL_E_BUSY, RCAL_PARAMS_REJECT_OTHER, "no retry");
    assert_int_equal(fx.link.counters.busy, 1);
    /* Released, the same message goes in. */
    rcal_slot_release(&fx.slot, fx.held);
    fx.held = NULL;
    assert_int_equal(rcal_link_receive(&fx.link, fx.buf, RCAL_PARAMS_SIZE), RCAL_OK);
    assert_true(active_sequence() == (uint64_t)(T0 + 2));
}

static void test_link_reject_index_maps_every_status(void** state)
{
    (void)state;
    assert_int_equal(rcal_params_reject_index(RCAL_E_MSG_FORMAT), RCAL_PARAMS_REJECT_FORMAT);
    assert_int_equal(rcal_params_reject_index(RCAL_E_MSG_VERSION), RCAL_PARAMS_REJECT_VERSION);
    assert_int_equal(rcal_params_reject_index(RCAL_E_MSG_AUTH), RCAL_PARAMS_REJECT_AUTH);
    assert_int_equal(rcal_params_reject_index(RCAL_E_STALE), RCAL_PARAMS_REJECT_REPLAY);
    assert_int_equal(rcal_params_reject_index(RCAL_E_MISMATCH), RCAL_PARAMS_REJECT_ROBOT);
    assert_int_equal(rcal_params_reject_index(RCAL_E_ARG), RCAL_PARAMS_REJECT_INVALID);
    assert_int_equal(rcal_params_reject_index(RCAL_E_NONFINITE), RCAL_PARAMS_REJECT_INVALID);
    assert_int_equal(rcal_params_reject_index(RCAL_E_RANGE), RCAL_PARAMS_REJECT_INVALID);
    assert_int_equal(rcal_params_reject_index(RCAL_E_BOUNDS), RCAL_PARAMS_REJECT_INVALID);
    assert_int_equal(rcal_params_reject_index(RCAL_E_BUSY), RCAL_PARAMS_REJECT_OTHER);
    assert_int_equal(rcal_params_reject_index(RCAL_E_SINGULAR), RCAL_PARAMS_REJECT_OTHER);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_convert_copies_chains_and_splits_the_64_bit_numbers, setup),
        cmocka_unit_test_setup(test_convert_takes_the_tighter_joint_bound, setup),
        cmocka_unit_test_setup(test_convert_prismatic_joints_use_the_length_ceiling, setup),
        cmocka_unit_test_setup(test_convert_enforces_the_message_link_bounds_when_tighter, setup),
        cmocka_unit_test_setup(test_convert_rejects_a_sequence_not_above_zero, setup),
        cmocka_unit_test_setup(test_link_valid_message_becomes_active, setup),
        cmocka_unit_test_setup(test_link_every_bad_class_is_counted_under_its_reason, setup),
        cmocka_unit_test_setup(test_link_retries_while_a_reader_holds_the_spare_buffer, setup),
        cmocka_unit_test_setup(test_link_gives_up_after_its_attempts, setup),
        cmocka_unit_test_setup(test_link_reject_index_maps_every_status, setup),
    };
    return cmocka_run_group_tests_name("link", tests, NULL, NULL);
}
