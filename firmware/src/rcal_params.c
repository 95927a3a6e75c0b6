/* Decoding and verification of rcalmsg.calibration_t messages. The only file that
 * knows the wire layout (STYLE C9); it reads the bytes directly instead of including
 * lcm-gen's C, so the robot needs neither liblcm nor generated code, and the checks
 * run on the raw bytes before anything is converted. */
#include "rcal/rcal_params.h"

#include <string.h>

#include "rcal_internal.h"

/* Byte offsets of the fields in the LCM encoding (shared/lcm/rcalmsg/calibration_t.lcm):
 * big-endian, no padding, arrays row-major. */
#define OFF_FINGERPRINT 0U
#define OFF_VERSION 8U
#define OFF_UTIME 12U
#define OFF_SEQUENCE 20U
#define OFF_MODEL_HASH 28U
#define OFF_JOINT_COUNT 36U
#define OFF_JOINT_TYPE 37U
#define OFF_TASK_DIM 45U
#define OFF_NOMINAL 46U
#define LINK_BYTES (12U * 8U)
#define CHAIN_BYTES ((RCAL_PARAMS_MESSAGE_JOINTS + 1U) * LINK_BYTES)
#define OFF_CALIBRATED (OFF_NOMINAL + CHAIN_BYTES)
#define OFF_MAX_TRANSLATION (OFF_CALIBRATED + CHAIN_BYTES)
#define OFF_MAX_ROTATION (OFF_MAX_TRANSLATION + 8U)
#define OFF_MAX_CORRECTION (OFF_MAX_ROTATION + 8U)
#define JOINT_ROW_BYTES (8U * RCAL_PARAMS_MESSAGE_JOINTS)
#define OFF_JOINT_MIN (OFF_MAX_CORRECTION + JOINT_ROW_BYTES)
#define OFF_JOINT_MAX (OFF_JOINT_MIN + JOINT_ROW_BYTES)

/* The layout adds up to the size lcm-gen reports (checked again by the tests). */
typedef char layout_is_consistent[((OFF_JOINT_MAX + JOINT_ROW_BYTES) == RCAL_PARAMS_TAG_OFFSET) ? 1 : -1];

/* Most joints a message may carry on this build. */
#if RCAL_MAX_JOINTS < 8
#define MESSAGE_JOINT_LIMIT ((uint32_t)RCAL_MAX_JOINTS)
#else
#define MESSAGE_JOINT_LIMIT ((uint32_t)RCAL_PARAMS_MESSAGE_JOINTS)
#endif

static int64_t load_i64(const uint8_t* const p)
{
    /* Two's complement reinterpretation; memcpy keeps it defined behaviour. */
    const uint64_t u = load_be64(p);
    int64_t v;
    memcpy(&v, &u, sizeof(v));
    return v;
}

#if RCAL_SINGLE_PRECISION
/* IEEE 754 binary64 bits to the nearest binary32 (ties to even), in integer
 * arithmetic: a single-precision FPU has no double conversion, and the library must
 * not pull in software double routines (STYLE C6). Beyond the float range gives +-Inf,
 * below half the smallest subnormal +-0, NaN stays NaN (quieted), as the hardware
 * conversion does. */
static float float_from_double_bits(const uint64_t d)
{
    const uint32_t sign = (uint32_t)(d >> 32) & 0x80000000U;
    const uint32_t exponent = (uint32_t)(d >> 52) & 0x7FFU;
    const uint64_t mantissa = d & UINT64_C(0x000FFFFFFFFFFFFF);
    uint32_t f;
    if (exponent == 0x7FFU) {
        f = sign | 0x7F800000U | ((mantissa != 0U) ? (0x00400000U | (uint32_t)(mantissa >> 29)) : 0U);
    } else if (exponent > 1150U) { /* float biased exponent exponent - 896 >= 255 */
        f = sign | 0x7F800000U;
    } else if (exponent > 896U) { /* a normal float: keep 23 of 52 mantissa bits */
        const uint32_t kept = (uint32_t)(mantissa >> 29);
        const uint32_t rest = (uint32_t)(mantissa & 0x1FFFFFFFU);
        f = sign | ((exponent - 896U) << 23) | kept;
        /* A carry out of the mantissa correctly bumps the exponent, up to Inf. */
        if ((rest > 0x10000000U) || ((rest == 0x10000000U) && ((kept & 1U) != 0U))) {
            ++f;
        }
    } else if (exponent == 0U) { /* double subnormals are far below float's range */
        f = sign;
    } else { /* a float subnormal (or zero): significand * 2^(exponent - 926) */
        const uint64_t significand = mantissa | (UINT64_C(1) << 52);
        const uint32_t shift = 926U - exponent; /* >= 30 */
        if (shift >= 54U) {
            f = sign; /* below half the smallest subnormal: significand < 2^53 */
        } else {
            const uint64_t kept = significand >> shift;
            const uint64_t rest = significand & ((UINT64_C(1) << shift) - 1U);
            const uint64_t half = UINT64_C(1) << (shift - 1U);
            f = sign | (uint32_t)kept;
            if ((rest > half) || ((rest == half) && ((kept & 1U) != 0U))) {
                ++f;
            }
        }
    }
    float out;
    memcpy(&out, &f, sizeof(out));
    return out;
}
#endif

#if !RCAL_SINGLE_PRECISION
typedef char double_is_binary64[(sizeof(double) == 8U) ? 1 : -1];
#endif

static rcal_real_t load_real(const uint8_t* const p)
{
    const uint64_t bits = load_be64(p);
#if RCAL_SINGLE_PRECISION
    return float_from_double_bits(bits);
#else
    double v;
    memcpy(&v, &bits, sizeof(v));
    return v;
#endif
}

static bool all_zero(const uint8_t* const p, const size_t size)
{
    uint32_t any = 0U;
    for (size_t i = 0U; i < size; ++i) {
        any |= p[i];
    }
    return any == 0U;
}

/* Fully writes model from the chain at msg[offset]: joint types and links
 * 0..n from the message, everything else zero. */
static void decode_chain(const uint8_t* const msg, const uint32_t offset, const uint32_t n, rcal_model_t* const model)
{
    memset(model, 0, sizeof(*model));
    model->joint_count = n;
    for (uint32_t i = 0U; i < n; ++i) {
        model->joint_type[i] = msg[OFF_JOINT_TYPE + i];
    }
    for (uint32_t i = 0U; i <= n; ++i) {
        const uint8_t* const link = &msg[offset + i * LINK_BYTES];
        for (uint32_t k = 0U; k < 9U; ++k) {
            model->link[i].R[k] = load_real(&link[8U * k]);
        }
        for (uint32_t k = 0U; k < 3U; ++k) {
            model->link[i].p[k] = load_real(&link[8U * (9U + k)]);
        }
    }
}

static void message_tag(const rcal_hmac_key_t* const key, const uint8_t* const msg, uint8_t tag[RCAL_SHA256_SIZE])
{
    static const uint8_t zero_tag[RCAL_SHA256_SIZE] = {0};
    rcal_hmac_sha256_t ctx;
    rcal_hmac_sha256_init(&ctx, key);
    rcal_hmac_sha256_update(&ctx, msg, RCAL_PARAMS_TAG_OFFSET);
    rcal_hmac_sha256_update(&ctx, zero_tag, sizeof(zero_tag));
    rcal_hmac_sha256_final(&ctx, tag);
}

/* Joint count and types, task_dim, and the zeros the layout demands. */
static rcal_status_t check_structure(const uint8_t* const msg)
{
    const uint32_t n = msg[OFF_JOINT_COUNT];
    if ((n == 0U) || (n > MESSAGE_JOINT_LIMIT)) {
        return RCAL_E_ARG;
    }
    for (uint32_t i = 0U; i < n; ++i) {
        const uint8_t type = msg[OFF_JOINT_TYPE + i];
        if ((type != (uint8_t)RCAL_JOINT_REVOLUTE) && (type != (uint8_t)RCAL_JOINT_PRISMATIC)) {
            return RCAL_E_ARG;
        }
    }
    const uint8_t g = msg[OFF_TASK_DIM];
    if ((g != 3U) && (g != 5U) && (g != 6U)) {
        return RCAL_E_ARG;
    }
    const uint32_t unused = RCAL_PARAMS_MESSAGE_JOINTS - n;
    const size_t unused_links = (size_t)unused * LINK_BYTES;
    if (!all_zero(&msg[OFF_JOINT_TYPE + n], unused) ||
        !all_zero(&msg[OFF_NOMINAL + (n + 1U) * LINK_BYTES], unused_links) ||
        !all_zero(&msg[OFF_CALIBRATED + (n + 1U) * LINK_BYTES], unused_links) ||
        !all_zero(&msg[OFF_MAX_CORRECTION + 8U * n], 8U * (size_t)unused) ||
        !all_zero(&msg[OFF_JOINT_MIN + 8U * n], 8U * (size_t)unused) ||
        !all_zero(&msg[OFF_JOINT_MAX + 8U * n], 8U * (size_t)unused)) {
        return RCAL_E_ARG;
    }
    return RCAL_OK;
}

static rcal_status_t check_bound(const rcal_real_t bound)
{
    if (!real_is_finite(bound)) {
        return RCAL_E_NONFINITE;
    }
    return (bound > RCAL_REAL_C(0.0)) ? RCAL_OK : RCAL_E_RANGE;
}

static rcal_status_t check_bounds(const uint8_t* const msg, const uint32_t n)
{
    rcal_status_t s = check_bound(load_real(&msg[OFF_MAX_TRANSLATION]));
    if (s == RCAL_OK) {
        s = check_bound(load_real(&msg[OFF_MAX_ROTATION]));
    }
    for (uint32_t i = 0U; (i < n) && (s == RCAL_OK); ++i) {
        s = check_bound(load_real(&msg[OFF_MAX_CORRECTION + 8U * i]));
    }
    return s;
}

rcal_status_t rcal_params_verify(const rcal_hmac_key_t* const key, const uint64_t model_hash,
                                 const int64_t active_sequence, const uint8_t* const msg, const size_t size,
                                 rcal_params_t* const out)
{
    RCAL_ASSERT((key != NULL) && (out != NULL) && ((msg != NULL) || (size == 0U)));
    if ((size != RCAL_PARAMS_SIZE) || (load_be64(&msg[OFF_FINGERPRINT]) != RCAL_PARAMS_FINGERPRINT)) {
        return RCAL_E_MSG_FORMAT;
    }
    if (load_be32(&msg[OFF_VERSION]) != (uint32_t)RCAL_PARAMS_VERSION) {
        return RCAL_E_MSG_VERSION;
    }
    /* Nothing below runs on unauthenticated bytes. */
    uint8_t tag[RCAL_SHA256_SIZE];
    message_tag(key, msg, tag);
    if (!rcal_tag_equal(tag, &msg[RCAL_PARAMS_TAG_OFFSET])) {
        return RCAL_E_MSG_AUTH;
    }
    const int64_t sequence = load_i64(&msg[OFF_SEQUENCE]);
    if (sequence <= active_sequence) {
        return RCAL_E_STALE;
    }
    if (load_be64(&msg[OFF_MODEL_HASH]) != model_hash) {
        return RCAL_E_MISMATCH;
    }
    rcal_status_t s = check_structure(msg);
    const uint32_t n = msg[OFF_JOINT_COUNT];
    if (s == RCAL_OK) {
        s = check_bounds(msg, n);
    }
    if (s != RCAL_OK) {
        return s;
    }
    /* Every check of the message has passed: only now is *out written. The chains are
     * validated once, with the whole record, at install (rcal_calibration_validate). */
    memset(out, 0, sizeof(*out));
    rcal_calibration_t* const cal = &out->calibration;
    decode_chain(msg, OFF_NOMINAL, n, &cal->nominal);
    decode_chain(msg, OFF_CALIBRATED, n, &cal->calibrated);
    cal->task_dim = msg[OFF_TASK_DIM];
    cal->sequence = (uint64_t)sequence;
    cal->model_hash = model_hash;
    for (uint32_t i = 0U; i < n; ++i) {
        cal->max_correction[i] = load_real(&msg[OFF_MAX_CORRECTION + 8U * i]);
        cal->joint_min[i] = load_real(&msg[OFF_JOINT_MIN + 8U * i]);
        cal->joint_max[i] = load_real(&msg[OFF_JOINT_MAX + 8U * i]);
    }
    out->utime = load_i64(&msg[OFF_UTIME]);
    out->max_link_translation_m = load_real(&msg[OFF_MAX_TRANSLATION]);
    out->max_link_rotation_rad = load_real(&msg[OFF_MAX_ROTATION]);
    return RCAL_OK;
}

static rcal_real_t real_min(const rcal_real_t a, const rcal_real_t b)
{
    return (a < b) ? a : b;
}

rcal_status_t rcal_params_to_calibration(const rcal_params_t* const params, const rcal_calibration_limits_t* const limits,
                                         rcal_calibration_t* const cal)
{
    RCAL_ASSERT((params != NULL) && (limits != NULL) && (cal != NULL));
    const rcal_calibration_t* const from = &params->calibration;
    const uint64_t sequence = from->sequence;
    if ((sequence == 0U) || (sequence > (uint64_t)INT64_MAX)) {
        return RCAL_E_STALE;
    }
    *cal = *from;
    for (uint32_t i = 0U; i < (uint32_t)RCAL_MAX_JOINTS; ++i) {
        rcal_real_t bound = RCAL_REAL_C(0.0);
        if (i < from->nominal.joint_count) {
            const rcal_real_t ceiling = (from->nominal.joint_type[i] == (uint8_t)RCAL_JOINT_REVOLUTE)
                                            ? limits->max_correction_revolute
                                            : limits->max_correction_prismatic;
            bound = real_min(from->max_correction[i], ceiling);
        }
        cal->max_correction[i] = bound;
    }
    return RCAL_OK;
}

rcal_status_t rcal_params_sign(const rcal_hmac_key_t* const key, uint8_t* const msg, const size_t size)
{
    RCAL_ASSERT((key != NULL) && ((msg != NULL) || (size == 0U)));
    if (size != RCAL_PARAMS_SIZE) {
        return RCAL_E_MSG_FORMAT;
    }
    uint8_t tag[RCAL_SHA256_SIZE];
    message_tag(key, msg, tag);
    memcpy(&msg[RCAL_PARAMS_TAG_OFFSET], tag, sizeof(tag));
    return RCAL_OK;
}

uint32_t rcal_params_reject_index(const rcal_status_t status)
{
    RCAL_ASSERT(status != RCAL_OK);
    switch (status) {
    case RCAL_E_MSG_FORMAT:
        return RCAL_PARAMS_REJECT_FORMAT;
    case RCAL_E_MSG_VERSION:
        return RCAL_PARAMS_REJECT_VERSION;
    case RCAL_E_MSG_AUTH:
        return RCAL_PARAMS_REJECT_AUTH;
    case RCAL_E_STALE: /* the message's and the slot's replay check */
        return RCAL_PARAMS_REJECT_REPLAY;
    case RCAL_E_MISMATCH: /* the message's and the slot's robot check */
        return RCAL_PARAMS_REJECT_ROBOT;
    case RCAL_E_ARG:
    case RCAL_E_NONFINITE:
    case RCAL_E_RANGE:
    case RCAL_E_BOUNDS:
        return RCAL_PARAMS_REJECT_INVALID;
    case RCAL_OK:
    case RCAL_E_SINGULAR:
    case RCAL_E_CLAMPED:
    case RCAL_E_NOT_CONVERGED:
    case RCAL_E_ORIENTATION_LIMITED:
    case RCAL_E_JOINT_LIMIT:
    case RCAL_E_BUSY:
    default:
        return RCAL_PARAMS_REJECT_OTHER;
    }
}
