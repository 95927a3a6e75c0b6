/* Joint correction: a fixed number of task-priority damped least-squares steps on
 * F_cal(q) = F_nom(q_d), position first and the tool's rotation in what is left of the
 * joint space, with damping that is a smooth function of each task's conditioning and a
 * smooth saturation of every joint's correction into its bound and the joint limits.
 * Each step is a continuous function of the iterate, so q_c is a continuous function
 * of q_d (see rcal_correct_joints). Loops run over the actual sizes (G, n). */
#include "rcal/rcal_correction.h"

#include <string.h>

#include "rcal_internal.h"

/* Damping defaults [m/rad] and the saturation margin (see rcal_correction_config_t). */
#define DEFAULT_DAMPING_THRESHOLD RCAL_REAL_C(0.06)
#define DEFAULT_MAX_DAMPING RCAL_REAL_C(0.06)
#define DEFAULT_ROTATION_DAMPING_THRESHOLD RCAL_REAL_C(0.1)
#define DEFAULT_ROTATION_MAX_DAMPING RCAL_REAL_C(0.06)
#define DEFAULT_SATURATION_MARGIN RCAL_REAL_C(0.2)
#define DEFAULT_MAX_STEP RCAL_REAL_C(0.05)
#define DEFAULT_TRUST_RADIUS RCAL_REAL_C(0.02)
/* The trust radius acts where the position block's conditioning is within this many
 * times damping_threshold (trust_region): 2.5 or less lets the UR5 elbow sweep jump
 * 0.9-2.9 deg per row, 3 passes, 4 keeps its 0.0095 deg (bench_continuity). */
#define TRUST_BAND RCAL_REAL_C(4.0)
#define DEFAULT_TASK_DAMPING_THRESHOLD RCAL_REAL_C(0.02)
#define DEFAULT_TASK_MAX_DAMPING RCAL_REAL_C(0.03)
/* Tracking mode: the rate limit [rad/s] and the loop period [s] (1 kHz). */
#define DEFAULT_MAX_CORRECTION_RATE RCAL_REAL_C(0.5)
#define DEFAULT_PERIOD RCAL_REAL_C(0.001)

#if RCAL_SINGLE_PRECISION
#define DEFAULT_TOLERANCE RCAL_REAL_C(5e-6)
#define DEFAULT_STEP_TOLERANCE RCAL_REAL_C(1e-5)
#define UNDER_ACTUATED_DAMPING RCAL_REAL_C(1.0)
#else
#define UNDER_ACTUATED_DAMPING RCAL_REAL_C(0.01)
#define DEFAULT_TOLERANCE RCAL_REAL_C(1e-10)
#define DEFAULT_STEP_TOLERANCE RCAL_REAL_C(1e-9)
#endif

/* The never-worse safeguard blends the last iterate towards q_d when its weighted
 * residual is above BLEND_START times q_d's (squared norms), fully back at 1. */
#define BLEND_START RCAL_REAL_C(0.81)

void rcal_correction_config_init(rcal_correction_config_t* const config)
{
    RCAL_ASSERT(config != NULL);
    config->max_iterations = 5U;
    config->position_tolerance = DEFAULT_TOLERANCE;
    config->rotation_tolerance = DEFAULT_TOLERANCE;
    config->step_tolerance = DEFAULT_STEP_TOLERANCE;
    config->rotation_weight = RCAL_REAL_C(1.0);
    config->damping_threshold = DEFAULT_DAMPING_THRESHOLD;
    config->max_damping = DEFAULT_MAX_DAMPING;
    config->rotation_damping_threshold = DEFAULT_ROTATION_DAMPING_THRESHOLD;
    config->rotation_max_damping = DEFAULT_ROTATION_MAX_DAMPING;
    config->saturation_margin = DEFAULT_SATURATION_MARGIN;
    config->max_step = DEFAULT_MAX_STEP;
    config->trust_radius = DEFAULT_TRUST_RADIUS;
    config->task_damping_threshold = DEFAULT_TASK_DAMPING_THRESHOLD;
    config->task_max_damping = DEFAULT_TASK_MAX_DAMPING;
    config->max_correction_rate = DEFAULT_MAX_CORRECTION_RATE;
    config->period = DEFAULT_PERIOD;
}

static int nonnegative_finite(const rcal_real_t x)
{
    return real_is_finite(x) && (x >= RCAL_REAL_C(0.0));
}

rcal_status_t rcal_correction_config_validate(const rcal_correction_config_t* const config)
{
    RCAL_ASSERT(config != NULL);
    if ((config->max_iterations < 1U) || (config->max_iterations > (uint32_t)RCAL_CORRECTION_MAX_ITERATIONS) ||
        !nonnegative_finite(config->position_tolerance) || !nonnegative_finite(config->rotation_tolerance) ||
        !nonnegative_finite(config->step_tolerance) || !real_is_finite(config->rotation_weight) ||
        !(config->rotation_weight > RCAL_REAL_C(0.0)) || !nonnegative_finite(config->damping_threshold) ||
        !nonnegative_finite(config->max_damping) || !nonnegative_finite(config->rotation_damping_threshold) ||
        !nonnegative_finite(config->rotation_max_damping) || !nonnegative_finite(config->task_damping_threshold) ||
        !nonnegative_finite(config->task_max_damping) || !nonnegative_finite(config->saturation_margin) ||
        !(config->saturation_margin <= RCAL_REAL_C(0.5)) || !real_is_finite(config->max_step) ||
        !(config->max_step > RCAL_REAL_C(0.0)) || !nonnegative_finite(config->trust_radius) ||
        !real_is_finite(config->max_correction_rate) ||
        !(config->max_correction_rate > RCAL_REAL_C(0.0)) || !real_is_finite(config->period) ||
        !(config->period > RCAL_REAL_C(0.0)) || !(config->max_correction_rate * config->period > RCAL_REAL_C(0.0)) ||
        !real_is_finite(config->max_correction_rate * config->period)) {
        return RCAL_E_ARG;
    }
    return RCAL_OK;
}

void rcal_correction_data_init(rcal_correction_data_t* const data, const rcal_model_t* const robot)
{
    RCAL_ASSERT((data != NULL) && (robot != NULL));
    (void)memset(data, 0, sizeof(*data));
    rcal_data_init(&data->kinematics, robot);
    data->joint_count = robot->joint_count;
    rcal_transform_identity(&data->world_T_target);
}

/* How many rotation rows follow the three position rows: the secondary task. G = 6
 * and G = 3 on n >= 6 (the tool's rotation taken as nominal): the whole rotation, 3;
 * G = 5: the tool axis, 2; G = 3 on fewer joints: none (the tool point alone). */
static uint32_t rotation_rows(const uint32_t g, const uint32_t n)
{
    if (g == 5U) {
        return 2U;
    }
    return ((g == 6U) || (n >= 6U)) ? 3U : 0U;
}

/* The residual of the current pose in task coordinates: et[0..3) the tool point,
 * et[3..3+r) the weighted rotation rows, and the squared position error and the squared
 * sine of the rotation angle. The rotation part is sin(angle) * axis rather than the
 * exact rotation vector of rcal_pose_diff: it vanishes exactly where the rotations
 * agree and has the same first derivative there, without atan2 and sqrt in the loop.
 * r = 3: v = vee of the skew part of R_t R_c^T = 1/2 sum_k c_k x t_k (columns of the
 * current and target rotations). r = 2: v = z_c x z_t, whose components about the
 * current x and y axes are -y_c . z_t and x_c . z_t. */
typedef struct {
    rcal_real_t et[6]; /* 0 from 3 + r on */
    rcal_real_t position2;
    rcal_real_t rotation2;
} residual_t;

static void residual(const rcal_transform_t* const target, const rcal_transform_t* const current,
                     const uint32_t r, const rcal_real_t weight, residual_t* const res)
{
    const rcal_real_t* const T = target->R;
    const rcal_real_t* const C = current->R;
    const rcal_real_t e[3] = {target->p[0] - current->p[0], target->p[1] - current->p[1],
                              target->p[2] - current->p[2]};
    res->et[0] = e[0];
    res->et[1] = e[1];
    res->et[2] = e[2];
    res->et[3] = RCAL_REAL_C(0.0);
    res->et[4] = RCAL_REAL_C(0.0);
    res->et[5] = RCAL_REAL_C(0.0);
    res->position2 = vec3_dot(e, e);
    res->rotation2 = RCAL_REAL_C(0.0);
    if (r == 3U) {
        rcal_real_t v[3] = {RCAL_REAL_C(0.0), RCAL_REAL_C(0.0), RCAL_REAL_C(0.0)};
        for (int k = 0; k < 3; ++k) {
            const rcal_real_t c[3] = {C[k], C[3 + k], C[6 + k]};
            const rcal_real_t t[3] = {T[k], T[3 + k], T[6 + k]};
            rcal_real_t w[3];
            vec3_cross(c, t, w);
            v[0] += w[0];
            v[1] += w[1];
            v[2] += w[2];
        }
        const rcal_real_t h = RCAL_REAL_C(0.5) * weight;
        res->et[3] = h * v[0];
        res->et[4] = h * v[1];
        res->et[5] = h * v[2];
        res->rotation2 = RCAL_REAL_C(0.25) * vec3_dot(v, v);
    } else if (r == 2U) {
        const rcal_real_t zt[3] = {T[2], T[5], T[8]};
        const rcal_real_t xc[3] = {C[0], C[3], C[6]};
        const rcal_real_t yc[3] = {C[1], C[4], C[7]};
        const rcal_real_t ex = -vec3_dot(yc, zt);
        const rcal_real_t ey = vec3_dot(xc, zt);
        res->et[3] = weight * ex;
        res->et[4] = weight * ey;
        res->rotation2 = ex * ex + ey * ey;
    } else {
        /* the tool point alone */
    }
}

/* The rotation angle left between target and current [rad]: the whole rotation
 * (r = 3) or the tool axes (r = 2); 0 without rotation rows. */
static rcal_real_t rotation_angle(const rcal_transform_t* const target, const rcal_transform_t* const current,
                                  const uint32_t r, const rcal_real_t sin2)
{
    const rcal_real_t* const T = target->R;
    const rcal_real_t* const C = current->R;
    if (r == 3U) {
        rcal_real_t trace = RCAL_REAL_C(0.0);
        for (int k = 0; k < 9; ++k) {
            trace += T[k] * C[k];
        }
        return RCAL_ATAN2(RCAL_SQRT(sin2), RCAL_REAL_C(0.5) * (trace - RCAL_REAL_C(1.0)));
    }
    if (r == 2U) {
        return RCAL_ATAN2(RCAL_SQRT(sin2), T[2] * C[2] + T[5] * C[5] + T[8] * C[8]);
    }
    return RCAL_REAL_C(0.0);
}

/* |et|^2, the weighted residual norm the safeguard compares [m^2]. */
static rcal_real_t norm2(const residual_t* const res)
{
    rcal_real_t s = RCAL_REAL_C(0.0);
    for (uint32_t i = 0U; i < 6U; ++i) {
        s += res->et[i] * res->et[i];
    }
    return s;
}

/* --- 3 x 3 LDL^T, the two blocks of a step ---------------------------------------
 * A block of k <= 3 rows is held as a 3 x 3 symmetric matrix, lower triangle used,
 * padded with identity rows (zero right-hand sides, so their unknowns stay 0): every
 * kernel has constant bounds and unrolls. The factor is L (unit lower, strict lower
 * triangle in L) and the inverse pivots. */
typedef struct {
    rcal_real_t L[9];
    rcal_real_t dinv[3];
    uint32_t k; /* rows that are the block's own, 1..3; the rest are padding */
    int ok;
    rcal_real_t trace; /* trace of the inverse of the block's own k rows (ok only) */
} factor3_t;

/* Factorises A + shift I; ok = 0 when a pivot is not positive (or NaN). */
static void ldlt3(const rcal_real_t* const A, const uint32_t k, const rcal_real_t shift, factor3_t* const f)
{
    f->k = (k < 1U) ? 1U : ((k > 3U) ? 3U : k); /* callers pass 1..3 */
    f->ok = 0;
    const rcal_real_t d0 = A[0] + shift;
    if (!(d0 > RCAL_REAL_C(0.0))) {
        return; /* NaN too */
    }
    const rcal_real_t i0 = RCAL_REAL_C(1.0) / d0;
    const rcal_real_t l10 = A[3] * i0;
    const rcal_real_t l20 = A[6] * i0;
    const rcal_real_t d1 = (A[4] + shift) - l10 * A[3];
    if (!(d1 > RCAL_REAL_C(0.0))) {
        return;
    }
    const rcal_real_t i1 = RCAL_REAL_C(1.0) / d1;
    const rcal_real_t l21 = (A[7] - l20 * A[3]) * i1;
    const rcal_real_t d2 = (A[8] + shift) - l20 * A[6] - l21 * l21 * d1;
    if (!(d2 > RCAL_REAL_C(0.0))) {
        return;
    }
    const rcal_real_t i2 = RCAL_REAL_C(1.0) / d2;
    f->L[3] = l10;
    f->L[6] = l20;
    f->L[7] = l21;
    f->dinv[0] = i0;
    f->dinv[1] = i1;
    f->dinv[2] = i2;
    f->ok = 1;
    /* trace((L D L^T)^-1) of the block's own k rows = sum_i<k |row i of L^-1|^2 / D_i
     * (the padding rows, which come last, add only their own 1 / D_i): every caller
     * wants it, once per factorisation. */
    const rcal_real_t y20 = l10 * l21 - l20;
    const rcal_real_t t[3] = {i0, (RCAL_REAL_C(1.0) + l10 * l10) * i1,
                              (RCAL_REAL_C(1.0) + y20 * y20 + l21 * l21) * i2};
    f->trace = (f->k >= 3U) ? (t[0] + t[1] + t[2]) : ((f->k == 2U) ? (t[0] + t[1]) : t[0]);
}

/* b = (L D L^T)^-1 b in place; b = 0 when the factorisation failed. */
static inline void ldlt3_solve(const factor3_t* const f, rcal_real_t* const b)
{
    if (!f->ok) {
        b[0] = RCAL_REAL_C(0.0);
        b[1] = RCAL_REAL_C(0.0);
        b[2] = RCAL_REAL_C(0.0);
        return;
    }
    const rcal_real_t y0 = b[0];
    const rcal_real_t y1 = b[1] - f->L[3] * y0;
    const rcal_real_t y2 = b[2] - f->L[6] * y0 - f->L[7] * y1;
    const rcal_real_t x2 = y2 * f->dinv[2];
    const rcal_real_t x1 = y1 * f->dinv[1] - f->L[7] * x2;
    b[0] = y0 * f->dinv[0] - f->L[3] * x1 - f->L[6] * x2;
    b[1] = x1;
    b[2] = x2;
}

/* trace((L D L^T)^-1) of the block's own k rows (computed by ldlt3). */
static rcal_real_t inverse_trace3(const factor3_t* const f)
{
    return f->trace;
}

/* The damping of one task block A = J_b J_b^T (k x k), a smooth function of its
 * conditioning (Nakamura & Hanafusa 1986; Chiaverini 1997): with the estimate s of the
 * squared smallest singular value sigma^2 of J_b,
 *   lambda^2 = max_damping^2 (1 - s / eps^2)^2   for s < eps^2, 0 above,
 * eps = the block's threshold: zero and flat at eps, max_damping^2 at a singularity,
 * so it is continuous with a continuous slope. s = 1 / trace(A^-1) lies in
 * [sigma^2 / k, sigma^2] (0 where A is singular, the limit from either side): every
 * block with sigma < eps is damped, none with sigma >= sqrt(k) eps. Then f holds the
 * factor of A + lambda^2 I (undamped, the one factorisation serves both). */
static void damped_factor(const rcal_real_t* const A, const uint32_t k, const rcal_real_t eps,
                          const rcal_real_t max_damping, factor3_t* const f, rcal_real_t* const sigma2,
                          rcal_real_t* const lambda2)
{
    const rcal_real_t eps2 = eps * eps;
    rcal_real_t s = RCAL_REAL_C(0.0);
    ldlt3(A, k, RCAL_REAL_C(0.0), f);
    if (f->ok) {
        const rcal_real_t trace = inverse_trace3(f);
        s = (trace > RCAL_REAL_C(0.0)) ? (RCAL_REAL_C(1.0) / trace) : RCAL_REAL_C(0.0);
    }
    rcal_real_t l2 = RCAL_REAL_C(0.0);
    if (s < eps2) {
        const rcal_real_t t = RCAL_REAL_C(1.0) - s / eps2;
        l2 = max_damping * max_damping * t * t;
        if (l2 > RCAL_REAL_C(0.0)) {
            ldlt3(A, k, l2, f);
        }
    }
    *sigma2 = s;
    *lambda2 = l2;
}

/* The position block's trust region (Levenberg-Marquardt; More & Sorensen 1983): with
 * B = A11 + mu I factorised in f (mu the conditioning's damping, damped_factor), y =
 * B^-1 e and the position step dx = J1^T y, |dx|^2 = y^T A11 y. Where |dx| > radius,
 * one Newton step on phi(mu) = 1 / |dx(mu)| - 1 / radius, which is concave and
 * increasing in mu, so the step lands at or below the root (|dx| >= radius after it,
 * never a step shorter than the radius):
 *   d|dx|^2 / dmu = -2 y^T A11 B^-1 y,   mu += |dx|^2 (|dx| / radius - 1) / (y^T A11 B^-1 y).
 * The increase is 0 where |dx| = radius, so mu (and the step) is a continuous function
 * of A and e, 0 wherever the step fits. Near a singularity the conditioning's damping
 * keeps the step's direction from flipping as the singular value passes through 0
 * (the trust region alone would not: its hard case). The radius applies near a
 * singularity only, where a long step heads for another branch of the inverse (the UR5's
 * elbow): with the block's conditioning estimate s (damped_factor) and the band
 * eps_r = TRUST_BAND x damping_threshold, it is radius0 / (1 - s / eps_r^2) for
 * s < eps_r^2, none above (damping_threshold 0 turns it off too), so a large
 * correction away from singularities is not held back (a fixed 0.02 rad left one of
 * test_correction's 10 000 7-DOF targets with 6.9 mm link errors short after 5 steps)
 * and the radius, infinite at the band's edge, where every step fits, keeps mu
 * continuous. Returns 1 when mu was raised (the caller refactorises), 0 otherwise. */
static int trust_region(rcal_real_t A[6][6], const rcal_real_t* const e, const rcal_real_t radius0,
                        const rcal_real_t sigma2, const rcal_real_t eps, const factor3_t* const f,
                        rcal_real_t* const lambda2)
{
    const rcal_real_t eps2 = (TRUST_BAND * eps) * (TRUST_BAND * eps);
    if (!f->ok || !(radius0 > RCAL_REAL_C(0.0)) || !(sigma2 < eps2)) {
        return 0; /* well conditioned (or NaN): no radius, the step is Newton's */
    }
    /* the radius grows from radius0 at a singularity to infinity at the band's edge */
    const rcal_real_t radius = radius0 / (RCAL_REAL_C(1.0) - sigma2 / eps2);
    /* |dx|^2 = sum_i sigma_i^2 c_i^2 / (sigma_i^2 + mu)^2 <= |e|^2 trace(B^-1): where that
     * bound fits, so does the step, and the solve is skipped (ordinary targets). */
    if ((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) * f->trace <= radius * radius) {
        return 0;
    }
    rcal_real_t y[3] = {e[0], e[1], e[2]};
    ldlt3_solve(f, y);
    const rcal_real_t Ay[3] = {A[0][0] * y[0] + A[1][0] * y[1] + A[2][0] * y[2],
                               A[1][0] * y[0] + A[1][1] * y[1] + A[2][1] * y[2],
                               A[2][0] * y[0] + A[2][1] * y[1] + A[2][2] * y[2]};
    const rcal_real_t p2 = y[0] * Ay[0] + y[1] * Ay[1] + y[2] * Ay[2];
    if (!(p2 > radius * radius)) {
        return 0; /* the step fits (NaN: left to the caller's checks) */
    }
    ldlt3_solve(f, y); /* y = B^-1 y in place: y is not needed again */
    const rcal_real_t yAz = Ay[0] * y[0] + Ay[1] * y[1] + Ay[2] * y[2];
    if (!(yAz > RCAL_REAL_C(0.0))) {
        return 0; /* > 0 for a positive definite B and A11 y != 0, which p2 > 0 says */
    }
    *lambda2 += p2 * (RCAL_SQRT(p2) / radius - RCAL_REAL_C(1.0)) / yAz;
    return 1;
}

/* --- one step ----------------------------------------------------------------------- */

/* What a step found out, for the diagnostics and the status. */
typedef struct {
    rcal_real_t sigma2[2];  /* estimates of the position and rotation blocks */
    rcal_real_t lambda2[2]; /* their damping */
    rcal_real_t sigma2_task; /* the whole system's, after the blocks' damping */
    rcal_real_t lambda2_task;
    rcal_real_t secondary;  /* max_j |dx_j| (used where under-actuated: the stopping test) */
} step_info_t;

/* The task rows at the current pose, each column j times the saturation slope d[j]:
 * rows[0..3) J's position rows, rows[3..3+r) the weighted rotation rows (r = 3: J's
 * angular rows; r = 2: their components about the tool x and y axes), rows from 3 + r
 * on zero over the n joints, so that the kernels run over six rows; columns from n on
 * are never read. */
static void task_rows(const rcal_data_t* const kin, const uint32_t r, const uint32_t n, const rcal_real_t weight,
                      const rcal_real_t* const d, rcal_real_t rows[6][RCAL_MAX_JOINTS])
{
    const rcal_real_t* const J = kin->world_J_tool;
    const rcal_real_t* const R = kin->world_T_tool.R;
    const rcal_real_t x[3] = {R[0], R[3], R[6]};
    const rcal_real_t y[3] = {R[1], R[4], R[7]};
    for (uint32_t a = 3U + r; a < 6U; ++a) {
        for (uint32_t j = 0U; (j < n) && (j < (uint32_t)RCAL_MAX_JOINTS); ++j) {
            rows[a][j] = RCAL_REAL_C(0.0);
        }
    }
    for (uint32_t j = 0U; (j < n) && (j < (uint32_t)RCAL_MAX_JOINTS); ++j) {
        const rcal_real_t wd = weight * d[j];
        const rcal_real_t w[3] = {J[3 * RCAL_JACOBIAN_STRIDE + j], J[4 * RCAL_JACOBIAN_STRIDE + j],
                                  J[5 * RCAL_JACOBIAN_STRIDE + j]};
        rows[0][j] = d[j] * J[0 * RCAL_JACOBIAN_STRIDE + j];
        rows[1][j] = d[j] * J[1 * RCAL_JACOBIAN_STRIDE + j];
        rows[2][j] = d[j] * J[2 * RCAL_JACOBIAN_STRIDE + j];
        if (r == 3U) {
            rows[3][j] = wd * w[0];
            rows[4][j] = wd * w[1];
            rows[5][j] = wd * w[2];
        } else if (r == 2U) {
            rows[3][j] = wd * vec3_dot(x, w);
            rows[4][j] = wd * vec3_dot(y, w);
        } else {
            /* the tool point alone */
        }
    }
}

/* The task-priority damped least-squares step dx[0..n) for the residual et (Chiaverini
 * 1997; Siciliano & Slotine 1991), in one block elimination of the normal matrix
 * A = J J^T with the position rows first: A11 = J1 J1^T (3 x 3), A21 = J2 J1^T,
 * A22 = J2 J2^T. With the damped position block B1 = A11 + (lambda0^2 + lambda1^2) I
 * and the Schur complement S = A22 + lambda0^2 I - A21 B1^-1 A21^T, which is
 * J2 P1 J2^T for P1 = I - J1^T B1^-1 J1 (the projection into what is left of the
 * joint space after the position task),
 *   y2 = (S + lambda2^2 I)^-1 (e2 - A21 B1^-1 e1),   y1 = B1^-1 (e1 - A21^T y2),
 *   dx = J1^T y1 + J2^T y2 = J1# e1 + P1 J2^T y2,
 * the position step J1# e1 = J1^T B1^-1 e1 and, in P1's range, the damped least-squares
 * step of the rotation left after it, e2 - J2 J1# e1. Each block is damped by its own
 * conditioning (damped_factor), so a wrist singularity limits the rotation alone and
 * the position step stays Newton's; lambda0, from the conditioning of the whole
 * (block-damped) system, damps both where two moderately conditioned blocks are
 * strongly coupled (the algorithmic singularity of task priority), where the
 * undamped step J^-1 e would be long. lambda0 = lambda1 = lambda2 = 0: Newton's step. */
typedef struct {
    factor3_t f1, f2;
    rcal_real_t Z[3][3]; /* B1^-1 A21^T */
} blocks_t;

static void factor_blocks(rcal_real_t A[6][6], const uint32_t r, const rcal_real_t lambda0,
                          const rcal_real_t* const lambda1, const rcal_real_t* const lambda2,
                          const rcal_correction_config_t* const config, blocks_t* const b, step_info_t* const info)
{
    /* The lower triangle, all ldlt3 reads. */
    rcal_real_t A11[9];
    A11[0] = A[0][0] + lambda0;
    A11[1] = RCAL_REAL_C(0.0);
    A11[2] = RCAL_REAL_C(0.0);
    A11[3] = A[1][0];
    A11[4] = A[1][1] + lambda0;
    A11[5] = RCAL_REAL_C(0.0);
    A11[6] = A[2][0];
    A11[7] = A[2][1];
    A11[8] = A[2][2] + lambda0;
    if (lambda1 == NULL) {
        damped_factor(A11, 3U, config->damping_threshold, config->max_damping, &b->f1, &info->sigma2[0],
                      &info->lambda2[0]);
    } else {
        ldlt3(A11, 3U, *lambda1, &b->f1);
    }
    for (uint32_t c = 0U; c < 3U; ++c) {
        rcal_real_t z[3] = {RCAL_REAL_C(0.0), RCAL_REAL_C(0.0), RCAL_REAL_C(0.0)};
        if (c < r) {
            z[0] = A[3U + c][0];
            z[1] = A[3U + c][1];
            z[2] = A[3U + c][2];
            ldlt3_solve(&b->f1, z);
        }
        b->Z[0][c] = z[0];
        b->Z[1][c] = z[1];
        b->Z[2][c] = z[2];
    }
    /* The lower triangle only (ldlt3 reads nothing else): the rotation's rows below,
     * identity padding rows from r on; no zeroing of the whole (a memset call). */
    rcal_real_t S[9];
    S[1] = RCAL_REAL_C(0.0);
    S[2] = RCAL_REAL_C(0.0);
    S[5] = RCAL_REAL_C(0.0);
    for (uint32_t i = r; i < 3U; ++i) {
        for (uint32_t j = 0U; j < i; ++j) {
            S[3U * i + j] = RCAL_REAL_C(0.0);
        }
        S[3U * i + i] = RCAL_REAL_C(1.0); /* padding */
    }
    for (uint32_t i = 0U; (i < r) && (i < 3U); ++i) {
        for (uint32_t j = 0U; j <= i; ++j) {
            const rcal_real_t* const row = A[3U + i];
            S[3U * i + j] = A[3U + i][3U + j] + ((i == j) ? lambda0 : RCAL_REAL_C(0.0)) -
                            (row[0] * b->Z[0][j] + row[1] * b->Z[1][j] + row[2] * b->Z[2][j]);
        }
    }
    if (r == 0U) {
        ldlt3(S, 3U, RCAL_REAL_C(1.0), &b->f2); /* unused without rotation rows: the identity */
    } else if (lambda2 == NULL) {
        damped_factor(S, r, config->rotation_damping_threshold, config->rotation_max_damping, &b->f2,
                      &info->sigma2[1], &info->lambda2[1]);
    } else {
        ldlt3(S, r, *lambda2, &b->f2);
    }
}

/* trace of the inverse of the factorised block system: with C = B1^-1 A12 = Z and
 * S2 = S + lambda2^2 I, A^-1 = [[B1^-1 + Z S2^-1 Z^T, .], [., S2^-1]], so the trace is
 * tr(B1^-1) + sum_k z_k^T S2^-1 z_k (z_k the rows of Z) + tr(S2^-1). */
static rcal_real_t blocks_inverse_trace(const blocks_t* const b, const uint32_t r)
{
    rcal_real_t t = inverse_trace3(&b->f1);
    if (r > 0U) {
        t += inverse_trace3(&b->f2);
        for (uint32_t k = 0U; k < 3U; ++k) {
            rcal_real_t z[3] = {b->Z[k][0], b->Z[k][1], b->Z[k][2]};
            const rcal_real_t z0[3] = {z[0], z[1], z[2]};
            ldlt3_solve(&b->f2, z);
            t += z0[0] * z[0] + z0[1] * z[1] + z0[2] * z[2];
        }
    }
    return t;
}

/* The whole system's conditioning, after the blocks' own damping (1 / trace of the
 * inverse, within [sigma^2 / m, sigma^2]), and its damping by the same smooth rule,
 * added to both blocks (b refactorised) when it is not 0. */
static void priority_damping(rcal_real_t A[6][6], const uint32_t r, const rcal_real_t eps0,
                             const rcal_correction_config_t* const config, blocks_t* const b, step_info_t* const info)
{
    rcal_real_t s0 = RCAL_REAL_C(0.0);
    if (b->f1.ok && b->f2.ok) {
        /* trace(Z S2^-1 Z^T) <= tr(S2^-1) |Z|_F^2: when even that bound leaves s0 above
         * eps0^2 the whole task needs no damping, and the three solves are skipped
         * (the result is the same either way). */
        const rcal_real_t t1 = inverse_trace3(&b->f1);
        const rcal_real_t t2 = (r > 0U) ? inverse_trace3(&b->f2) : RCAL_REAL_C(0.0);
        rcal_real_t zz = RCAL_REAL_C(0.0);
        for (uint32_t i = 0U; i < 3U; ++i) {
            zz += b->Z[i][0] * b->Z[i][0] + b->Z[i][1] * b->Z[i][1] + b->Z[i][2] * b->Z[i][2];
        }
        const rcal_real_t bound = t1 + t2 * (RCAL_REAL_C(1.0) + zz);
        const rcal_real_t trace = (bound * eps0 * eps0 <= RCAL_REAL_C(1.0)) ? bound : blocks_inverse_trace(b, r);
        s0 = (trace > RCAL_REAL_C(0.0)) ? (RCAL_REAL_C(1.0) / trace) : RCAL_REAL_C(0.0);
    }
    info->sigma2_task = s0;
    info->lambda2_task = RCAL_REAL_C(0.0);
    if (s0 < eps0 * eps0) {
        const rcal_real_t t = RCAL_REAL_C(1.0) - s0 / (eps0 * eps0);
        const rcal_real_t l0 = config->task_max_damping * config->task_max_damping * t * t;
        info->lambda2_task = l0;
        if (l0 > RCAL_REAL_C(0.0)) {
            const rcal_real_t l1 = info->lambda2[0];
            const rcal_real_t l2 = info->lambda2[1];
            factor_blocks(A, r, l0, &l1, &l2, config, b, info);
        }
    }
}

static void priority_step(rcal_real_t rows[6][RCAL_MAX_JOINTS], rcal_real_t A[6][6], const uint32_t r,
                          const uint32_t n, const rcal_real_t* const et, const rcal_correction_config_t* const config,
                          rcal_real_t* const dx, step_info_t* const info)
{
    const uint32_t m = 3U + ((r <= 3U) ? r : 3U);
    /* The lower triangle of J J^T, one joint's column at a time, in local sums (rows
     * from 3 + r on are zero, columns from n on never read: task_rows). */
    rcal_real_t acc[21];
    {
        /* joint 0's products start the sums (n >= 1): no zeroing pass, which compilers
         * turn into a memset call */
        const rcal_real_t c[6] = {rows[0][0], rows[1][0], rows[2][0], rows[3][0], rows[4][0], rows[5][0]};
        uint32_t k = 0U;
        RCAL_UNROLL
        for (uint32_t a = 0U; a < 6U; ++a) {
            RCAL_UNROLL
            for (uint32_t b = 0U; b <= a; ++b) {
                acc[k] = c[a] * c[b];
                ++k;
            }
        }
    }
    for (uint32_t j = 1U; (j < n) && (j < (uint32_t)RCAL_MAX_JOINTS); ++j) {
        const rcal_real_t c[6] = {rows[0][j], rows[1][j], rows[2][j], rows[3][j], rows[4][j], rows[5][j]};
        uint32_t k = 0U;
        RCAL_UNROLL
        for (uint32_t a = 0U; a < 6U; ++a) {
            RCAL_UNROLL
            for (uint32_t b = 0U; b <= a; ++b) {
                acc[k] += c[a] * c[b];
                ++k;
            }
        }
    }
    {
        uint32_t k = 0U;
        RCAL_UNROLL
        for (uint32_t a = 0U; a < 6U; ++a) {
            RCAL_UNROLL
            for (uint32_t b = 0U; b <= a; ++b) {
                A[a][b] = acc[k];
                ++k;
            }
        }
    }
    info->sigma2[1] = RCAL_REAL_C(0.0);
    info->lambda2[1] = RCAL_REAL_C(0.0);
    blocks_t b;
    const rcal_real_t eps0 = config->task_damping_threshold;
    if (m > n) {
        /* Under-actuated (e.g. a 5-DOF arm and G = 6): no priority. Plain damped least
         * squares, J^T (J J^T + lambda0^2 I)^-1 e = (J^T J + lambda0^2 I)^-1 J^T e with
         * lambda0 = task_max_damping (J J^T is singular by construction; a tenth of it
         * in double builds, which converges faster and whose rounding allows it), the
         * same on every row, so that, iterated, it settles where J^T e = 0, the
         * least-squares optimum of the weighted residual. */
        const rcal_real_t l0 = UNDER_ACTUATED_DAMPING * config->task_max_damping * config->task_max_damping;
        const rcal_real_t none = RCAL_REAL_C(0.0);
        factor_blocks(A, r, l0, &none, &none, config, &b, info);
        info->sigma2[0] = RCAL_REAL_C(0.0);
        info->lambda2[0] = RCAL_REAL_C(0.0);
        info->sigma2_task = RCAL_REAL_C(0.0);
        info->lambda2_task = l0;
    } else {
        factor_blocks(A, r, RCAL_REAL_C(0.0), NULL, NULL, config, &b, info);
        if (trust_region(A, et, config->trust_radius, info->sigma2[0], config->damping_threshold, &b.f1,
                         &info->lambda2[0])) {
            /* refactorised with the raised mu, and the rotation's block after it (only
             * info->lambda2[0] is read through the pointer, the rotation's is written) */
            factor_blocks(A, r, RCAL_REAL_C(0.0), &info->lambda2[0], NULL, config, &b, info);
        }
        priority_damping(A, r, eps0, config, &b, info);
    }
    rcal_real_t u[3] = {et[0], et[1], et[2]};
    ldlt3_solve(&b.f1, u);
    rcal_real_t y[6] = {u[0], u[1], u[2], RCAL_REAL_C(0.0), RCAL_REAL_C(0.0), RCAL_REAL_C(0.0)};
    if (r > 0U) {
        rcal_real_t y2[3] = {RCAL_REAL_C(0.0), RCAL_REAL_C(0.0), RCAL_REAL_C(0.0)};
        for (uint32_t a = 0U; (a < r) && (a < 3U); ++a) {
            const rcal_real_t* const row = A[3U + a];
            y2[a] = et[3U + a] - (row[0] * u[0] + row[1] * u[1] + row[2] * u[2]);
        }
        ldlt3_solve(&b.f2, y2);
        for (uint32_t a = 0U; (a < r) && (a < 3U); ++a) {
            y[3U + a] = y2[a];
            y[0] -= b.Z[0][a] * y2[a];
            y[1] -= b.Z[1][a] * y2[a];
            y[2] -= b.Z[2][a] * y2[a];
        }
    }
    /* dx = J^T y; under-actuated, the largest |dx_j| (the stopping test). */
    rcal_real_t secondary = RCAL_REAL_C(0.0);
    for (uint32_t j = 0U; (j < n) && (j < (uint32_t)RCAL_MAX_JOINTS); ++j) {
        const rcal_real_t s = rows[0][j] * y[0] + rows[1][j] * y[1] + rows[2][j] * y[2] + rows[3][j] * y[3] +
                              rows[4][j] * y[4] + rows[5][j] * y[5]; /* y is 0 from m on */
        dx[j] = s;
        const rcal_real_t part = RCAL_FABS(s);
        secondary = (part > secondary) ? part : secondary;
    }
    info->secondary = secondary;
}

/* --- the joints' room ---------------------------------------------------------------- */

/* Joint i's correction delta = sat(x) of the unbounded variable x: the identity on
 * [lo + m_lo, hi - m_hi], and within the margins a rational saturation that meets it
 * with the same slope and never reaches the edge: above a = hi - m_hi,
 *   sat(x) = a + m_hi u / (m_hi + u),   u = x - a,   slope m_hi^2 / (m_hi + u)^2,
 * the same mirrored below. lo <= 0 <= hi is joint i's room: the correction bound and
 * the joint limits seen from q_d; each margin is saturation_margin times the bound, at
 * most the room on its side, so sat(0) = 0 with slope 1 (a joint at its limit has no
 * margin on that side: there sat is a plain clip). */
typedef struct {
    rcal_real_t lo, hi, m_lo, m_hi;
} room_t;

static rcal_real_t saturate(const room_t* const b, const rcal_real_t x, rcal_real_t* const slope)
{
    const rcal_real_t a_hi = b->hi - b->m_hi;
    const rcal_real_t a_lo = b->lo + b->m_lo;
    if (x > a_hi) {
        if (!(b->m_hi > RCAL_REAL_C(0.0))) {
            *slope = RCAL_REAL_C(0.0);
            return b->hi;
        }
        const rcal_real_t w = b->m_hi / (b->m_hi + (x - a_hi));
        *slope = w * w;
        const rcal_real_t v = a_hi + b->m_hi * (RCAL_REAL_C(1.0) - w);
        return (v < b->hi) ? v : b->hi;
    }
    if (x < a_lo) {
        if (!(b->m_lo > RCAL_REAL_C(0.0))) {
            *slope = RCAL_REAL_C(0.0);
            return b->lo;
        }
        const rcal_real_t w = b->m_lo / (b->m_lo + (a_lo - x));
        *slope = w * w;
        const rcal_real_t v = a_lo - b->m_lo * (RCAL_REAL_C(1.0) - w);
        return (v > b->lo) ? v : b->lo;
    }
    *slope = RCAL_REAL_C(1.0);
    return x;
}

static rcal_status_t count(rcal_correction_counters_t* const counters, const rcal_status_t status)
{
    counters->corrections++;
    switch (status) {
    case RCAL_OK:
        counters->converged++;
        break;
    case RCAL_E_ORIENTATION_LIMITED:
        counters->orientation_limited++;
        break;
    case RCAL_E_CLAMPED:
        counters->clamped++;
        break;
    case RCAL_E_SINGULAR:
        counters->singular++;
        break;
    case RCAL_E_NOT_CONVERGED:
        counters->not_converged++;
        break;
    case RCAL_E_JOINT_LIMIT:
        counters->joint_limit++;
        break;
    case RCAL_E_ARG:
    case RCAL_E_NONFINITE:
    case RCAL_E_RANGE:
    case RCAL_E_MSG_FORMAT:
    case RCAL_E_MSG_VERSION:
    case RCAL_E_MSG_AUTH:
    case RCAL_E_MISMATCH:
    case RCAL_E_BOUNDS:
    case RCAL_E_STALE:
    case RCAL_E_BUSY:
    default:
        counters->invalid++;
        break;
    }
    return status;
}

static int within(const residual_t* const res, const rcal_correction_config_t* const config, const uint32_t r,
                  int* const position_ok)
{
    const rcal_real_t tp = config->position_tolerance;
    const rcal_real_t tr = config->rotation_tolerance;
    *position_ok = res->position2 <= tp * tp;
    return *position_ok && ((r == 0U) || (res->rotation2 <= tr * tr));
}

rcal_status_t rcal_correct_joints(const rcal_calibration_t* const cal, const rcal_correction_config_t* const config,
                                  rcal_correction_data_t* const data, const rcal_real_t* const q_d,
                                  rcal_real_t* const q_c)
{
    RCAL_ASSERT((cal != NULL) && (config != NULL) && (data != NULL) && (q_d != NULL) && (q_c != NULL));
    RCAL_ASSERT((data->joint_count == cal->calibrated.joint_count) &&
                (data->joint_count == cal->nominal.joint_count));
    RCAL_ASSERT((config->max_iterations >= 1U) && (config->max_iterations <= (uint32_t)RCAL_CORRECTION_MAX_ITERATIONS));
    const uint32_t n = cal->calibrated.joint_count;
    const uint32_t g = cal->task_dim;
    if ((g != 3U) && (g != 5U) && (g != 6U)) {
        return count(&data->counters, RCAL_E_ARG);
    }
    if ((n < 1U) || (n > (uint32_t)RCAL_MAX_JOINTS)) {
        return count(&data->counters, RCAL_E_ARG); /* unreachable (validated models); tells the compiler the bounds */
    }
    rcal_data_t* const kin = &data->kinematics;
    /* Both chains at q_d, one set of sines and cosines: the target, and where the
     * calibrated robot is before any correction. */
    if (rcal_compute_fk_pair(&cal->calibrated, kin, &cal->nominal, q_d, &data->world_T_target) != RCAL_OK) {
        return count(&data->counters, RCAL_E_NONFINITE);
    }
    room_t room[RCAL_MAX_JOINTS];
    for (uint32_t i = 0U; i < n; ++i) {
        if (!(q_d[i] >= cal->joint_min[i]) || !(q_d[i] <= cal->joint_max[i])) {
            return count(&data->counters, RCAL_E_JOINT_LIMIT);
        }
        const rcal_real_t bound = cal->max_correction[i];
        const rcal_real_t up = cal->joint_max[i] - q_d[i];
        const rcal_real_t down = q_d[i] - cal->joint_min[i];
        const rcal_real_t margin = config->saturation_margin * bound;
        room[i].hi = (up < bound) ? up : bound;
        room[i].lo = -((down < bound) ? down : bound);
        room[i].m_hi = (margin < room[i].hi) ? margin : room[i].hi;
        room[i].m_lo = (margin < -room[i].lo) ? margin : -room[i].lo;
    }
    const uint32_t r = rotation_rows(g, n);
    /* G = 3 on n >= 6: the target rotation for the calibrated chain's tool is
     * F_nom(q_d).R (R_nom_tool^T R_cal_tool), which is where the calibrated chain with
     * the nominal tool rotation matches F_nom(q_d) (position data does not see the
     * tool's own rotation; everything before it is identified). */
    rcal_transform_t target = data->world_T_target;
    if ((g == 3U) && (r == 3U)) {
        const rcal_real_t* const Rn = cal->nominal.link[n].R;
        const rcal_real_t* const Rc = cal->calibrated.link[n].R;
        rcal_real_t M[9];
        for (uint32_t a = 0U; a < 3U; ++a) {
            for (uint32_t b = 0U; b < 3U; ++b) {
                M[3U * a + b] = Rn[a] * Rc[b] + Rn[3U + a] * Rc[3U + b] + Rn[6U + a] * Rc[6U + b];
            }
        }
        const rcal_real_t* const T = data->world_T_target.R;
        for (uint32_t a = 0U; a < 3U; ++a) {
            for (uint32_t b = 0U; b < 3U; ++b) {
                target.R[3U * a + b] = T[3U * a] * M[b] + T[3U * a + 1U] * M[3U + b] + T[3U * a + 2U] * M[6U + b];
            }
        }
    }
    const int under_actuated = (3U + r) > n; /* the pose can only be had in the least-squares sense */
    rcal_real_t x[RCAL_MAX_JOINTS];
    rcal_real_t slope[RCAL_MAX_JOINTS];
    rcal_real_t q[RCAL_MAX_JOINTS];
    for (uint32_t i = 0U; i < n; ++i) {
        slope[i] = RCAL_REAL_C(1.0);
        q[i] = q_d[i];
    }
    residual_t res0;
    residual(&target, &kin->world_T_tool, r, config->rotation_weight, &res0);
    residual_t res = res0;
    step_info_t info;
    (void)memset(&info, 0, sizeof(info));
    rcal_real_t dx[RCAL_MAX_JOINTS];
    int singular = 0;   /* a step damped the position task */
    int least_squares = 0;
    uint32_t steps = 0U;
    int position_ok = 0;
    const rcal_real_t inv_step2 = RCAL_REAL_C(1.0) / (config->max_step * config->max_step);
    /* A fixed number of steps, each a continuous function of the iterate: no accept or
     * reject, no step scaling, no switch between step kinds. Stopping at the tolerance
     * is the one branch, and it changes q_c by less than the tolerance allows. */
    for (uint32_t k = 0U; k < config->max_iterations; ++k) {
        if (within(&res, config, r, &position_ok)) {
            break;
        }
        rcal_compute_jacobian_from_fk(&cal->calibrated, kin);
        task_rows(kin, r, n, config->rotation_weight, slope, data->scratch_rows);
        priority_step(data->scratch_rows, data->scratch_normal, r, n, res.et, config, dx, &info);
        singular |= (info.lambda2[0] > RCAL_REAL_C(0.0)) || (!under_actuated && (info.lambda2_task > RCAL_REAL_C(0.0)));
        if (under_actuated && (info.secondary <= config->step_tolerance)) {
            least_squares = 1; /* at the least-squares optimum of the whole residual */
            break;
        }
        /* A smooth trust region: dx / sqrt(1 + |dx|^2 / max_step^2), the identity to
         * second order for short steps, never longer than max_step, so a long step
         * where the linearisation says little is shortened without a switch. */
        rcal_real_t dx2 = RCAL_REAL_C(0.0);
        for (uint32_t i = 0U; i < n; ++i) {
            dx2 += dx[i] * dx[i];
        }
        const rcal_real_t shorten = RCAL_REAL_C(1.0) / RCAL_SQRT(RCAL_REAL_C(1.0) + dx2 * inv_step2);
        for (uint32_t i = 0U; i < n; ++i) {
            /* x starts at 0: the first step sets it (no zeroing pass, a memset call) */
            x[i] = (steps == 0U) ? (shorten * dx[i]) : (x[i] + shorten * dx[i]);
            q[i] = q_d[i] + saturate(&room[i], x[i], &slope[i]);
        }
        steps++;
        /* The joint frames only if a step may follow (it needs them for its Jacobian). */
        const rcal_status_t fk = (steps < config->max_iterations) ? rcal_compute_fk_near(&cal->calibrated, kin, q)
                                                                   : rcal_compute_tool_near(&cal->calibrated, kin, q);
        if (fk != RCAL_OK) {
            return count(&data->counters, RCAL_E_NONFINITE); /* absurd prismatic values overflowed */
        }
        residual(&target, &kin->world_T_tool, r, config->rotation_weight, &res);
    }
    /* Never worse than q_d in the weighted norm, without a jump: above BLEND_START times
     * q_d's squared residual the last iterate is blended back towards q_d, linearly in
     * the ratio, fully at 1. The blend is checked too; only if it is still worse than
     * q_d is q_d itself returned (counted: counters.fallbacks). */
    const rcal_real_t e0 = norm2(&res0);
    const rcal_real_t ek = norm2(&res);
    rcal_real_t blend = RCAL_REAL_C(1.0);
    if (!(ek <= BLEND_START * e0)) {
        const rcal_real_t t = (e0 - ek) / ((RCAL_REAL_C(1.0) - BLEND_START) * e0);
        blend = (t > RCAL_REAL_C(0.0)) ? t : RCAL_REAL_C(0.0); /* NaN too */
        blend = (blend < RCAL_REAL_C(1.0)) ? blend : RCAL_REAL_C(1.0);
        for (uint32_t i = 0U; i < n; ++i) {
            q[i] = q_d[i] + blend * (q[i] - q_d[i]);
        }
        least_squares = 0;
        if (rcal_compute_tool_near(&cal->calibrated, kin, q) != RCAL_OK) {
            return count(&data->counters, RCAL_E_NONFINITE);
        }
        residual(&target, &kin->world_T_tool, r, config->rotation_weight, &res);
        if (!(norm2(&res) <= e0)) {
            data->counters.fallbacks++;
            blend = RCAL_REAL_C(0.0);
            for (uint32_t i = 0U; i < n; ++i) {
                q[i] = q_d[i];
            }
            res = res0;
        }
    }
    if (!real_is_finite(res.position2) || !real_is_finite(res.rotation2)) {
        return count(&data->counters, RCAL_E_NONFINITE);
    }
    int clamped = 0;
    rcal_real_t largest = RCAL_REAL_C(0.0);
    for (uint32_t i = 0U; i < n; ++i) {
        /* The bound and the limits hold exactly, whatever the rounding of q_d + delta. */
        const rcal_real_t lo = q_d[i] + room[i].lo;
        const rcal_real_t hi = q_d[i] + room[i].hi;
        rcal_real_t v = (q[i] < lo) ? lo : ((q[i] > hi) ? hi : q[i]);
        v = (v < cal->joint_min[i]) ? cal->joint_min[i] : ((v > cal->joint_max[i]) ? cal->joint_max[i] : v);
        clamped |= slope[i] < RCAL_REAL_C(1.0);
        const rcal_real_t a = RCAL_FABS(v - q_d[i]); /* before q_c[i], which may be q_d[i] */
        largest = (a > largest) ? a : largest;
        q_c[i] = v;
    }
    const int converged = within(&res, config, r, &position_ok) || least_squares;
    data->iterations = steps;
    data->position_error = RCAL_SQRT(res.position2);
    data->rotation_error = rotation_angle(&target, &kin->world_T_tool, r, res.rotation2);
    data->sigma_estimate = RCAL_SQRT(info.sigma2[0]);
    data->damping = RCAL_SQRT(info.lambda2[0]);
    data->rotation_sigma_estimate = RCAL_SQRT(info.sigma2[1]);
    data->rotation_damping = RCAL_SQRT(info.lambda2[1]);
    data->task_sigma_estimate = RCAL_SQRT(info.sigma2_task);
    data->task_damping = RCAL_SQRT(info.lambda2_task);
    data->blend = blend;
    data->max_correction = largest;
    if (converged) {
        return count(&data->counters, RCAL_OK);
    }
    if (position_ok) {
        return count(&data->counters, RCAL_E_ORIENTATION_LIMITED);
    }
    if (clamped) {
        return count(&data->counters, RCAL_E_CLAMPED);
    }
    return count(&data->counters, singular ? RCAL_E_SINGULAR : RCAL_E_NOT_CONVERGED);
}

rcal_status_t rcal_correct_joints_tracking(const rcal_calibration_t* const cal,
                                           const rcal_correction_config_t* const config,
                                           rcal_correction_data_t* const data, const rcal_real_t* const q_d,
                                           rcal_real_t* const q_c)
{
    RCAL_ASSERT((cal != NULL) && (config != NULL) && (data != NULL) && (q_d != NULL) && (q_c != NULL));
    /* The stateless answer goes to the solver's scratch, free once rcal_correct_joints
     * has written its output (it writes q_c last, after its last use of the scratch):
     * a local array here would put the Cortex-M7 double build over 2 KiB of stack. */
    rcal_real_t* const stateless = data->scratch_rows[0];
    const rcal_status_t status = rcal_correct_joints(cal, config, data, q_d, stateless);
    if ((status == RCAL_E_JOINT_LIMIT) || (status == RCAL_E_NONFINITE) || (status == RCAL_E_ARG)) {
        return status; /* q_c and the tracking state untouched */
    }
    const uint32_t n = data->joint_count;
    if (n > (uint32_t)RCAL_MAX_JOINTS) {
        return RCAL_E_ARG; /* unreachable (rcal_correct_joints asserted it); tells the compiler the bound */
    }
    rcal_correction_tracking_t* const t = &data->tracking;
    const uint64_t sequence = cal->sequence;
    if (!t->active) {
        for (uint32_t i = 0U; i < n; ++i) {
            t->delta[i] = RCAL_REAL_C(0.0); /* blend in from the uncorrected command */
        }
        t->active = true;
    } else if (sequence != t->sequence) {
        t->calibration_changes++; /* a new calibration: blended in below, like any change */
    }
    t->sequence = sequence;
    const rcal_real_t r = config->max_correction_rate * config->period;
    rcal_real_t max_change = RCAL_REAL_C(0.0);
    rcal_real_t lag = RCAL_REAL_C(0.0);
    bool forced = false;
    for (uint32_t i = 0U; i < n; ++i) {
        const rcal_real_t qd = q_d[i]; /* before q_c[i], which may be q_d[i] */
        const rcal_real_t want = stateless[i] - qd;
        const rcal_real_t previous = t->delta[i];
        const rcal_real_t change = want - previous;
        rcal_real_t delta = want;
        rcal_real_t v = stateless[i]; /* caught up: the stateless answer, exactly */
        if ((change > r) || (change < -r)) {
            delta = previous + ((change > r) ? r : -r);
            v = qd + delta;
            /* The bound and the limits hold whatever the rate says (the stateless answer
             * and q_d are within them; only a lagging correction can leave them). */
            const rcal_real_t bound = cal->max_correction[i];
            rcal_real_t lo = qd - bound;
            rcal_real_t hi = qd + bound;
            lo = (lo > cal->joint_min[i]) ? lo : cal->joint_min[i];
            hi = (hi < cal->joint_max[i]) ? hi : cal->joint_max[i];
            if ((v < lo) || (v > hi)) {
                v = (v < lo) ? lo : hi;
                delta = v - qd;
                forced = forced || (RCAL_FABS(delta - previous) > r);
            }
        }
        const rcal_real_t moved = RCAL_FABS(delta - previous);
        const rcal_real_t behind = RCAL_FABS(want - delta);
        max_change = (moved > max_change) ? moved : max_change;
        lag = (behind > lag) ? behind : lag;
        t->delta[i] = delta;
        q_c[i] = v;
    }
    t->max_change = max_change;
    t->lag = lag;
    t->forced = forced;
    t->rate_limited += (lag > RCAL_REAL_C(0.0)) ? 1U : 0U;
    t->forced_count += forced ? 1U : 0U;
    return status;
}

void rcal_correction_tracking_reset(rcal_correction_data_t* const data)
{
    RCAL_ASSERT(data != NULL);
    rcal_correction_tracking_t* const t = &data->tracking;
    t->active = false;
    t->sequence = 0U;
    for (uint32_t i = 0U; i < (uint32_t)RCAL_MAX_JOINTS; ++i) {
        t->delta[i] = RCAL_REAL_C(0.0);
    }
    t->max_change = RCAL_REAL_C(0.0);
    t->lag = RCAL_REAL_C(0.0);
    t->forced = false;
}
