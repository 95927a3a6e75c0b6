/* Decoding and verification of calibration messages. Messages are encoded by LCM's
 * own generated C encoder (lcm-gen --c-no-pubsub), the reference for the firmware's
 * decoder. Every bad message class is rejected with its own status and leaves the
 * output untouched (checked against a fill pattern, with guard words behind it). The
 * chains are the record's, validated once at install: those cases go through the
 * receive path (rcal_link_receive). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_messages.h"
#include "rcal_test_models.h"
#include "rcalmsg_calibration_t.h"
#include "rcalmsg_joint_target_t.h"

/* This robot's model hash: the top bit set, so the uint64 -> int64 carriage shows. */
#define HASH UINT64_C(0xF00DFACE12345678)
#define ACTIVE INT64_C(1000)
#define FILL 0xA5

typedef struct {
    rcal_params_t out;
    uint32_t guard[4];
} output_t;

static struct {
    rcal_hmac_key_t key;
    rcal_hmac_key_t other_key;
    rcal_model_t nominal;
    rcal_model_t calibrated;
    rcalmsg_calibration_t msg;
    uint8_t buf[RCAL_PARAMS_SIZE + 64];
    output_t result;
    output_t pattern;
} fx;

static int setup(void** state)
{
    (void)state;
    memset(&fx, 0, sizeof(fx));
    rcal_test_key(&fx.key);
    rcal_test_other_key(&fx.other_key);
    rcal_test_model_from_dh(&fx.nominal, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = 42;
    rcal_test_perturb_model(&fx.calibrated, &fx.nominal, &rng, 0.01, 0.002);
    rcal_test_message_fill(&fx.msg, &fx.nominal, &fx.calibrated, ACTIVE + 1, HASH);
    memset(&fx.pattern, FILL, sizeof(fx.pattern));
    for (int i = 0; i < 4; ++i) {
        fx.pattern.guard[i] = RCAL_GUARD_WORD;
    }
    return 0;
}

/* Encodes and signs fx.msg into fx.buf (with key, or unsigned when NULL). */
static void encode(const rcal_hmac_key_t* key)
{
    assert_int_equal(rcal_test_message_encode(&fx.msg, key, fx.buf), (int)RCAL_PARAMS_SIZE);
}

static rcal_status_t verify_buf(const size_t size, const uint64_t hash, const int64_t active)
{
    fx.result = fx.pattern;
    return rcal_params_verify(&fx.key, hash, active, fx.buf, size, &fx.result.out);
}

/* The message in fx.buf (size bytes) is rejected with want, and nothing is written. */
static void expect_rejected_as(const size_t size, const uint64_t hash, const int64_t active, const rcal_status_t want,
                               const char* what)
{
    const rcal_status_t got = verify_buf(size, hash, active);
    if (got != want) {
        fail_msg("%s: got '%s', want '%s'", what, rcal_status_str(got), rcal_status_str(want));
    }
    assert_memory_equal(&fx.result, &fx.pattern, sizeof(fx.result));
}

/* fx.msg, signed with the right key, passes verification (its chains and joint limits
 * are the record's, not the message's, to check) and the receive path of a controller
 * of fx.nominal rejects it with want at install, the record's one validation. */
static void expect_install_rejected_as(const rcal_status_t want, const char* what)
{
    encode(&fx.key);
    if (verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE) != RCAL_OK) {
        fail_msg("%s: not verified", what);
    }
    static rcal_slot_t slot;
    static rcal_link_t link;
    assert_int_equal(rcal_slot_init(&slot, &fx.nominal, HASH, NULL), RCAL_OK);
    rcal_link_init(&link, &slot, &fx.key, NULL, NULL);
    const rcal_status_t got = rcal_link_receive(&link, fx.buf, RCAL_PARAMS_SIZE);
    if (got != want) {
        fail_msg("%s: got '%s', want '%s'", what, rcal_status_str(got), rcal_status_str(want));
    }
    assert_true(rcal_slot_acquire(&slot)->sequence == 0U);
    rcal_slot_release(&slot, slot.buffer);
}

/* Encodes and signs fx.msg with the right key, then expects want. */
static void expect_signed_rejected_as(const rcal_status_t want, const char* what)
{
    encode(&fx.key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, want, what);
}

static void check_guards(void)
{
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(fx.result.guard[i], RCAL_GUARD_WORD);
    }
}

/* The decoded real equals the message's double as the compiler rounds it (exact in
 * double builds). Bitwise, so -0.0 and the last ulp count. */
static void expect_real_from(const rcal_real_t got, const double want)
{
    const rcal_real_t w = (rcal_real_t)want;
    if (memcmp(&got, &w, sizeof(w)) != 0) {
        fail_msg("decoded %.17g, want %.17g (from %.17g)", (double)got, (double)w, want);
    }
}

/* Everything in out matches msg field by field. */
static void expect_decoded(const rcal_params_t* params, const rcalmsg_calibration_t* msg)
{
    const rcal_calibration_t* const out = &params->calibration;
    assert_true(out->sequence == (uint64_t)msg->sequence);
    uint64_t hash;
    memcpy(&hash, &msg->model_hash, sizeof(hash));
    assert_true(out->model_hash == hash);
    assert_int_equal(params->utime, msg->utime);
    assert_int_equal(out->task_dim, msg->task_dim);
    const uint32_t n = (uint32_t)msg->joint_count;
    const rcal_model_t* chains[2] = {&out->nominal, &out->calibrated};
    const double(*links[2])[12] = {msg->nominal_link, msg->calibrated_link};
    for (int c = 0; c < 2; ++c) {
        assert_int_equal(chains[c]->joint_count, n);
        for (uint32_t i = 0; i < RCAL_MAX_JOINTS; ++i) {
            assert_int_equal(chains[c]->joint_type[i], i < n ? (uint8_t)msg->joint_type[i] : 0);
        }
        for (uint32_t i = 0; i <= RCAL_MAX_JOINTS; ++i) {
            for (int k = 0; k < 12; ++k) {
                const rcal_real_t got = k < 9 ? chains[c]->link[i].R[k] : chains[c]->link[i].p[k - 9];
                expect_real_from(got, i <= n ? links[c][i][k] : 0.0);
            }
        }
    }
    expect_real_from(params->max_link_translation_m, msg->max_link_translation_m);
    expect_real_from(params->max_link_rotation_rad, msg->max_link_rotation_rad);
    for (uint32_t i = 0; i < RCAL_MAX_JOINTS; ++i) { /* the tests build with RCAL_MAX_JOINTS = 8 */
        expect_real_from(out->max_correction[i], msg->max_correction[i]);
        expect_real_from(out->joint_min[i], msg->joint_min[i]);
        expect_real_from(out->joint_max[i], msg->joint_max[i]);
    }
}

static void test_params_layout_matches_lcm_gen(void** state)
{
    (void)state;
    /* The decoder's constants against lcm-gen's output (test_lcm_types pins both). */
    assert_true((uint64_t)__rcalmsg_calibration_t_get_hash() == RCAL_PARAMS_FINGERPRINT);
    assert_int_equal(rcalmsg_calibration_t_encoded_size(&fx.msg), RCAL_PARAMS_SIZE);
    assert_int_equal(RCAL_PARAMS_VERSION, 2);
}

static void test_params_valid_message_round_trips_exactly(void** state)
{
    (void)state;
    encode(&fx.key);
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE), RCAL_OK);
    check_guards();
    expect_decoded(&fx.result.out, &fx.msg);
    /* The chains come back as the very models that went in. */
    assert_memory_equal(&fx.result.out.calibration.nominal, &fx.nominal, sizeof(fx.nominal));
    assert_memory_equal(&fx.result.out.calibration.calibrated, &fx.calibrated, sizeof(fx.calibrated));
    assert_true(fx.result.out.calibration.model_hash == HASH);
    assert_true(fx.result.out.calibration.sequence == (uint64_t)(ACTIVE + 1));
}

static void test_params_tag_is_hmac_of_the_encoding_with_tag_zeroed(void** state)
{
    (void)state;
    encode(&fx.key);
    uint8_t zeroed[RCAL_PARAMS_SIZE];
    memcpy(zeroed, fx.buf, sizeof(zeroed));
    memset(&zeroed[RCAL_PARAMS_TAG_OFFSET], 0, RCAL_SHA256_SIZE);
    rcal_hmac_sha256_t ctx;
    uint8_t tag[RCAL_SHA256_SIZE];
    rcal_hmac_sha256_init(&ctx, &fx.key);
    rcal_hmac_sha256_update(&ctx, zeroed, sizeof(zeroed));
    rcal_hmac_sha256_final(&ctx, tag);
    assert_memory_equal(tag, &fx.buf[RCAL_PARAMS_TAG_OFFSET], RCAL_SHA256_SIZE);
    /* and the tag is the last field of LCM's encoding */
    memcpy(fx.msg.auth_tag, tag, sizeof(tag));
    uint8_t lcm[RCAL_PARAMS_SIZE];
    assert_int_equal(rcal_test_message_encode(&fx.msg, NULL, lcm), (int)RCAL_PARAMS_SIZE);
    assert_memory_equal(lcm, fx.buf, RCAL_PARAMS_SIZE);
}

static void test_params_random_messages_decode_as_lcm_encoded_them(void** state)
{
    (void)state;
    uint64_t rng = 7;
    static const int8_t dims[3] = {3, 5, 6};
    for (int trial = 0; trial < 300; ++trial) {
        const uint32_t n = 1U + (uint32_t)rcal_test_uniform(&rng, 0.0, 8.0);
        rcal_test_random_model(&fx.nominal, &rng, n);
        rcal_test_perturb_model(&fx.calibrated, &fx.nominal, &rng, 0.05, 0.01);
        const uint64_t hash = (uint64_t)rcal_test_uniform(&rng, 0.0, 1.8e19);
        const int64_t active = (int64_t)rcal_test_uniform(&rng, -1e18, 1e18);
        rcal_test_message_fill(&fx.msg, &fx.nominal, &fx.calibrated, active + 1 + (int64_t)trial, hash);
        fx.msg.utime = (int64_t)rcal_test_uniform(&rng, -9e18, 9e18);
        fx.msg.task_dim = dims[trial % 3];
        fx.msg.max_link_translation_m = rcal_test_uniform(&rng, 1e-6, 1.0);
        fx.msg.max_link_rotation_rad = rcal_test_uniform(&rng, 1e-6, 3.0);
        for (uint32_t i = 0; i < n; ++i) {
            fx.msg.max_correction[i] = rcal_test_uniform(&rng, 1e-6, 1.0);
            fx.msg.joint_min[i] = rcal_test_uniform(&rng, -100.0, 0.0);
            fx.msg.joint_max[i] = rcal_test_uniform(&rng, 0.0, 100.0);
        }
        encode(&fx.key);
        assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, hash, active), RCAL_OK);
        check_guards();
        expect_decoded(&fx.result.out, &fx.msg);
    }
}

/* One number through the decoder: link[0].p[0] of both chains. */
static void expect_number(const double value)
{
    fx.msg.nominal_link[0][9] = value;
    fx.msg.calibrated_link[0][9] = value;
    encode(&fx.key);
    const rcal_real_t want = (rcal_real_t)value;
    if (isfinite(want)) {
        if (verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE) != RCAL_OK) {
            fail_msg("%.17g (%a) was rejected", value, value);
        }
        expect_real_from(fx.result.out.calibration.nominal.link[0].p[0], value);
        expect_real_from(fx.result.out.calibration.calibrated.link[0].p[0], value);
    } else {
        expect_install_rejected_as(RCAL_E_NONFINITE, "beyond the real type's range");
    }
}

static double from_bits(const uint64_t bits)
{
    double d;
    memcpy(&d, &bits, sizeof(d));
    return d;
}

static void test_params_numbers_round_as_the_hardware_does(void** state)
{
    (void)state;
    /* In float builds the decoder rounds doubles in integer arithmetic (no software
     * double on a single-precision FPU); the compiler's conversion is the truth.
     * Ties, subnormals, the overflow edge, then random numbers of every magnitude. */
    const double edges[] = {0.0, -0.0, 1.0, -1.5, (double)FLT_MAX, -(double)FLT_MAX,
                            (double)FLT_MAX * (1.0 + 0x1p-25), (double)FLT_MAX * (1.0 + 0x1p-24),
                            (double)FLT_MAX * (1.0 + 0x1.8p-24), 1e39, -1e300, DBL_MAX, (double)FLT_MIN,
                            (double)FLT_MIN * (1.0 - 0x1p-24), 0x1p-149, 0x1p-150, 0x1.0000001p-150, 0x3p-150,
                            0x5p-150, 0x1p-151, -0x1p-149, DBL_MIN, 0x1p-1074, 1.0 + 0x1p-24, 1.0 + 0x3p-24,
                            1.0 + 0x1p-24 + 0x1p-52, 0.1, -2.0 / 3.0, 16777217.0, 0x1.fffffffp-127};
    for (size_t i = 0; i < sizeof(edges) / sizeof(edges[0]); ++i) {
        expect_number(edges[i]);
    }
    uint64_t rng = 99;
    for (int trial = 0; trial < 3000; ++trial) {
        /* Exponents around the float range, random sign and mantissa; every fourth a
         * tie exactly halfway between two floats. */
        const uint64_t exponent = (uint64_t)rcal_test_uniform(&rng, 1023.0 - 160.0, 1023.0 + 140.0);
        uint64_t mantissa = (uint64_t)rcal_test_uniform(&rng, 0.0, 4503599627370496.0);
        if (trial % 4 == 0) {
            mantissa = (mantissa & ~((UINT64_C(1) << 29) - 1U)) | (UINT64_C(1) << 28);
        }
        const uint64_t sign = (trial & 1) ? (UINT64_C(1) << 63) : 0U;
        expect_number(from_bits(sign | (exponent << 52) | mantissa));
    }
}

static void test_params_every_bit_flip_is_rejected(void** state)
{
    (void)state;
    encode(&fx.key);
    for (size_t bit = 0; bit < 8U * RCAL_PARAMS_SIZE; ++bit) {
        const size_t byte = bit / 8U;
        fx.buf[byte] ^= (uint8_t)(1U << (bit % 8U));
        const rcal_status_t want = byte < 8U ? RCAL_E_MSG_FORMAT : byte < 12U ? RCAL_E_MSG_VERSION : RCAL_E_MSG_AUTH;
        const rcal_status_t got = verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE);
        if (got != want) {
            fail_msg("bit %zu flipped: got '%s', want '%s'", bit, rcal_status_str(got), rcal_status_str(want));
        }
        assert_memory_equal(&fx.result, &fx.pattern, sizeof(fx.result));
        fx.buf[byte] ^= (uint8_t)(1U << (bit % 8U));
    }
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE), RCAL_OK);
}

static void test_params_truncated_or_extended_is_a_format_error(void** state)
{
    (void)state;
    encode(&fx.key);
    const size_t sizes[] = {0, 1, 8, 12, RCAL_PARAMS_TAG_OFFSET, RCAL_PARAMS_SIZE - 1, RCAL_PARAMS_SIZE + 1,
                            RCAL_PARAMS_SIZE + 64};
    for (size_t i = 0; i < sizeof(sizes) / sizeof(sizes[0]); ++i) {
        expect_rejected_as(sizes[i], HASH, ACTIVE, RCAL_E_MSG_FORMAT, "wrong size");
    }
    fx.result = fx.pattern;
    assert_int_equal(rcal_params_verify(&fx.key, HASH, ACTIVE, NULL, 0, &fx.result.out), RCAL_E_MSG_FORMAT);
    assert_memory_equal(&fx.result, &fx.pattern, sizeof(fx.result));
}

static void test_params_another_type_is_a_format_error(void** state)
{
    (void)state;
    /* A joint target is no calibration: wrong size and wrong fingerprint. */
    rcalmsg_joint_target_t target;
    memset(&target, 0, sizeof(target));
    const int size = rcalmsg_joint_target_t_encode(fx.buf, 0, (int)sizeof(fx.buf), &target);
    assert_true(size > 0);
    expect_rejected_as((size_t)size, HASH, ACTIVE, RCAL_E_MSG_FORMAT, "joint_target_t");
    /* The right size with another fingerprint, even correctly signed. */
    encode(&fx.key);
    memcpy(fx.buf, &fx.buf[100], 8);
    assert_int_equal(rcal_params_sign(&fx.key, fx.buf, RCAL_PARAMS_SIZE), RCAL_OK);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_FORMAT, "wrong fingerprint");
}

static void test_params_other_version_is_rejected(void** state)
{
    (void)state;
    const int32_t versions[] = {0, 1, 3, -1, INT32_MAX};
    for (size_t i = 0; i < sizeof(versions) / sizeof(versions[0]); ++i) {
        fx.msg.version = versions[i];
        expect_signed_rejected_as(RCAL_E_MSG_VERSION, "version");
    }
}

static void test_params_forged_tag_or_wrong_key_fails_authentication(void** state)
{
    (void)state;
    encode(&fx.other_key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_AUTH, "wrong key");
    encode(NULL);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_AUTH, "no tag");
    /* A valid message whose sequence is raised afterwards (a replay made "newer"). */
    encode(&fx.key);
    fx.msg.sequence += 1000;
    uint8_t signed_tag[RCAL_SHA256_SIZE];
    memcpy(signed_tag, &fx.buf[RCAL_PARAMS_TAG_OFFSET], sizeof(signed_tag));
    encode(NULL);
    memcpy(&fx.buf[RCAL_PARAMS_TAG_OFFSET], signed_tag, sizeof(signed_tag));
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_AUTH, "edited after signing");
    /* An empty key is a key like any other: it does not verify what another signed. */
    rcal_hmac_key_t empty;
    rcal_hmac_key_init(&empty, NULL, 0);
    encode(&empty);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_AUTH, "empty key");
}

static void test_params_old_sequence_is_a_replay(void** state)
{
    (void)state;
    const int64_t sequences[] = {ACTIVE, ACTIVE - 1, 0, -1, INT64_MIN};
    for (size_t i = 0; i < sizeof(sequences) / sizeof(sequences[0]); ++i) {
        fx.msg.sequence = sequences[i];
        expect_signed_rejected_as(RCAL_E_STALE, "old sequence");
    }
    /* Accepted once, the same message is a replay for the controller that took it. */
    fx.msg.sequence = ACTIVE + 5;
    encode(&fx.key);
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE), RCAL_OK);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, (int64_t)fx.result.out.calibration.sequence,
                       RCAL_E_STALE, "sent again");
    fx.msg.sequence = INT64_MAX;
    encode(&fx.key);
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, INT64_MAX - 1), RCAL_OK);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, INT64_MAX, RCAL_E_STALE, "at the maximum");
}

static void test_params_other_robot_is_rejected(void** state)
{
    (void)state;
    encode(&fx.key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH ^ (UINT64_C(1) << 63), ACTIVE, RCAL_E_MISMATCH, "top bit");
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH ^ 1U, ACTIVE, RCAL_E_MISMATCH, "low bit");
    expect_rejected_as(RCAL_PARAMS_SIZE, 0, ACTIVE, RCAL_E_MISMATCH, "zero");
}

static void test_params_bad_structure_is_rejected(void** state)
{
    (void)state;
    const rcalmsg_calibration_t good = fx.msg;
    const int8_t counts[] = {0, 9, -1, INT8_MIN};
    for (size_t i = 0; i < sizeof(counts) / sizeof(counts[0]); ++i) {
        fx.msg = good;
        fx.msg.joint_count = counts[i];
        expect_signed_rejected_as(RCAL_E_ARG, "joint count");
    }
    const int8_t dims[] = {0, 1, 2, 4, 7, -6};
    for (size_t i = 0; i < sizeof(dims) / sizeof(dims[0]); ++i) {
        fx.msg = good;
        fx.msg.task_dim = dims[i];
        expect_signed_rejected_as(RCAL_E_ARG, "task dims");
    }
    fx.msg = good;
    fx.msg.joint_type[2] = 2;
    expect_signed_rejected_as(RCAL_E_ARG, "joint type 2");
    fx.msg = good;
    fx.msg.joint_type[0] = -1;
    expect_signed_rejected_as(RCAL_E_ARG, "joint type -1");
    /* What the layout says is zero must be zero, -0.0 included. */
    fx.msg = good;
    fx.msg.joint_type[6] = 1;
    expect_signed_rejected_as(RCAL_E_ARG, "unused joint type");
    fx.msg = good;
    fx.msg.nominal_link[7][0] = 1.0;
    expect_signed_rejected_as(RCAL_E_ARG, "unused nominal link");
    fx.msg = good;
    fx.msg.calibrated_link[8][11] = -0.0;
    expect_signed_rejected_as(RCAL_E_ARG, "unused calibrated link");
    fx.msg = good;
    fx.msg.max_correction[7] = 0.1;
    expect_signed_rejected_as(RCAL_E_ARG, "unused joint step");
    fx.msg = good;
    fx.msg.joint_min[7] = -0.0;
    expect_signed_rejected_as(RCAL_E_ARG, "unused joint_min");
    fx.msg = good;
    fx.msg.joint_max[6] = 1.0;
    expect_signed_rejected_as(RCAL_E_ARG, "unused joint_max");
}

static void test_params_bad_bounds_are_rejected(void** state)
{
    (void)state;
    const rcalmsg_calibration_t good = fx.msg;
    double* const bounds[] = {&fx.msg.max_link_translation_m, &fx.msg.max_link_rotation_rad,
                              &fx.msg.max_correction[0], &fx.msg.max_correction[5]};
    for (size_t i = 0; i < sizeof(bounds) / sizeof(bounds[0]); ++i) {
        const double nonfinite[] = {NAN, INFINITY, -INFINITY};
        for (size_t k = 0; k < 3; ++k) {
            fx.msg = good;
            *bounds[i] = nonfinite[k];
            expect_signed_rejected_as(RCAL_E_NONFINITE, "non-finite bound");
        }
        const double nonpositive[] = {0.0, -0.0, -1e-3};
        for (size_t k = 0; k < 3; ++k) {
            fx.msg = good;
            *bounds[i] = nonpositive[k];
            expect_signed_rejected_as(RCAL_E_RANGE, "bound <= 0");
        }
    }
}

static void test_params_bad_chains_are_rejected(void** state)
{
    (void)state;
    const rcalmsg_calibration_t good = fx.msg;
    fx.msg.calibrated_link[3][4] = NAN;
    expect_install_rejected_as(RCAL_E_NONFINITE, "NaN in calibrated R");
    fx.msg = good;
    fx.msg.nominal_link[6][10] = INFINITY;
    expect_install_rejected_as(RCAL_E_NONFINITE, "Inf in nominal p (the tool link)");
    fx.msg = good;
    for (int k = 0; k < 9; ++k) {
        fx.msg.calibrated_link[2][k] *= 1.001;
    }
    expect_install_rejected_as(RCAL_E_RANGE, "scaled rotation");
    fx.msg = good;
    fx.msg.nominal_link[0][1] += 1e-3;
    expect_install_rejected_as(RCAL_E_RANGE, "skewed rotation");
    fx.msg = good;
    for (int k = 6; k < 9; ++k) {
        fx.msg.calibrated_link[5][k] = -fx.msg.calibrated_link[5][k];
    }
    expect_install_rejected_as(RCAL_E_RANGE, "reflection");
}

static void test_params_checks_run_in_the_documented_order(void** state)
{
    (void)state;
    /* Each message breaks two rules; the earlier check must report. */
    const double good_r = fx.msg.nominal_link[1][0];
    const double good_c = fx.msg.calibrated_link[1][0];
    fx.msg.version = 3;
    encode(&fx.other_key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH, ACTIVE, RCAL_E_MSG_VERSION, "version before tag");
    fx.msg.version = RCAL_PARAMS_VERSION;
    fx.msg.sequence = ACTIVE;
    encode(&fx.other_key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH + 1U, ACTIVE, RCAL_E_MSG_AUTH, "tag before replay and robot");
    encode(&fx.key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH + 1U, ACTIVE, RCAL_E_STALE, "replay before robot");
    fx.msg.sequence = ACTIVE + 1;
    fx.msg.joint_count = 0;
    encode(&fx.key);
    expect_rejected_as(RCAL_PARAMS_SIZE, HASH + 1U, ACTIVE, RCAL_E_MISMATCH, "robot before structure");
    fx.msg.joint_count = 6;
    fx.msg.task_dim = 4;
    fx.msg.max_link_rotation_rad = NAN;
    expect_signed_rejected_as(RCAL_E_ARG, "structure before bounds");
    fx.msg.task_dim = 6;
    fx.msg.max_link_rotation_rad = -1.0;
    fx.msg.calibrated_link[1][0] = NAN;
    expect_signed_rejected_as(RCAL_E_RANGE, "bounds before chains");
    fx.msg.max_link_rotation_rad = 0.1;
    fx.msg.nominal_link[1][0] = 2.0;
    /* The chains are checked once, at install (rcal_calibration_validate): a NaN or Inf
     * in either chain before a rotation that is not one, then each chain. */
    expect_install_rejected_as(RCAL_E_NONFINITE, "non-finite before not orthonormal");
    fx.msg.calibrated_link[1][0] = good_c;
    expect_install_rejected_as(RCAL_E_RANGE, "the nominal chain");
    fx.msg.nominal_link[1][0] = good_r;
    fx.msg.calibrated_link[1][0] = NAN;
    expect_install_rejected_as(RCAL_E_NONFINITE, "and the calibrated chain");
}

static void test_params_one_and_eight_joints_are_accepted(void** state)
{
    (void)state;
    rcal_test_model_from_dh(&fx.nominal, rcal_test_mixed8, 8, NULL, NULL);
    uint64_t rng = 3;
    rcal_test_perturb_model(&fx.calibrated, &fx.nominal, &rng, 0.01, 0.002);
    rcal_test_message_fill(&fx.msg, &fx.nominal, &fx.calibrated, ACTIVE + 1, HASH);
    encode(&fx.key);
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE), RCAL_OK);
    expect_decoded(&fx.result.out, &fx.msg);
    assert_memory_equal(&fx.result.out.calibration.calibrated, &fx.calibrated, sizeof(fx.calibrated));
    rcal_test_model_from_dh(&fx.nominal, rcal_test_stanford + 2, 1, NULL, NULL);
    rcal_test_perturb_model(&fx.calibrated, &fx.nominal, &rng, 0.01, 0.002);
    rcal_test_message_fill(&fx.msg, &fx.nominal, &fx.calibrated, ACTIVE + 1, HASH);
    fx.msg.task_dim = 3;
    encode(&fx.key);
    assert_int_equal(verify_buf(RCAL_PARAMS_SIZE, HASH, ACTIVE), RCAL_OK);
    expect_decoded(&fx.result.out, &fx.msg);
    assert_int_equal(fx.result.out.calibration.nominal.joint_type[0], RCAL_JOINT_PRISMATIC);
    check_guards();
}

static void test_params_sign_refuses_a_wrong_size(void** state)
{
    (void)state;
    encode(NULL);
    uint8_t copy[sizeof(fx.buf)];
    memcpy(copy, fx.buf, sizeof(copy));
    assert_int_equal(rcal_params_sign(&fx.key, fx.buf, RCAL_PARAMS_SIZE - 1), RCAL_E_MSG_FORMAT);
    assert_int_equal(rcal_params_sign(&fx.key, fx.buf, RCAL_PARAMS_SIZE + 1), RCAL_E_MSG_FORMAT);
    assert_memory_equal(copy, fx.buf, sizeof(copy));
}

static void test_params_each_reason_has_its_counter_and_name(void** state)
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
    assert_int_equal(rcal_params_reject_index(RCAL_E_SINGULAR), RCAL_PARAMS_REJECT_OTHER);
    assert_true(RCAL_PARAMS_REJECT_OTHER < RCAL_PARAMS_REJECT_COUNT);
    /* Every status has its own name. */
    const rcal_status_t all[] = {RCAL_OK,           RCAL_E_ARG,         RCAL_E_NONFINITE, RCAL_E_RANGE,
                                 RCAL_E_SINGULAR,   RCAL_E_MSG_FORMAT,  RCAL_E_MSG_VERSION, RCAL_E_MSG_AUTH,
                                 RCAL_E_STALE, RCAL_E_MISMATCH};
    const size_t count = sizeof(all) / sizeof(all[0]);
    for (size_t i = 0; i < count; ++i) {
        assert_int_not_equal(all[i], -1);
        assert_string_not_equal(rcal_status_str(all[i]), "unknown");
        for (size_t k = 0; k < i; ++k) {
            assert_string_not_equal(rcal_status_str(all[i]), rcal_status_str(all[k]));
        }
    }
}

int main(void)
{
#define T(f) cmocka_unit_test_setup(f, setup)
    const struct CMUnitTest tests[] = {
        T(test_params_layout_matches_lcm_gen),
        T(test_params_valid_message_round_trips_exactly),
        T(test_params_tag_is_hmac_of_the_encoding_with_tag_zeroed),
        T(test_params_random_messages_decode_as_lcm_encoded_them),
        T(test_params_numbers_round_as_the_hardware_does),
        T(test_params_every_bit_flip_is_rejected),
        T(test_params_truncated_or_extended_is_a_format_error),
        T(test_params_another_type_is_a_format_error),
        T(test_params_other_version_is_rejected),
        T(test_params_forged_tag_or_wrong_key_fails_authentication),
        T(test_params_old_sequence_is_a_replay),
        T(test_params_other_robot_is_rejected),
        T(test_params_bad_structure_is_rejected),
        T(test_params_bad_bounds_are_rejected),
        T(test_params_bad_chains_are_rejected),
        T(test_params_checks_run_in_the_documented_order),
        T(test_params_one_and_eight_joints_are_accepted),
        T(test_params_sign_refuses_a_wrong_size),
        T(test_params_each_reason_has_its_counter_and_name),
    };
#undef T
    return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}
