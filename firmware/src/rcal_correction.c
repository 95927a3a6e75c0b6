/* Joint correction: damped Newton steps on F_cal(q) = F_nom(q_d) in G task
 * coordinates, with a fixed-size (<= 6 x 6) LDL^T solve per step. The loops run
 * over the actual sizes (G, n), never over RCAL_MAX_JOINTS, because this sits in the
 * servo loop next to FK, which costs about as much as the whole solve. */
#include "rcal/rcal_correction.h"

#include <string.h>

#include "rcal_internal.h"

/* The normal matrix is min(G, n) x min(G, n) and G <= 6. */
#define DIM_MAX 6

/* Damping and singularity defaults [rad, m/rad] (see rcal_correction_config_t). */
#define DEFAULT_MAX_STEP RCAL_REAL_C(0.5)
#define DEFAULT_SINGULAR RCAL_REAL_C(0.002)

#if RCAL_SINGLE_PRECISION
#define DEFAULT_TOLERANCE RCAL_REAL_C(5e-6)
#define DEFAULT_STEP_TOLERANCE RCAL_REAL_C(1e-5)
#define DEFAULT_CHORD_STEPS true
#else
#define DEFAULT_TOLERANCE RCAL_REAL_C(1e-10)
#define DEFAULT_STEP_TOLERANCE RCAL_REAL_C(1e-9)
#define DEFAULT_CHORD_STEPS false
#endif

void rcal_correction_config_init(rcal_correction_config_t* const config)
{
    RCAL_ASSERT(config != NULL);
    config->max_iterations = 5U;
    config->position_tolerance = DEFAULT_TOLERANCE;
    config->rotation_tolerance = DEFAULT_TOLERANCE;
    config->step_tolerance = DEFAULT_STEP_TOLERANCE;
    config->rotation_weight = RCAL_REAL_C(1.0);
    config->singular_threshold = DEFAULT_SINGULAR;
    config->max_step = DEFAULT_MAX_STEP;
    config->chord_steps = DEFAULT_CHORD_STEPS;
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
        !(config->rotation_weight > RCAL_REAL_C(0.0)) || !nonnegative_finite(config->singular_threshold) ||
        !real_is_finite(config->max_step) || !(config->max_step > RCAL_REAL_C(0.0))) {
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

/* The residual of the current pose in task coordinates: et[0..G) (rotation rows
 * weighted), and the squared position and rotation errors for the convergence test.
 * The rotation part is sin(angle) * axis rather than the exact rotation vector of
 * rcal_pose_diff: it vanishes exactly where the rotations agree and has the same first
 * derivative there, so Newton converges the same, without atan2 and sqrt in the loop.
 * G = 6: v = vee of the skew part of R_t R_c^T = 1/2 sum_k c_k x t_k (columns of the
 * current and target rotations). G = 5: v = z_c x z_t, whose components about the
 * current x and y axes are -y_c . z_t and x_c . z_t. */
typedef struct {
    rcal_real_t et[DIM_MAX]; /* 0 from g on */
    rcal_real_t position2;
    rcal_real_t rotation2;
} residual_t;

static void residual(const rcal_transform_t* const target, const rcal_transform_t* const current,
                     const uint32_t g, const rcal_real_t weight, residual_t* const r)
{
    const rcal_real_t* const T = target->R;
    const rcal_real_t* const C = current->R;
    const rcal_real_t e[3] = {target->p[0] - current->p[0], target->p[1] - current->p[1],
                              target->p[2] - current->p[2]};
    r->et[0] = e[0];
    r->et[1] = e[1];
    r->et[2] = e[2];
    r->position2 = vec3_dot(e, e);
    if (g == 6U) {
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
        r->et[3] = h * v[0];
        r->et[4] = h * v[1];
        r->et[5] = h * v[2];
        r->rotation2 = RCAL_REAL_C(0.25) * vec3_dot(v, v);
    } else if (g == 5U) {
        const rcal_real_t zt[3] = {T[2], T[5], T[8]};
        const rcal_real_t xc[3] = {C[0], C[3], C[6]};
        const rcal_real_t yc[3] = {C[1], C[4], C[7]};
        const rcal_real_t ex = -vec3_dot(yc, zt);
        const rcal_real_t ey = vec3_dot(xc, zt);
        r->et[3] = weight * ex;
        r->et[4] = weight * ey;
        r->rotation2 = ex * ex + ey * ey;
    } else {
        r->et[3] = RCAL_REAL_C(0.0);
        r->et[4] = RCAL_REAL_C(0.0);
        r->rotation2 = RCAL_REAL_C(0.0);
    }
    if (g < 6U) {
        r->et[5] = RCAL_REAL_C(0.0);
    }
}

/* The two 6 x 6 kernels of a step. Every shape goes through them (see dls_factor), so
 * there is one copy of each, unrolled completely by gcc: about 2 KiB of Thumb-2.
 * restrict: their outputs are workspace scratch that never overlaps the inputs, and
 * saying so keeps the compiler from reloading inputs after every store. */

/* Lower triangle of A = R R^T for the six rows R[r][0..6). */
static void gram6(const rcal_real_t* const* const rows, rcal_real_t* const restrict A)
{
    RCAL_UNROLL
    for (uint32_t r = 0U; r < DIM_MAX; ++r) {
        RCAL_UNROLL
        for (uint32_t c = 0U; c <= r; ++c) {
            rcal_real_t s = rows[r][0] * rows[c][0];
            RCAL_UNROLL
            for (uint32_t j = 1U; j < DIM_MAX; ++j) {
                s += rows[r][j] * rows[c][j];
            }
            A[DIM_MAX * r + c] = s;
        }
    }
}

/* out[0..6) = R^T x for the six rows R[r][0..6). */
static void transposed_times6(const rcal_real_t* const* const rows, const rcal_real_t* const restrict x,
                              rcal_real_t* const restrict out)
{
    RCAL_UNROLL
    for (uint32_t j = 0U; j < DIM_MAX; ++j) {
        rcal_real_t s = rows[0][j] * x[0];
        RCAL_UNROLL
        for (uint32_t r = 1U; r < DIM_MAX; ++r) {
            s += rows[r][j] * x[r];
        }
        out[j] = s;
    }
}

/* L D L^T = A + lambda2 I (L unit lower triangular) for the 6 x 6 matrix whose lower
 * triangle (with the diagonal) is in M (row stride DIM_MAX); smaller systems arrive
 * padded with identity rows (see dls_factor). The factor goes where A is not: L_ij
 * (i > j) into M[j][i], the strict upper triangle, and 1 / D_i into dinv[i]; so A
 * survives for a second, damped factorisation, in one array. LDL^T rather than
 * Cholesky: the same flops without the six square roots (14 cycles each on a
 * Cortex-M4F, as a division). Returns 0 when a pivot is not positive (or NaN). */
static int ldlt6(rcal_real_t* const restrict M, const rcal_real_t lambda2, rcal_real_t* const restrict dinv)
{
    RCAL_UNROLL
    for (uint32_t i = 0U; i < DIM_MAX; ++i) {
        rcal_real_t w[DIM_MAX]; /* row i of L D */
        rcal_real_t d = M[DIM_MAX * i + i] + lambda2;
        RCAL_UNROLL
        for (uint32_t j = 0U; j < i; ++j) {
            rcal_real_t s = M[DIM_MAX * i + j];
            RCAL_UNROLL
            for (uint32_t k = 0U; k < j; ++k) {
                s -= w[k] * M[DIM_MAX * k + j];
            }
            w[j] = s;
            const rcal_real_t l = s * dinv[j];
            M[DIM_MAX * j + i] = l;
            d -= s * l;
        }
        if (!(d > RCAL_REAL_C(0.0))) {
            return 0;
        }
        dinv[i] = RCAL_REAL_C(1.0) / d;
    }
    return 1;
}

/* trace(A^-1) = sum of 1 / eigenvalue, for the factor ldlt6 left: with Y = L^-1,
 * A^-1 = Y^T D^-1 Y, so trace(A^-1) = sum_i |row i of Y|^2 / D_i. It brackets the
 * smallest eigenvalue: 1 / trace(A^-1) <= lambda_min <= m / trace(A^-1) (the smallest
 * pivot, another by-product, only bounds it from above and can miss a singularity by
 * orders of magnitude). Rows of Y (unit lower triangular) by forward substitution;
 * Y is a local the compiler keeps in registers. */
static rcal_real_t inverse_trace6(const rcal_real_t* const restrict M, const rcal_real_t* const restrict dinv)
{
    rcal_real_t Y[DIM_MAX * DIM_MAX] = {RCAL_REAL_C(0.0)};
    rcal_real_t trace = dinv[0];
    RCAL_UNROLL
    for (uint32_t i = 1U; i < DIM_MAX; ++i) {
        rcal_real_t row = RCAL_REAL_C(1.0);
        RCAL_UNROLL
        for (uint32_t j = 0U; j < i; ++j) {
            rcal_real_t s = M[DIM_MAX * j + i]; /* L_ij, times Y_jj = 1 */
            RCAL_UNROLL
            for (uint32_t k = j + 1U; k < i; ++k) {
                s += M[DIM_MAX * k + i] * Y[DIM_MAX * k + j];
            }
            Y[DIM_MAX * i + j] = -s;
            row += s * s;
        }
        trace += row * dinv[i];
    }
    return trace;
}

/* Solves L D L^T x = b in place (b becomes x), L and D as ldlt6 left them. */
static void ldlt6_solve(const rcal_real_t* const restrict M, const rcal_real_t* const restrict dinv,
                        rcal_real_t* const restrict b)
{
    RCAL_UNROLL
    for (uint32_t i = 1U; i < DIM_MAX; ++i) {
        rcal_real_t s = b[i];
        RCAL_UNROLL
        for (uint32_t k = 0U; k < i; ++k) {
            s -= M[DIM_MAX * k + i] * b[k];
        }
        b[i] = s;
    }
    RCAL_UNROLL
    for (uint32_t t = 0U; t < DIM_MAX; ++t) {
        const uint32_t i = DIM_MAX - 1U - t;
        rcal_real_t s = b[i] * dinv[i];
        RCAL_UNROLL
        for (uint32_t k = i + 1U; k < DIM_MAX; ++k) {
            s -= M[DIM_MAX * i + k] * b[k];
        }
        b[i] = s;
    }
}

/* a[0..k) . b[0..k) */
static rcal_real_t dot6(const rcal_real_t* const a, const rcal_real_t* const b, const uint32_t k)
{
    rcal_real_t s = RCAL_REAL_C(0.0);
    for (uint32_t i = 0U; i < k; ++i) {
        s += a[i] * b[i];
    }
    return s;
}

/* sum over r < g of rows[r][j] * x[r] */
static rcal_real_t dot_column(const rcal_real_t* const rows[DIM_MAX], const uint32_t j, const rcal_real_t* const x,
                              const uint32_t g)
{
    rcal_real_t s = RCAL_REAL_C(0.0);
    for (uint32_t r = 0U; r < g; ++r) {
        s += rows[r][j] * x[r];
    }
    return s;
}

static void zero(rcal_real_t* const v, const uint32_t n)
{
    for (uint32_t j = 0U; j < n; ++j) {
        v[j] = RCAL_REAL_C(0.0);
    }
}

/* What one Newton step found out about the system, for the diagnostics and status. */
typedef struct {
    rcal_real_t sigma2;   /* 1 / trace(A^-1) of the undamped system (0 if singular) */
    rcal_real_t lambda2;  /* damping used */
    int damped;
    int near_singular;    /* sigma estimate below singular_threshold */
} step_info_t;

/* A factorised 6 x 6 system (see dls_factor): the rows it was built from and the
 * inverse pivots 1 / D_i (L itself is in data->scratch_normal). */
typedef struct {
    const rcal_real_t* const* rows;
    const rcal_real_t* padded_rows[DIM_MAX];
    rcal_real_t dinv[DIM_MAX];
    int wide;
    int direct;
    int ok;
} factor_t;

static const rcal_real_t zero_row[DIM_MAX] = {RCAL_REAL_C(0.0)};

/* Factorises the damped least-squares system for the task rows task[0..g) (position
 * rows of J, then the weighted rotation rows; n entries each).
 * The normal matrix is m x m, m = min(G, n) <= 6, always held as 6 x 6 so that the
 * kernels have constant bounds: J J^T (G <= n) from the task rows, zero rows standing
 * in for missing ones and columns 6..n-1 (7- and 8-joint arms) added in a short loop;
 * J^T J (G > n, so n <= 5) as the row Gram of a transposed, zero-padded copy. Unused
 * rows of the 6 x 6 system become identity rows with zero right-hand sides, so their
 * unknowns come out 0 and leave the others alone. */
static void dls_factor(const rcal_real_t* const task[DIM_MAX], const uint32_t g, const uint32_t n,
                       const rcal_real_t enorm2, const rcal_correction_config_t* const config,
                       rcal_correction_data_t* const data, factor_t* const f, step_info_t* const info)
{
    rcal_real_t* const M = data->scratch_normal; /* normal matrix (lower) and its factor (upper) */
    rcal_real_t* const pad = data->scratch_padded;
    info->sigma2 = RCAL_REAL_C(0.0);
    info->lambda2 = RCAL_REAL_C(0.0);
    info->damped = 0;
    info->near_singular = 0;
    f->ok = 0;
    if ((g > DIM_MAX) || (n > (uint32_t)RCAL_MAX_JOINTS)) {
        return; /* unreachable; tells the compiler the bounds */
    }
    const int wide = (g <= n) ? 1 : 0;
    const uint32_t m = wide ? g : n;
    const int direct = wide && (n >= DIM_MAX); /* the task rows themselves, no copy */
    f->wide = wide;
    f->direct = direct;
    /* G = 6, n >= 6 (the common case) uses task as it is, which lets the compiler see
     * where the six rows are. */
    const rcal_real_t* const* rows = ((g == DIM_MAX) && direct) ? task : f->padded_rows;
    f->rows = rows;
    if ((g < DIM_MAX) && direct) {
        for (uint32_t r = 0U; r < DIM_MAX; ++r) {
            f->padded_rows[r] = (r < g) ? task[r] : zero_row;
        }
    } else if (!direct) {
        /* pad = the task rows (wide) or their transpose, zero-padded to 6 x 6 */
        for (uint32_t i = 0U; i < DIM_MAX * DIM_MAX; ++i) {
            pad[i] = RCAL_REAL_C(0.0);
        }
        for (uint32_t r = 0U; r < g; ++r) {
            for (uint32_t j = 0U; j < n; ++j) {
                pad[wide ? (DIM_MAX * r + j) : (DIM_MAX * j + r)] = task[r][j];
            }
        }
        for (uint32_t r = 0U; r < DIM_MAX; ++r) {
            f->padded_rows[r] = &pad[DIM_MAX * r];
        }
    } else {
        /* G = 6, n >= 6: rows is task */
    }
    gram6(rows, M);
    for (uint32_t j = DIM_MAX; j < n; ++j) {
        for (uint32_t r = 0U; r < g; ++r) {
            for (uint32_t c = 0U; c <= r; ++c) {
                M[DIM_MAX * r + c] += task[r][j] * task[c][j];
            }
        }
    }
    for (uint32_t i = m; i < DIM_MAX; ++i) {
        M[DIM_MAX * i + i] = RCAL_REAL_C(1.0); /* the rest of row and column i is 0 */
    }
    int ok = ldlt6(M, RCAL_REAL_C(0.0), f->dinv);
    /* The identity rows add 1 each to the trace. */
    const rcal_real_t trace = ok ? (inverse_trace6(M, f->dinv) - (rcal_real_t)(DIM_MAX - m)) : RCAL_REAL_C(0.0);
    const rcal_real_t sigma2 = (trace > RCAL_REAL_C(0.0)) ? (RCAL_REAL_C(1.0) / trace) : RCAL_REAL_C(0.0);
    /* Damping (Nakamura & Hanafusa 1986; Chiaverini 1997's smooth rule): lambda^2 =
     * eps^2 - sigma^2 below eps, 0 above, so it grows smoothly from 0 to eps at a
     * singularity, and a step's component along the weakest direction, e_s sigma /
     * (sigma^2 + lambda^2) = e_s sigma / eps^2, is at most |e| / eps. eps follows the
     * residual, eps = |e| / max_step: damping starts only where an undamped step would be
     * longer than max_step [rad], and fades as |e| does, so near a singular but reachable
     * target the iteration stays Newton's, quadratic (as the Levenberg-Marquardt rule
     * lambda ~ |e| of Yamashita & Fukushima 2001 / Fan & Yuan 2005); singular_threshold
     * is its floor, the regularisation at an exact singularity. Both in m/rad, as sigma of
     * the weighted task Jacobian. */
    const rcal_real_t floor2 = config->singular_threshold * config->singular_threshold;
    const rcal_real_t step2 = config->max_step * config->max_step;
    const rcal_real_t eps2 = (enorm2 > floor2 * step2) ? (enorm2 / step2) : floor2;
    info->sigma2 = sigma2;
    if (sigma2 < eps2) {
        info->lambda2 = eps2 - sigma2;
        info->damped = 1;
        info->near_singular = sigma2 < floor2;
        ok = ldlt6(M, info->lambda2, f->dinv);
    }
    f->ok = ok;
}

/* The step dq[0..n) of the factorised system f for the residual et[0..g): zero when
 * f is exactly singular (no damping configured). */
static void dls_solve(const factor_t* const f, const rcal_real_t* const task[DIM_MAX], const uint32_t g,
                      const uint32_t n, const rcal_real_t* const et, const rcal_correction_data_t* const data,
                      rcal_real_t* const dq)
{
    rcal_real_t x[DIM_MAX] = {RCAL_REAL_C(0.0)};
    rcal_real_t y[DIM_MAX];
    if (!f->ok || (g > DIM_MAX) || (n > (uint32_t)RCAL_MAX_JOINTS)) {
        zero(dq, n); /* exactly singular and no damping configured: no step at all */
        return;
    }
    const rcal_real_t* const* const rows = f->rows;
    if (f->wide) {
        RCAL_UNROLL
        for (uint32_t i = 0U; i < DIM_MAX; ++i) {
            x[i] = et[i]; /* 0 from g on, the right-hand sides of the identity rows */
        }
    } else {
        for (uint32_t i = 0U; i < n; ++i) {
            x[i] = dot6(rows[i], et, g);
        }
    }
    ldlt6_solve(data->scratch_normal, f->dinv, x);
    if (!f->wide) {
        for (uint32_t j = 0U; j < n; ++j) {
            dq[j] = x[j];
        }
        return;
    }
    /* dq = J^T y: the minimum-norm solution when n > G. */
    if (f->direct) {
        transposed_times6(rows, x, dq); /* n >= 6 entries */
        for (uint32_t j = DIM_MAX; j < n; ++j) {
            dq[j] = dot_column(task, j, x, g);
        }
    } else {
        transposed_times6(rows, x, y);
        for (uint32_t j = 0U; j < n; ++j) {
            dq[j] = y[j];
        }
    }
}

/* The task rows at the current pose: rows[0..2] are J's position rows, rows[3..g) the
 * weighted rotation rows (G = 6: J's angular rows; G = 5: their components about the
 * tool x and y axes) written into rot. */
static void task_rows(const rcal_data_t* const kin, const uint32_t g, const uint32_t n, const rcal_real_t weight,
                      rcal_real_t rot[3][RCAL_MAX_JOINTS], const rcal_real_t* rows[DIM_MAX])
{
    const rcal_real_t* const J = kin->world_J_tool;
    rows[0] = &J[0 * RCAL_JACOBIAN_STRIDE];
    rows[1] = &J[1 * RCAL_JACOBIAN_STRIDE];
    rows[2] = &J[2 * RCAL_JACOBIAN_STRIDE];
    const rcal_real_t* const wx = &J[3 * RCAL_JACOBIAN_STRIDE];
    const rcal_real_t* const wy = &J[4 * RCAL_JACOBIAN_STRIDE];
    const rcal_real_t* const wz = &J[5 * RCAL_JACOBIAN_STRIDE];
    if (g == 6U) {
        for (uint32_t j = 0U; j < n; ++j) {
            rot[0][j] = weight * wx[j];
            rot[1][j] = weight * wy[j];
            rot[2][j] = weight * wz[j];
        }
    } else if (g == 5U) {
        const rcal_real_t* const R = kin->world_T_tool.R;
        const rcal_real_t x[3] = {weight * R[0], weight * R[3], weight * R[6]};
        const rcal_real_t y[3] = {weight * R[1], weight * R[4], weight * R[7]};
        for (uint32_t j = 0U; j < n; ++j) {
            rot[0][j] = x[0] * wx[j] + x[1] * wy[j] + x[2] * wz[j];
            rot[1][j] = y[0] * wx[j] + y[1] * wy[j] + y[2] * wz[j];
        }
    } else {
        /* G = 3: position rows only. */
    }
    rows[3] = rot[0];
    rows[4] = rot[1];
    rows[5] = rot[2];
}

/* |et|^2, the weighted residual norm the correction minimises [m^2]. */
static rcal_real_t norm2(const residual_t* const r)
{
    rcal_real_t s = RCAL_REAL_C(0.0);
    RCAL_UNROLL
    for (uint32_t i = 0U; i < DIM_MAX; ++i) {
        s += r->et[i] * r->et[i];
    }
    return s;
}

static int within_tolerance(const residual_t* const r, const rcal_correction_config_t* const config,
                            const uint32_t g)
{
    const rcal_real_t tp = config->position_tolerance;
    const rcal_real_t tr = config->rotation_tolerance;
    return (r->position2 <= tp * tp) && ((g == 3U) || (r->rotation2 <= tr * tr));
}

static rcal_status_t count(rcal_correction_counters_t* const counters, const rcal_status_t status)
{
    counters->corrections++;
    switch (status) {
    case RCAL_OK:
        counters->converged++;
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
    case RCAL_E_ARG:
    case RCAL_E_NONFINITE:
    case RCAL_E_RANGE:
    case RCAL_E_MSG_FORMAT:
    case RCAL_E_MSG_VERSION:
    case RCAL_E_MSG_AUTH:
    case RCAL_E_MSG_REPLAY:
    case RCAL_E_MSG_ROBOT:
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
    rcal_data_t* const kin = &data->kinematics;
    /* Both chains at q_d, one set of sines and cosines: the target, and where the
     * calibrated robot is before any correction. */
    if (rcal_compute_fk_pair(&cal->calibrated, kin, &cal->nominal, q_d, &data->world_T_target) != RCAL_OK) {
        return count(&data->counters, RCAL_E_NONFINITE);
    }
    /* The iterate; q_c (which may be q_d) is written only at the end, so q_d stays
     * readable until then. */
    /* The current (best) iterate and the trial, swapped by pointer on acceptance. */
    rcal_real_t q_store[2][RCAL_MAX_JOINTS];
    residual_t r_store[2];
    rcal_real_t* q = q_store[0];
    rcal_real_t* trial = q_store[1];
    residual_t* r = &r_store[0];
    residual_t* rt = &r_store[1];
    for (uint32_t i = 0U; i < n; ++i) {
        q[i] = q_d[i];
    }
    residual(&data->world_T_target, &kin->world_T_tool, g, config->rotation_weight, r);
    rcal_real_t best2 = norm2(r);

    rcal_real_t rot[3][RCAL_MAX_JOINTS];
    const rcal_real_t* rows[DIM_MAX];
    step_info_t info = {RCAL_REAL_C(0.0), RCAL_REAL_C(0.0), 0, 0};
    factor_t factor;
    rcal_real_t dq[RCAL_MAX_JOINTS];
    rcal_real_t scale = RCAL_REAL_C(1.0); /* of dq, the step being tried */
    int retry = 0;    /* the last trial was rejected: try half of it, same direction */
    int reusable = 0; /* the last step factorised afresh, undamped, G <= n */
    int singular = 0; /* any step of this call was near a singularity: the cause whatever came after */
    int clamped = 0;  /* any step of this call was shortened to stay within the bound */
    int limited = 0;  /* the last step was shortened (no chord step after it) */
    int converged = 0;
    uint32_t steps = 0U;
    /* q is the best iterate so far by the weighted residual norm |r.et| (q_d is iterate
     * 0): a trial is accepted only if it is no worse, so q_c can never be worse than q_d
     * whatever the Jacobian or the linearisation did (a monotone safeguard, as the
     * step-halving of damped Newton methods; Deuflhard, Newton Methods for Nonlinear
     * Problems, Sec. 3.1). */
    for (uint32_t k = 0U; k <= (uint32_t)RCAL_CORRECTION_MAX_ITERATIONS; ++k) {
        if (within_tolerance(r, config, g)) {
            converged = 1;
            break;
        }
        if (k >= config->max_iterations) {
            break;
        }
        if (retry) {
            scale *= RCAL_REAL_C(0.5);
        } else {
            /* A chord step solves the last step's system again with the new residual: J
             * and its factorisation are still in kin and data. Only after a fresh,
             * undamped, full-length step, where the residual left is the small
             * second-order remainder that a chord step reduces as far as a Newton step
             * would. */
            const int chord = config->chord_steps && reusable && !limited;
            reusable = 0;
            if (!chord) {
                rcal_compute_jacobian_from_fk(&cal->calibrated, kin);
                task_rows(kin, g, n, config->rotation_weight, rot, rows);
                dls_factor(rows, g, n, best2, config, data, &factor, &info);
                singular |= info.near_singular;
                /* G > n: the chord iteration would settle where J(q_first)^T e = 0, not
                 * at the least-squares optimum J(q)^T e = 0. */
                reusable = !info.damped && (g <= n);
            }
            dls_solve(&factor, rows, g, n, r->et, data, dq);
            if ((g > n) && !info.damped) {
                rcal_real_t largest = RCAL_REAL_C(0.0);
                for (uint32_t i = 0U; i < n; ++i) {
                    const rcal_real_t a = RCAL_FABS(dq[i]);
                    largest = (a > largest) ? a : largest;
                }
                if (largest <= config->step_tolerance) {
                    converged = 1;
                    break;
                }
            }
            /* The bound as a uniform scale of the whole step: the largest t <= 1 that
             * keeps every joint of q + t dq within it. Clipping joints one by one
             * would turn the step away from the solve's direction, towards where the
             * linearisation says nothing. q is within the bound, so 0 <= t <= 1. */
            scale = RCAL_REAL_C(1.0);
            for (uint32_t i = 0U; i < n; ++i) {
                const rcal_real_t bound = cal->max_correction[i];
                const rcal_real_t d = q[i] + dq[i] - q_d[i];
                if (RCAL_FABS(d) > bound) {
                    const rcal_real_t room = ((dq[i] > RCAL_REAL_C(0.0)) ? bound : -bound) - (q[i] - q_d[i]);
                    const rcal_real_t t = room / dq[i];
                    scale = (t < scale) ? t : scale;
                }
            }
            scale = (scale > RCAL_REAL_C(0.0)) ? scale : RCAL_REAL_C(0.0);
            limited = scale < RCAL_REAL_C(1.0);
            clamped |= limited;
        }
        for (uint32_t i = 0U; i < n; ++i) {
            /* The clip only catches rounding of t: the bound holds exactly. */
            const rcal_real_t bound = cal->max_correction[i];
            const rcal_real_t d = (q[i] + scale * dq[i]) - q_d[i];
            trial[i] = q_d[i] + ((d > bound) ? bound : ((d < -bound) ? -bound : d));
        }
        steps++;
        /* The joint frames only if a Newton step may come next (it needs them for its
         * Jacobian); the residual needs the tool alone. */
        const int newton_next = (steps < config->max_iterations) && !(config->chord_steps && reusable && !limited);
        const rcal_status_t fk = newton_next ? rcal_compute_fk_near(&cal->calibrated, kin, trial)
                                             : rcal_compute_tool_near(&cal->calibrated, kin, trial);
        if (fk != RCAL_OK) {
            retry = 1; /* an absurd input overflowed there: never returned */
            reusable = 0;
            continue;
        }
        residual(&data->world_T_target, &kin->world_T_tool, g, config->rotation_weight, rt);
        const rcal_real_t trial2 = norm2(rt);
        /* Rejects NaN too. */
        if (trial2 <= best2) {
            best2 = trial2;
            rcal_real_t* const qs = q;
            q = trial;
            trial = qs;
            residual_t* const rs = r;
            r = rt;
            rt = rs;
            retry = 0;
        } else {
            retry = 1;
            reusable = 0;
        }
    }
    /* q is finite (the forward kinematics checked it); only an overflow (prismatic
     * values near the float range) makes the residual non-finite. */
    if (!real_is_finite(r->position2) || !real_is_finite(r->rotation2)) {
        return count(&data->counters, RCAL_E_NONFINITE);
    }
    rcal_real_t largest = RCAL_REAL_C(0.0);
    for (uint32_t i = 0U; i < n; ++i) {
        const rcal_real_t a = RCAL_FABS(q[i] - q_d[i]); /* before q_c[i], which may be q_d[i] */
        largest = (a > largest) ? a : largest;
        q_c[i] = q[i];
    }
    data->iterations = steps;
    data->position_error = RCAL_SQRT(r->position2);
    data->rotation_error = RCAL_SQRT(r->rotation2);
    data->sigma_estimate = RCAL_SQRT(info.sigma2);
    data->damping = RCAL_SQRT(info.lambda2);
    data->max_correction = largest;
    if (converged) {
        return count(&data->counters, RCAL_OK);
    }
    if (singular) {
        return count(&data->counters, RCAL_E_SINGULAR);
    }
    return count(&data->counters, clamped ? RCAL_E_CLAMPED : RCAL_E_NOT_CONVERGED);
}

rcal_status_t rcal_compute_corrected_fk(const rcal_calibration_t* const cal, rcal_data_t* const data,
                                        const rcal_real_t* const q)
{
    RCAL_ASSERT((cal != NULL) && (data != NULL) && (q != NULL));
    return rcal_compute_fk(&cal->calibrated, data, q);
}
