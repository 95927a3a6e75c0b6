/* Forward kinematics, geometric Jacobian and pose differences of a compiled chain.
 * The hot path is written for the real-time loop: straight-line 3x3 arithmetic, one
 * sin/cos pair per revolute joint, no branches on data except the joint type. */
#include "rcal/rcal_kinematics.h"

#include <string.h>

#include "rcal_internal.h"

#define PI_REAL RCAL_REAL_C(3.14159265358979323846)

void rcal_data_init(rcal_data_t* const data, const rcal_model_t* const model)
{
    RCAL_ASSERT((data != NULL) && (model != NULL));
    RCAL_ASSERT((model->joint_count >= 1U) && (model->joint_count <= (uint32_t)RCAL_MAX_JOINTS));
    (void)memset(data, 0, sizeof(*data));
    data->joint_count = model->joint_count;
    data->fk_valid = false;
    data->frames_valid = false;
    data->jacobian_valid = false;
}

/* t = t * M(q): Rz(q) mixes the first two columns (given sin and cos of q), Tz(q)
 * moves the origin along z. */
static inline void apply_joint(rcal_transform_t* const t, const uint8_t type, const rcal_real_t q,
                               const rcal_real_t s, const rcal_real_t c)
{
    if (type == (uint8_t)RCAL_JOINT_REVOLUTE) {
        for (int r = 0; r < 3; ++r) {
            const rcal_real_t x = t->R[3 * r + 0];
            const rcal_real_t y = t->R[3 * r + 1];
            t->R[3 * r + 0] = c * x + s * y;
            t->R[3 * r + 1] = c * y - s * x;
        }
    } else {
        t->p[0] += q * t->R[2];
        t->p[1] += q * t->R[5];
        t->p[2] += q * t->R[8];
    }
}

/* Sines and cosines of q[0..n), n >= 1. All of them first: they are independent of
 * the chain product, so the CPU overlaps them instead of waiting on each link in turn;
 * and two chains at the same q (a correction's nominal target and its first
 * calibrated pose) can share them. */
static void joint_sincos(const rcal_real_t* const q, const uint32_t n, rcal_real_t* const s,
                                rcal_real_t* const c)
{
    real_sincos(q[0], &s[0], &c[0]); /* n >= 1: written out so no compiler sees s[0] unset */
    for (uint32_t i = 1U; i < n; ++i) {
        real_sincos(q[i], &s[i], &c[i]);
    }
}

/* out = a * b * Rz(q) given s, c of q: the product of a link and a revolute joint's
 * motion in one pass, so the two turned columns go to memory once (36 + 12 mul,
 * 27 + 6 add). out aliases neither. Unrolled, so that b is loaded once, not once a
 * row (a rolled loop reloads it: the compiler keeps nothing across its iterations). */
static inline void transform_mul_rz(const rcal_transform_t* const restrict a, const rcal_transform_t* const restrict b,
                                    const rcal_real_t s, const rcal_real_t c, rcal_transform_t* const restrict out)
{
    RCAL_UNROLL
    for (int r = 0; r < 3; ++r) {
        const rcal_real_t a0 = a->R[3 * r + 0];
        const rcal_real_t a1 = a->R[3 * r + 1];
        const rcal_real_t a2 = a->R[3 * r + 2];
        const rcal_real_t x = a0 * b->R[0] + a1 * b->R[3] + a2 * b->R[6];
        const rcal_real_t y = a0 * b->R[1] + a1 * b->R[4] + a2 * b->R[7];
        out->R[3 * r + 0] = c * x + s * y;
        out->R[3 * r + 1] = c * y - s * x;
        out->R[3 * r + 2] = a0 * b->R[2] + a1 * b->R[5] + a2 * b->R[8];
        out->p[r] = a0 * b->p[0] + a1 * b->p[1] + a2 * b->p[2] + a->p[r];
    }
}

/* out = link * M(q), the first frame of a chain: apply_joint without first copying
 * the link. out aliases nothing. */
static inline void link_times_joint(const rcal_transform_t* const restrict link, const uint8_t type,
                                    const rcal_real_t q, const rcal_real_t s, const rcal_real_t c,
                                    rcal_transform_t* const restrict out)
{
    const rcal_real_t* const L = link->R;
    const int revolute = (type == (uint8_t)RCAL_JOINT_REVOLUTE) ? 1 : 0;
    RCAL_UNROLL
    for (int r = 0; r < 3; ++r) {
        const rcal_real_t x = L[3 * r + 0];
        const rcal_real_t y = L[3 * r + 1];
        const rcal_real_t z = L[3 * r + 2];
        out->R[3 * r + 0] = revolute ? (c * x + s * y) : x;
        out->R[3 * r + 1] = revolute ? (c * y - s * x) : y;
        out->R[3 * r + 2] = z;
        out->p[r] = revolute ? link->p[r] : (link->p[r] + q * z);
    }
}

/* The frames of model's chain from the sines and cosines of q: joint frames into
 * frames[0..n) unless frames is NULL, the tool into *tool. The running frame f is a
 * local, so that it stays in registers from one link to the next: each link is
 * loaded once and each frame stored once. */
static void chain_from_sincos(const rcal_model_t* const model, const rcal_real_t* const q, const rcal_real_t* const s,
                              const rcal_real_t* const c, rcal_transform_t* const restrict frames,
                              rcal_transform_t* const restrict tool)
{
    const uint32_t n = model->joint_count;
    rcal_transform_t f;
    link_times_joint(&model->link[0], model->joint_type[0], q[0], s[0], c[0], &f);
    if (frames != NULL) {
        frames[0] = f;
    }
    for (uint32_t i = 1U; i < n; ++i) {
        rcal_transform_t next;
        if (model->joint_type[i] == (uint8_t)RCAL_JOINT_REVOLUTE) {
            transform_mul_rz(&f, &model->link[i], s[i], c[i], &next);
        } else {
            transform_mul(&f, &model->link[i], &next);
            apply_joint(&next, model->joint_type[i], q[i], s[i], c[i]);
        }
        if (frames != NULL) {
            frames[i] = next;
        }
        f = next;
    }
    transform_mul(&f, &model->link[n], tool);
}

/* Forward kinematics (rcal_compute_fk without its input check) from the sines and
 * cosines of q. */
static void fk_from_sincos(const rcal_model_t* const model, rcal_data_t* const data, const rcal_real_t* const q,
                           const rcal_real_t* const s, const rcal_real_t* const c)
{
    chain_from_sincos(model, q, s, c, data->world_T_joint, &data->world_T_tool);
    data->fk_valid = true;
    data->frames_valid = true;
    data->jacobian_valid = false;
}

/* Remembers q for rcal_compute_fk_near (its sines and cosines are already in data). */
static void keep_joints(rcal_data_t* const data, const rcal_real_t* const q, const uint32_t n)
{
    for (uint32_t i = 0U; i < n; ++i) {
        data->q[i] = q[i];
    }
}

static int joints_finite(const rcal_real_t* const q, const uint32_t n)
{
    int ok = 1;
    for (uint32_t i = 0U; i < n; ++i) {
        ok &= real_in_sincos_range(q[i]); /* also false for NaN / Inf */
    }
    return ok;
}

static void fk_unchecked(const rcal_model_t* const model, rcal_data_t* const data, const rcal_real_t* const q)
{
    joint_sincos(q, model->joint_count, data->sin_q, data->cos_q);
    keep_joints(data, q, model->joint_count);
    fk_from_sincos(model, data, q, data->sin_q, data->cos_q);
}

/* sin and cos of a small angle |d| <= RCAL_FK_NEAR_STEP by their short Taylor series
 * (rcal_internal.h), which needs no argument reduction. */
static inline void small_sincos(const rcal_real_t d, rcal_real_t* const s, rcal_real_t* const c)
{
    const rcal_real_t z = d * d;
    *s = d + d * z * small_sin_series(z);
    *c = RCAL_REAL_C(1.0) + z * small_cos_series(z);
}

rcal_status_t rcal_compute_fk(const rcal_model_t* const model, rcal_data_t* const data, const rcal_real_t* const q)
{
    RCAL_ASSERT((model != NULL) && (data != NULL) && (q != NULL));
    RCAL_ASSERT(data->joint_count == model->joint_count);
    if (!joints_finite(q, model->joint_count)) {
        return RCAL_E_NONFINITE;
    }
    fk_unchecked(model, data, q);
    return RCAL_OK;
}

/* Columns 0..n-1 of the geometric Jacobian from the frames of the last FK. */
static void jacobian_from_frames(const rcal_model_t* const model, rcal_data_t* const data)
{
    const rcal_real_t* const tip = data->world_T_tool.p;
    rcal_real_t* const J = data->world_J_tool;
    for (uint32_t i = 0U; i < model->joint_count; ++i) {
        const rcal_transform_t* const f = &data->world_T_joint[i];
        const rcal_real_t z[3] = {f->R[2], f->R[5], f->R[8]};
        if (model->joint_type[i] == (uint8_t)RCAL_JOINT_REVOLUTE) {
            const rcal_real_t arm[3] = {tip[0] - f->p[0], tip[1] - f->p[1], tip[2] - f->p[2]};
            rcal_real_t v[3];
            vec3_cross(z, arm, v);
            J[0 * RCAL_JACOBIAN_STRIDE + i] = v[0];
            J[1 * RCAL_JACOBIAN_STRIDE + i] = v[1];
            J[2 * RCAL_JACOBIAN_STRIDE + i] = v[2];
            J[3 * RCAL_JACOBIAN_STRIDE + i] = z[0];
            J[4 * RCAL_JACOBIAN_STRIDE + i] = z[1];
            J[5 * RCAL_JACOBIAN_STRIDE + i] = z[2];
        } else {
            J[0 * RCAL_JACOBIAN_STRIDE + i] = z[0];
            J[1 * RCAL_JACOBIAN_STRIDE + i] = z[1];
            J[2 * RCAL_JACOBIAN_STRIDE + i] = z[2];
            J[3 * RCAL_JACOBIAN_STRIDE + i] = RCAL_REAL_C(0.0);
            J[4 * RCAL_JACOBIAN_STRIDE + i] = RCAL_REAL_C(0.0);
            J[5 * RCAL_JACOBIAN_STRIDE + i] = RCAL_REAL_C(0.0);
        }
    }
    data->jacobian_valid = true;
}

/* The sines and cosines of q into data (and q itself), advanced from the last ones
 * where q is near them (see rcal_compute_fk_near), afresh elsewhere. */
static void near_sincos(rcal_data_t* const data, const rcal_real_t* const q, const uint32_t n)
{
    if (!data->fk_valid) {
        joint_sincos(q, n, data->sin_q, data->cos_q);
        keep_joints(data, q, n);
        return;
    }
    for (uint32_t i = 0U; i < n; ++i) {
        const rcal_real_t d = q[i] - data->q[i];
        if (RCAL_FABS(d) <= RCAL_FK_NEAR_STEP) {
            /* sin(q0 + d) = sin q0 cos d + cos q0 sin d, and so on. */
            rcal_real_t sd;
            rcal_real_t cd;
            small_sincos(d, &sd, &cd);
            const rcal_real_t s0 = data->sin_q[i];
            const rcal_real_t c0 = data->cos_q[i];
            data->sin_q[i] = s0 * cd + c0 * sd;
            data->cos_q[i] = c0 * cd - s0 * sd;
        } else {
            real_sincos(q[i], &data->sin_q[i], &data->cos_q[i]);
        }
        data->q[i] = q[i];
    }
}

/* rcal_compute_fk_near (frames true) and rcal_compute_tool_near (frames false). */
static rcal_status_t fk_near(const rcal_model_t* const model, rcal_data_t* const data, const rcal_real_t* const q,
                             const bool frames)
{
    RCAL_ASSERT((model != NULL) && (data != NULL) && (q != NULL));
    RCAL_ASSERT(data->joint_count == model->joint_count);
    if (!joints_finite(q, model->joint_count)) {
        return RCAL_E_NONFINITE;
    }
    near_sincos(data, q, model->joint_count);
    chain_from_sincos(model, q, data->sin_q, data->cos_q, frames ? data->world_T_joint : NULL, &data->world_T_tool);
    data->fk_valid = true;
    data->frames_valid = frames;
    data->jacobian_valid = false;
    return RCAL_OK;
}

rcal_status_t rcal_compute_fk_near(const rcal_model_t* const model, rcal_data_t* const data,
                                   const rcal_real_t* const q)
{
    return fk_near(model, data, q, true);
}

rcal_status_t rcal_compute_tool_near(const rcal_model_t* const model, rcal_data_t* const data,
                                     const rcal_real_t* const q)
{
    return fk_near(model, data, q, false);
}

rcal_status_t rcal_compute_fk_pair(const rcal_model_t* const model, rcal_data_t* const data,
                                   const rcal_model_t* const other, const rcal_real_t* const q,
                                   rcal_transform_t* const other_world_T_tool)
{
    RCAL_ASSERT((model != NULL) && (data != NULL) && (other != NULL) && (q != NULL) &&
                (other_world_T_tool != NULL));
    RCAL_ASSERT((data->joint_count == model->joint_count) && (other->joint_count == model->joint_count));
    if (!joints_finite(q, model->joint_count)) {
        return RCAL_E_NONFINITE;
    }
    joint_sincos(q, model->joint_count, data->sin_q, data->cos_q);
    keep_joints(data, q, model->joint_count);
    /* other's tool alone: its joint frames are not wanted. */
    chain_from_sincos(other, q, data->sin_q, data->cos_q, NULL, other_world_T_tool);
    fk_from_sincos(model, data, q, data->sin_q, data->cos_q);
    return RCAL_OK;
}

rcal_status_t rcal_compute_jacobian(const rcal_model_t* const model, rcal_data_t* const data,
                                    const rcal_real_t* const q)
{
    RCAL_ASSERT((model != NULL) && (data != NULL) && (q != NULL));
    RCAL_ASSERT(data->joint_count == model->joint_count);
    if (!joints_finite(q, model->joint_count)) {
        return RCAL_E_NONFINITE;
    }
    fk_unchecked(model, data, q);
    jacobian_from_frames(model, data);
    return RCAL_OK;
}

void rcal_compute_jacobian_from_fk(const rcal_model_t* const model, rcal_data_t* const data)
{
    RCAL_ASSERT((model != NULL) && (data != NULL));
    RCAL_ASSERT((data->joint_count == model->joint_count) && data->frames_valid);
    jacobian_from_frames(model, data);
}

const rcal_transform_t* rcal_get_tool_pose(const rcal_data_t* const data)
{
    RCAL_ASSERT((data != NULL) && data->fk_valid);
    return &data->world_T_tool;
}

/* Below this |sin(angle)| the rotation vector is taken from its series or, near pi,
 * from the symmetric part of the rotation; both keep full precision there. */
#if RCAL_SINGLE_PRECISION
#define SMALL_SIN RCAL_REAL_C(1e-3)
#else
#define SMALL_SIN RCAL_REAL_C(1e-6)
#endif

void rcal_pose_diff(const rcal_transform_t* const target, const rcal_transform_t* const current,
                    rcal_real_t e[6])
{
    RCAL_ASSERT((target != NULL) && (current != NULL) && (e != NULL));
    const rcal_real_t* const A = target->R;
    const rcal_real_t* const B = current->R;
    /* E = A * B^T maps the current orientation onto the target one (world frame). */
    rcal_real_t E[9];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            E[3 * r + c] = A[3 * r] * B[3 * c] + A[3 * r + 1] * B[3 * c + 1] + A[3 * r + 2] * B[3 * c + 2];
        }
    }
    const rcal_real_t v[3] = {RCAL_REAL_C(0.5) * (E[7] - E[5]), RCAL_REAL_C(0.5) * (E[2] - E[6]),
                              RCAL_REAL_C(0.5) * (E[3] - E[1])};
    const rcal_real_t cos_a = RCAL_REAL_C(0.5) * (E[0] + E[4] + E[8] - RCAL_REAL_C(1.0));
    const rcal_real_t sin_a = RCAL_SQRT(vec3_dot(v, v));
    const rcal_real_t angle = RCAL_ATAN2(sin_a, cos_a);
    e[0] = target->p[0] - current->p[0];
    e[1] = target->p[1] - current->p[1];
    e[2] = target->p[2] - current->p[2];
    if ((cos_a < RCAL_REAL_C(0.0)) && (sin_a < RCAL_REAL_C(0.01))) {
        /* Near a half turn v carries no precision; E + E^T = 2 cos I + 2 (1 - cos) u u^T. */
        const rcal_real_t k = RCAL_REAL_C(1.0) / (RCAL_REAL_C(1.0) - cos_a);
        const rcal_real_t d[3] = {(E[0] - cos_a) * k, (E[4] - cos_a) * k, (E[8] - cos_a) * k};
        int m = 0;
        if (d[1] > d[m]) {
            m = 1;
        }
        if (d[2] > d[m]) {
            m = 2;
        }
        rcal_real_t u[3];
        for (int r = 0; r < 3; ++r) {
            u[r] = RCAL_REAL_C(0.5) * (E[3 * r + m] + E[3 * m + r]) * k;
        }
        u[m] = d[m];
        const rcal_real_t norm = RCAL_SQRT(vec3_dot(u, u));
        const rcal_real_t sign = (vec3_dot(u, v) < RCAL_REAL_C(0.0)) ? RCAL_REAL_C(-1.0) : RCAL_REAL_C(1.0);
        const rcal_real_t scale = sign * angle / norm;
        e[3] = scale * u[0];
        e[4] = scale * u[1];
        e[5] = scale * u[2];
        return;
    }
    /* angle / sin(angle), with its series 1 + a^2/6 where the division would lose bits. */
    const rcal_real_t scale =
        (sin_a > SMALL_SIN) ? (angle / sin_a) : (RCAL_REAL_C(1.0) + angle * angle / RCAL_REAL_C(6.0));
    e[3] = scale * v[0];
    e[4] = scale * v[1];
    e[5] = scale * v[2];
}

void rcal_axis_diff(const rcal_transform_t* const target, const rcal_transform_t* const current,
                    rcal_real_t e[6])
{
    RCAL_ASSERT((target != NULL) && (current != NULL) && (e != NULL));
    const rcal_real_t zc[3] = {current->R[2], current->R[5], current->R[8]};
    const rcal_real_t zt[3] = {target->R[2], target->R[5], target->R[8]};
    rcal_real_t w[3];
    vec3_cross(zc, zt, w);
    const rcal_real_t sin_a = RCAL_SQRT(vec3_dot(w, w));
    const rcal_real_t cos_a = vec3_dot(zc, zt);
    const rcal_real_t angle = RCAL_ATAN2(sin_a, cos_a);
    e[0] = target->p[0] - current->p[0];
    e[1] = target->p[1] - current->p[1];
    e[2] = target->p[2] - current->p[2];
    if ((sin_a <= SMALL_SIN) && (cos_a < RCAL_REAL_C(0.0))) {
        /* Opposite axes: any perpendicular turn works; take current's x axis. */
        e[3] = PI_REAL * current->R[0];
        e[4] = PI_REAL * current->R[3];
        e[5] = PI_REAL * current->R[6];
        return;
    }
    const rcal_real_t scale =
        (sin_a > SMALL_SIN) ? (angle / sin_a) : (RCAL_REAL_C(1.0) + angle * angle / RCAL_REAL_C(6.0));
    e[3] = scale * w[0];
    e[4] = scale * w[1];
    e[5] = scale * w[2];
}
