/* Internal helpers shared by the firmware sources; never installed, never included by
 * users. Everything here is static inline (so the only exported symbols stay rcal_*),
 * but the kinematics steps at the end that only the correction calls and the slot's
 * install under given limits that only the link calls. */
#ifndef RCAL_INTERNAL_H
#define RCAL_INTERNAL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "rcal/rcal_config.h"
#include "rcal/rcal_kinematics.h"
#include "rcal/rcal_model.h"
#include "rcal/rcal_slot.h"

#if RCAL_SINGLE_PRECISION
#define RCAL_SQRT sqrtf
#define RCAL_ATAN2 atan2f
#define RCAL_FABS fabsf
#else
#define RCAL_SQRT sqrt
#define RCAL_ATAN2 atan2
#define RCAL_FABS fabs
#endif

/* The fixed-size kernels of a correction (6 x 6, constant bounds) are written as
 * loops; this makes gcc/clang unroll them completely. Other compilers ignore it. */
#if defined(__GNUC__)
#define RCAL_UNROLL _Pragma("GCC unroll 8")
#else
#define RCAL_UNROLL
#endif

/* isfinite is a compiler builtin on gcc/clang with glibc and newlib: no library call. */
static inline int real_is_finite(const rcal_real_t x)
{
    return isfinite(x) ? 1 : 0;
}

/* Big-endian loads for wire formats (SHA-256 words, LCM fields); any alignment. */
static inline uint32_t load_be32(const uint8_t* const p)
{
    return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | (uint32_t)p[3];
}

static inline uint64_t load_be64(const uint8_t* const p)
{
    return ((uint64_t)load_be32(p) << 32) | (uint64_t)load_be32(&p[4]);
}

static inline rcal_real_t vec3_dot(const rcal_real_t a[3], const rcal_real_t b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void vec3_cross(const rcal_real_t a[3], const rcal_real_t b[3], rcal_real_t out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* sin and cos of one angle, in bounded, data-independent time for the real-time loop
 * (libm's sincos has slow paths and costs about 3x more). Cody-Waite reduction by
 * pi/2 split into three constants (the first two have few enough bits that k * P1 and
 * k * P2 are exact for |x| <= SINCOS_LIMIT), then the Taylor series of sin and cos on
 * [-pi/4, pi/4], truncated where the next term is below half an ulp. Arguments beyond
 * SINCOS_LIMIT (never a joint angle: callers reject them, see real_in_sincos_range),
 * Inf and NaN give NaN, so no libm sin/cos is linked (newlib's sinf + cosf alone are
 * about 5 KiB of Cortex-M4F flash). */
#if RCAL_SINGLE_PRECISION
#define SINCOS_LIMIT RCAL_REAL_C(4000.0)
#define PIO2_1 RCAL_REAL_C(1.5703125)
#define PIO2_2 RCAL_REAL_C(0.0004837512969970703)
#define PIO2_3 RCAL_REAL_C(7.549790126404332e-08)
#else
#define SINCOS_LIMIT RCAL_REAL_C(1.0e5)
#define PIO2_1 RCAL_REAL_C(1.5707963267341256)
#define PIO2_2 RCAL_REAL_C(6.077100506303966e-11)
#define PIO2_3 RCAL_REAL_C(2.0222662487959506e-21)
#endif
#define TWO_OVER_PI RCAL_REAL_C(0.6366197723675814)
#if RCAL_SINGLE_PRECISION
#define ROUND_MAGIC RCAL_REAL_C(12582912.0)
#else
#define ROUND_MAGIC RCAL_REAL_C(6755399441055744.0)
#endif

/* Whether x is a value real_sincos takes: finite and within +-SINCOS_LIMIT (1e5 in
 * double, 4000 in float builds, where a float's spacing is already 2.4e-4). */
static inline int real_in_sincos_range(const rcal_real_t x) { return (RCAL_FABS(x) <= SINCOS_LIMIT) ? 1 : 0; }

/* The Taylor series of sin and cos about 0, the one copy of their coefficients:
 * sin r = r + r z sin_series(z), cos r = 1 + z cos_series(z) for z = r^2, truncated
 * where the next term is below half an ulp at |r| = pi/4 (real_sincos's reduced range;
 * rcal_compute_fk_near uses them for its steps of at most 0.25 rad too). */
static inline rcal_real_t sin_series(const rcal_real_t z)
{
#if RCAL_SINGLE_PRECISION
    return RCAL_REAL_C(-1.0 / 6.0) +
           z * (RCAL_REAL_C(1.0 / 120.0) + z * (RCAL_REAL_C(-1.0 / 5040.0) + z * RCAL_REAL_C(1.0 / 362880.0)));
#else
    return RCAL_REAL_C(-1.0 / 6.0) +
           z * (RCAL_REAL_C(1.0 / 120.0) +
                z * (RCAL_REAL_C(-1.0 / 5040.0) +
                     z * (RCAL_REAL_C(1.0 / 362880.0) +
                          z * (RCAL_REAL_C(-1.0 / 39916800.0) +
                               z * (RCAL_REAL_C(1.0 / 6227020800.0) + z * RCAL_REAL_C(-1.0 / 1307674368000.0))))));
#endif
}

static inline rcal_real_t cos_series(const rcal_real_t z)
{
#if RCAL_SINGLE_PRECISION
    return RCAL_REAL_C(-0.5) +
           z * (RCAL_REAL_C(1.0 / 24.0) +
                z * (RCAL_REAL_C(-1.0 / 720.0) + z * (RCAL_REAL_C(1.0 / 40320.0) + z * RCAL_REAL_C(-1.0 / 3628800.0))));
#else
    return RCAL_REAL_C(-0.5) +
           z * (RCAL_REAL_C(1.0 / 24.0) +
                z * (RCAL_REAL_C(-1.0 / 720.0) +
                     z * (RCAL_REAL_C(1.0 / 40320.0) +
                          z * (RCAL_REAL_C(-1.0 / 3628800.0) +
                               z * (RCAL_REAL_C(1.0 / 479001600.0) +
                                    z * (RCAL_REAL_C(-1.0 / 87178291200.0) + z * RCAL_REAL_C(1.0 / 20922789888000.0)))))));
#endif
}

static inline void real_sincos(const rcal_real_t x, rcal_real_t* const s, rcal_real_t* const c)
{
    if (!(RCAL_FABS(x) <= SINCOS_LIMIT)) {
        *s = (rcal_real_t)NAN;
        *c = (rcal_real_t)NAN;
        return;
    }
    /* Nearest integer by the 1.5 * 2^(mantissa bits) trick, without a branch (a sign test
     * mispredicts on random angles) and exact in round-to-nearest, the mode of every
     * FPU we target (SSE2, VFP); x87 excess precision would break it. */
    const rcal_real_t kf = (x * TWO_OVER_PI + ROUND_MAGIC) - ROUND_MAGIC;
    const int32_t k = (int32_t)kf;
    const rcal_real_t r = ((x - kf * PIO2_1) - kf * PIO2_2) - kf * PIO2_3;
    const rcal_real_t z = r * r;
    const rcal_real_t sp = sin_series(z);
    const rcal_real_t cp = cos_series(z);
    const rcal_real_t sr = r + r * z * sp;
    const rcal_real_t cr = RCAL_REAL_C(1.0) + z * cp;
    /* Quadrant k mod 4 without branches (a random quadrant would mispredict): swap
     * sin and cos on odd k, negate sin for k = 2, 3 and cos for k = 1, 2. */
    const uint32_t q = (uint32_t)k & 3U;
    const rcal_real_t v[2] = {sr, cr};
    const rcal_real_t sign[2] = {RCAL_REAL_C(1.0), RCAL_REAL_C(-1.0)};
    *s = sign[q >> 1] * v[q & 1U];
    *c = sign[((q + 1U) >> 1) & 1U] * v[(q & 1U) ^ 1U];
}

/* out = a * b for rigid transforms (out aliases neither). Inline: it is the inner
 * step of forward kinematics. 36 mul + 27 add; unrolled, so b is loaded once. */
static inline void transform_mul(const rcal_transform_t* const restrict a, const rcal_transform_t* const restrict b,
                                 rcal_transform_t* const restrict out)
{
    RCAL_UNROLL
    for (int r = 0; r < 3; ++r) {
        const rcal_real_t a0 = a->R[3 * r + 0];
        const rcal_real_t a1 = a->R[3 * r + 1];
        const rcal_real_t a2 = a->R[3 * r + 2];
        out->R[3 * r + 0] = a0 * b->R[0] + a1 * b->R[3] + a2 * b->R[6];
        out->R[3 * r + 1] = a0 * b->R[1] + a1 * b->R[4] + a2 * b->R[7];
        out->R[3 * r + 2] = a0 * b->R[2] + a1 * b->R[5] + a2 * b->R[8];
        out->p[r] = a0 * b->p[0] + a1 * b->p[1] + a2 * b->p[2] + a->p[r];
    }
}

/* Whether every link i = 0..joint_count of calibrated is within max_translation [m]
 * and max_rotation [rad] of the same link of nominal: D = nominal.link[i]^-1 *
 * calibrated.link[i] has |D.p| = |R_n^T (p_c - p_n)| = |p_c - p_n|, and the angle of
 * D.R = R_n^T R_c has cos = (trace(R_n^T R_c) - 1) / 2 = (sum of R_n .* R_c - 1) / 2:
 * no product needed. About 30 flops per link and one cos. */
static inline int chain_within(const rcal_model_t* const nominal, const rcal_model_t* const calibrated,
                               const rcal_real_t max_translation, const rcal_real_t max_rotation)
{
    const rcal_real_t max_t2 = max_translation * max_translation;
    rcal_real_t sin_max; /* unused */
    rcal_real_t min_cos;
    real_sincos(max_rotation, &sin_max, &min_cos); /* NaN beyond the range: no link passes */
    (void)sin_max;
    for (uint32_t i = 0U; i <= nominal->joint_count; ++i) {
        const rcal_transform_t* const n = &nominal->link[i];
        const rcal_transform_t* const c = &calibrated->link[i];
        const rcal_real_t d[3] = {c->p[0] - n->p[0], c->p[1] - n->p[1], c->p[2] - n->p[2]};
        rcal_real_t trace = RCAL_REAL_C(0.0);
        for (int k = 0; k < 9; ++k) {
            trace += n->R[k] * c->R[k];
        }
        if (!(vec3_dot(d, d) <= max_t2) || !(RCAL_REAL_C(0.5) * (trace - RCAL_REAL_C(1.0)) >= min_cos)) {
            return 0;
        }
    }
    return 1;
}

/* The kinematics steps only the correction (rcal_correction.c) uses, defined in
 * rcal_kinematics.c: not part of the installed API (they keep the rcal_ prefix because
 * they link across two of the library's objects). */

/* Largest |q[i] - last q[i]| [rad] for which rcal_compute_fk_near advances a joint's
 * sine and cosine instead of evaluating them afresh. */
#define RCAL_FK_NEAR_STEP RCAL_REAL_C(0.25)

/* Forward kinematics (as rcal_compute_fk) at a q near the one of the last forward
 * kinematics into data (of any chain with this joint count), e.g. the next iterate of
 * a Newton method: for every joint with |q[i] - data->q[i]| <= RCAL_FK_NEAR_STEP the
 * sine and cosine are advanced by the angle-addition formulas with a short series for
 * the difference, no argument reduction; other joints, and a data without a valid
 * forward kinematics, are evaluated afresh. The result agrees with rcal_compute_fk to
 * a few ulp (not bit for bit: it depends on the previous q) and is deterministic for
 * a given sequence of calls.
 * Writes what rcal_compute_fk writes. Returns RCAL_OK, or RCAL_E_NONFINITE if any q[i]
 * is NaN/Inf or beyond +-1e5 (double) / +-4000 (float) (data unchanged). Cost:
 * rcal_compute_fk minus about 40 instructions per near joint; no allocation. */
rcal_status_t rcal_compute_fk_near(const rcal_model_t* model, rcal_data_t* data, const rcal_real_t* q);

/* The tool pose alone at a q near the last forward kinematics into data: as
 * rcal_compute_fk_near (the same world_T_tool, q, sin_q and cos_q, bit for bit), but
 * the joint frames are not stored: world_T_joint keeps older values and frames_valid
 * is cleared, so no Jacobian can follow before a full forward kinematics. For a pose
 * that is only tested (a residual after a last Newton step).
 * Writes world_T_tool, q, sin_q, cos_q, sets fk_valid, clears frames_valid and
 * jacobian_valid. Returns RCAL_OK, or RCAL_E_NONFINITE if any q[i] is NaN/Inf or
 * beyond +-1e5 (double) / +-4000 (float builds) (data unchanged). Cost:
 * rcal_compute_fk_near less the 12 stores of each joint frame; no allocation. */
rcal_status_t rcal_compute_tool_near(const rcal_model_t* model, rcal_data_t* data, const rcal_real_t* q);

/* Forward kinematics of two chains with the same joints at one configuration q, the
 * sines and cosines computed once: model into data (exactly as rcal_compute_fk), and
 * the tool pose of other into *other_world_T_tool. With other the nominal chain and
 * model the calibrated one, this is what the nominal model promises and what the real
 * robot reaches at q (Eq. 3-4: their difference is the pose error there).
 * Writes what rcal_compute_fk writes, and *other_world_T_tool; nothing else.
 * Requires other->joint_count == model->joint_count and data bound to model
 * (asserted); the joint types should agree (each chain applies its own).
 * Returns RCAL_OK, or RCAL_E_NONFINITE if any q[i] is NaN/Inf or
 * beyond +-1e5 (double) / +-4000 (float builds) (nothing written).
 * Cost: two forward kinematics without a second set of sin/cos (about 900 flops for
 * 6 joints and 6 sin/cos pairs); no allocation. */
rcal_status_t rcal_compute_fk_pair(const rcal_model_t* model, rcal_data_t* data, const rcal_model_t* other,
                                   const rcal_real_t* q, rcal_transform_t* other_world_T_tool);

/* Computes the geometric Jacobian (as rcal_compute_jacobian) from the frames the last
 * rcal_compute_fk or rcal_compute_jacobian left in data, without recomputing them: the
 * cheap second half when the caller first needed the pose alone (e.g. to test a
 * residual before deciding on a Newton step).
 * Writes columns 0..joint_count-1 of data->world_J_tool and sets jacobian_valid.
 * Requires data->frames_valid from a call with this same model (frames_valid and the
 * joint count are asserted). Cannot fail by contract. Cost: 12 flops per revolute
 * joint; no allocation. */
void rcal_compute_jacobian_from_fk(const rcal_model_t* model, rcal_data_t* data);

/* rcal_slot_install under the given limits instead of the slot's own, defined in
 * rcal_slot.c: the link (rcal_link.c) installs a message's record under the tighter of
 * the message's link bounds and the slot's, so the record is validated once. Requires
 * limits to pass rcal_calibration_limits_validate. */
rcal_status_t rcal_slot_install_within(rcal_slot_t* slot, const rcal_calibration_t* cal,
                                       const rcal_calibration_limits_t* limits);

#endif /* RCAL_INTERNAL_H */
