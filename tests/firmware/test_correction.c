/* Joint correction against independent truth: a nominal chain, a "true robot" made
 * from it by known random link errors (mm / mrad), a calibration equal to the truth;
 * the corrected commands must put the TRUE robot (its double-precision 4x4 product,
 * tests/support) on the pose the nominal robot promised. Plus singular configurations,
 * the clamp, invalid input, counters and guard words. */
#include <math.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_models.h"

#define PI 3.14159265358979323846
#define GUARDS 4

typedef struct {
    const rcal_test_dh_t* rows;
    uint32_t n;
    double tool_z; /* tool offset along the last z axis [m] */
} arm_t;

static const arm_t puma6 = {rcal_test_puma560, 6, 0.05};
static const arm_t seed5 = {rcal_test_seed5, 5, 0.161};
static const arm_t iiwa7 = {rcal_test_iiwa7, 7, 0.1};
/* Universal Robots' published standard D&H of the UR5 (tests/data/robots/ur5.yaml). */
static const rcal_test_dh_t ur5_rows[6] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.089159, 0.0, PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.0, -0.425, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, -0.39225, 0.0},    {RCAL_JOINT_REVOLUTE, 0.0, 0.10915, 0.0, PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.09465, 0.0, -PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.0823, 0.0, 0.0},
};
static const arm_t ur5 = {ur5_rows, 6, 0.05};

typedef struct {
    rcal_test_chain_t nominal;
    rcal_test_chain_t truth;
    rcal_model_t robot;
    rcal_calibration_t cal;
    rcal_correction_config_t config;
    rcal_correction_data_t data;
    uint32_t guard[GUARDS];
    rcal_data_t kin; /* for the tests' own Jacobians */
} fixture_t;

static fixture_t fixture;
static const uint32_t hash[2] = {0xCAFEF00DU, 0x0BADC0DEU};

/* Output buffer: q_c and, right behind its n entries, guard values. */
typedef struct {
    rcal_real_t q[RCAL_MAX_JOINTS + GUARDS];
} out_t;

static const rcal_real_t guard_value = RCAL_REAL_C(12345.0);

static void guard_out(out_t* out, const uint32_t n)
{
    for (uint32_t i = 0; i < RCAL_MAX_JOINTS + GUARDS; ++i) {
        out->q[i] = guard_value;
    }
    (void)n;
}

static void check_out_guards(const out_t* out, const uint32_t n)
{
    for (uint32_t i = n; i < RCAL_MAX_JOINTS + GUARDS; ++i) {
        assert_memory_equal(&out->q[i], &guard_value, sizeof(guard_value));
    }
    for (int i = 0; i < GUARDS; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
}

/* A fresh fixture: arm's nominal chain, a true robot with link errors up to
 * error_length [m] and error_angle [rad] per axis, the calibration = truth. */
static void load_arm(const arm_t* arm, const uint32_t g, const uint64_t seed, const double error_length,
                     const double error_angle)
{
    memset(&fixture, 0, sizeof(fixture));
    rcal_test_mat4_t tool;
    rcal_test_mat4_trans(0.0, 0.0, arm->tool_z, &tool);
    rcal_test_chain_from_dh(&fixture.nominal, arm->rows, arm->n, NULL, &tool);
    uint64_t rng = seed;
    rcal_test_chain_perturb(&fixture.nominal, &rng, error_length, error_angle, &fixture.truth);
    rcal_test_calibration(&fixture.cal, &fixture.robot, &fixture.nominal, &fixture.truth, g, hash);
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    assert_int_equal(rcal_calibration_validate(&fixture.cal, &fixture.robot, hash, &limits), RCAL_OK);
    rcal_correction_config_init(&fixture.config);
    assert_int_equal(rcal_correction_config_validate(&fixture.config), RCAL_OK);
    rcal_correction_data_init(&fixture.data, &fixture.robot);
    rcal_data_init(&fixture.kin, &fixture.robot);
    for (int i = 0; i < GUARDS; ++i) {
        fixture.guard[i] = RCAL_GUARD_WORD;
    }
}

static void random_q(uint64_t* rng, rcal_real_t* q)
{
    for (uint32_t i = 0; i < fixture.robot.joint_count; ++i) {
        q[i] = (rcal_real_t)((fixture.robot.joint_type[i] == RCAL_JOINT_REVOLUTE) ? rcal_test_uniform(rng, -PI, PI)
                                                                                 : rcal_test_uniform(rng, -0.3, 0.3));
    }
}

/* Smallest eigenvalue of the symmetric m x m matrix A (destroyed), cyclic Jacobi. */
static double min_eigenvalue(double A[6][6], const int m)
{
    for (int sweep = 0; sweep < 50; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < m; ++p) {
            for (int q = p + 1; q < m; ++q) {
                off += A[p][q] * A[p][q];
            }
        }
        if (off < 1e-40) {
            break;
        }
        for (int p = 0; p < m; ++p) {
            for (int q = p + 1; q < m; ++q) {
                if (fabs(A[p][q]) < 1e-300) {
                    continue;
                }
                const double theta = (A[q][q] - A[p][p]) / (2.0 * A[p][q]);
                const double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                const double c = 1.0 / sqrt(t * t + 1.0);
                const double s = t * c;
                for (int k = 0; k < m; ++k) { /* A = A G */
                    const double akp = A[k][p];
                    const double akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < m; ++k) { /* A = G^T A */
                    const double apk = A[p][k];
                    const double aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    double smallest = A[0][0];
    for (int i = 1; i < m; ++i) {
        smallest = fmin(smallest, A[i][i]);
    }
    return smallest;
}

/* The task Jacobian of the calibrated chain at q, in double: position rows, then the
 * rotation rows G uses (G = 5: about the tool x and y axes), weighted as configured. */
static void task_jacobian(const rcal_real_t* q, const uint32_t g, double T[6][RCAL_MAX_JOINTS])
{
    assert_int_equal(rcal_compute_jacobian(&fixture.cal.calibrated, &fixture.kin, q), RCAL_OK);
    const uint32_t n = fixture.robot.joint_count;
    const rcal_real_t* J = fixture.kin.world_J_tool;
    const rcal_real_t* R = fixture.kin.world_T_tool.R;
    const double w = (double)fixture.config.rotation_weight;
    for (uint32_t j = 0; j < n; ++j) {
        for (int r = 0; r < 6; ++r) {
            T[r][j] = (double)J[r * RCAL_JACOBIAN_STRIDE + (int)j] * (r >= 3 ? w : 1.0);
        }
        if (g == 5U) {
            const double wx = T[3][j];
            const double wy = T[4][j];
            const double wz = T[5][j];
            T[3][j] = (double)R[0] * wx + (double)R[3] * wy + (double)R[6] * wz;
            T[4][j] = (double)R[1] * wx + (double)R[4] * wy + (double)R[7] * wz;
        }
    }
}

/* Smallest singular value of the weighted task Jacobian at q [m/rad]. */
static double sigma_min(const rcal_real_t* q, const uint32_t g)
{
    double T[6][RCAL_MAX_JOINTS];
    task_jacobian(q, g, T);
    const uint32_t n = fixture.robot.joint_count;
    const int wide = g <= n;
    const int m = (int)(wide ? g : n);
    double A[6][6];
    for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) {
            double s = 0.0;
            for (uint32_t k = 0; k < (wide ? n : g); ++k) {
                s += wide ? T[a][k] * T[b][k] : T[k][a] * T[k][b];
            }
            A[a][b] = s;
        }
    }
    return sqrt(fmax(min_eigenvalue(A, m), 0.0));
}

/* Angle between two rotations (row-major 4x4 blocks), accurate for small angles. */
static double rotation_angle(const rcal_test_mat4_t* a, const rcal_test_mat4_t* b)
{
    double E[3][3];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            E[r][c] = a->m[4 * r] * b->m[4 * c] + a->m[4 * r + 1] * b->m[4 * c + 1] + a->m[4 * r + 2] * b->m[4 * c + 2];
        }
    }
    const double v[3] = {E[2][1] - E[1][2], E[0][2] - E[2][0], E[1][0] - E[0][1]};
    return atan2(0.5 * sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 0.5 * (E[0][0] + E[1][1] + E[2][2] - 1.0));
}

static double axis_angle(const rcal_test_mat4_t* a, const rcal_test_mat4_t* b)
{
    const double za[3] = {a->m[2], a->m[6], a->m[10]};
    const double zb[3] = {b->m[2], b->m[6], b->m[10]};
    const double x[3] = {za[1] * zb[2] - za[2] * zb[1], za[2] * zb[0] - za[0] * zb[2], za[0] * zb[1] - za[1] * zb[0]};
    return atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), za[0] * zb[0] + za[1] * zb[1] + za[2] * zb[2]);
}

/* Where the nominal robot promised to be at q_d, and where the TRUE robot is at q_c:
 * position error [m] and the rotation error G measures [rad]. */
static void truth_error(const rcal_real_t* q_d, const rcal_real_t* q_c, const uint32_t g, double* position,
                        double* rotation)
{
    double qd[RCAL_MAX_JOINTS];
    double qc[RCAL_MAX_JOINTS];
    for (uint32_t i = 0; i < fixture.robot.joint_count; ++i) {
        qd[i] = (double)q_d[i];
        qc[i] = (double)q_c[i];
    }
    rcal_test_mat4_t promised;
    rcal_test_mat4_t reached;
    rcal_test_chain_fk(&fixture.nominal, qd, &promised);
    rcal_test_chain_fk(&fixture.truth, qc, &reached);
    const double d[3] = {promised.m[3] - reached.m[3], promised.m[7] - reached.m[7], promised.m[11] - reached.m[11]};
    *position = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    *rotation = (g == 6U) ? rotation_angle(&promised, &reached) : (g == 5U) ? axis_angle(&promised, &reached) : 0.0;
}

/* The weighted task-space error the correction minimises, measured on the TRUE robot
 * by the independent product: |dp|^2 + w^2 sin^2(angle) [m^2] (sin(angle) is the norm
 * of the rotation part the correction uses, for G = 5 and 6 alike). */
static double truth_norm2(const rcal_real_t* q_d, const rcal_real_t* q_c, const uint32_t g)
{
    double p = 0.0;
    double r = 0.0;
    truth_error(q_d, q_c, g, &p, &r);
    const double w = (double)fixture.config.rotation_weight * sin(r);
    return p * p + w * w;
}

/* Over `configs` random configurations, every one, singular or not: q_c is finite,
 * within the bound and never worse than q_d on the TRUE robot (the calibration is the
 * truth); a converged row puts the true robot on the nominal target, 1e-6 mm (double) /
 * 1e-2 mm (float); every row whose smallest singular value is at least min_sigma
 * [m/rad] (an undamped correction of a few mm is then well within the 5 deg bound)
 * converges; a row called singular has a Jacobian near a singularity. The default
 * configuration, except for small arms, whose threshold an integrator scales with the
 * robot. */
typedef void adjust_fn(rcal_correction_config_t* config);

static void check_against_truth_adjusted(const arm_t* arm, const uint32_t g, const uint64_t seed, const int configs,
                                         const double min_sigma, const double error, adjust_fn* const adjust)
{
    load_arm(arm, g, seed, error, error);
    if (adjust != NULL) {
        adjust(&fixture.config);
        assert_int_equal(rcal_correction_config_validate(&fixture.config), RCAL_OK);
    }
    if (min_sigma / sqrt(6.0) <= (double)fixture.config.singular_threshold) {
        fixture.config.singular_threshold = (rcal_real_t)(min_sigma / 2.5);
    }
    uint64_t rng = seed * 7919U + 1U;
    const uint32_t n = arm->n;
    const double tol = RCAL_TOL(1e-9, 1e-5);
    const double slack = RCAL_TOL(1e-24, 1e-13); /* rounding of |e|^2 near convergence */
    double worst_p = 0.0;
    double worst_r = 0.0;
    double worst_before = 0.0;
    double worst_ratio = 0.0; /* |e(q_c)| / |e(q_d)| on the true robot */
    int away = 0;             /* rows with sigma_min >= min_sigma */
    int status_count[4] = {0, 0, 0, 0};
    for (int k = 0; k < configs; ++k) {
        rcal_real_t q_d[RCAL_MAX_JOINTS];
        random_q(&rng, q_d);
        const double sigma = sigma_min(q_d, g);
        out_t out;
        guard_out(&out, n);
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
        check_out_guards(&out, n);
        for (uint32_t i = 0; i < n; ++i) {
            assert_true(isfinite((double)out.q[i]));
            assert_true(fabs((double)out.q[i] - (double)q_d[i]) <=
                        (double)fixture.cal.max_correction[i] + RCAL_TOL(1e-15, 4e-7)); /* q_d + bound, rounded */
        }
        const double before2 = truth_norm2(q_d, q_d, g);
        const double after2 = truth_norm2(q_d, out.q, g);
        if (!(after2 <= before2 + slack)) {
            print_error("config %d: status %s, worse than q_d: %.6g > %.6g m\n", k, rcal_status_str(s), sqrt(after2),
                        sqrt(before2));
        }
        assert_true(after2 <= before2 + slack);
        worst_ratio = fmax(worst_ratio, sqrt(after2 / before2));
        double p = 0.0;
        double r = 0.0;
        truth_error(q_d, q_d, g, &p, &r);
        worst_before = fmax(worst_before, p);
        if (sigma >= min_sigma) {
            ++away;
            if (s != RCAL_OK) {
                print_error("config %d: status %s, %u trials, position error %.3g m, sigma %.4g\n", k,
                            rcal_status_str(s), fixture.data.iterations, (double)fixture.data.position_error, sigma);
            }
            assert_int_equal(s, RCAL_OK);
        }
        switch (s) {
        case RCAL_OK:
            truth_error(q_d, out.q, g, &p, &r);
            worst_p = fmax(worst_p, p);
            worst_r = fmax(worst_r, r);
            status_count[0]++;
            break;
        case RCAL_E_SINGULAR:
            /* the estimate <= singular_threshold somewhere within the bound of q_d */
            assert_true(sigma < 0.05);
            status_count[1]++;
            break;
        case RCAL_E_CLAMPED:
            status_count[2]++;
            break;
        default:
            assert_int_equal(s, RCAL_E_NOT_CONVERGED);
            status_count[3]++;
            break;
        }
    }
    print_message("    %u joints, G = %u, %d configurations (%d with sigma >= %.3g, all converged): %d converged, "
                  "%d singular, %d clamped, %d not converged; error before up to %.3g mm, after %.3g mm / "
                  "%.3g mrad (converged), never worse than q_d (at most x%.3g)\n",
                  n, g, configs, away, min_sigma, status_count[0], status_count[1], status_count[2], status_count[3],
                  1e3 * worst_before, 1e3 * worst_p, 1e3 * worst_r, worst_ratio);
    RCAL_ASSERT_NEAR(worst_p, 0.0, tol, 0.0);
    RCAL_ASSERT_NEAR(worst_r, 0.0, tol, 0.0);
    /* The errors were real (mm) and most of the workspace is away from singularities. */
    assert_true(worst_before > 2.0 * error);
    assert_true(away > configs / 4);
    assert_true(status_count[0] >= away);

    assert_int_equal(fixture.data.counters.corrections, (uint32_t)configs);
    assert_int_equal(fixture.data.counters.converged, (uint32_t)status_count[0]);
    assert_int_equal(fixture.data.counters.singular, (uint32_t)status_count[1]);
}

static void check_against_truth_sigma(const arm_t* arm, const uint32_t g, const uint64_t seed, const int configs,
                                      const double min_sigma, const double error)
{
    check_against_truth_adjusted(arm, g, seed, configs, min_sigma, error, NULL);
}

static void check_against_truth(const arm_t* arm, const uint32_t g, const uint64_t seed, const int configs)
{
    check_against_truth_sigma(arm, g, seed, configs, 0.05, 5e-4);
}

static void test_correct_puma560_pose_puts_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth(&puma6, 6U, 101, 10000);
}

static void test_correct_ur5_pose_puts_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth(&ur5, 6U, 151, 10000);
}

/* The auditor's case: 1 mm / 0.1 deg link errors on a 7-DOF arm. */
static void test_correct_7dof_large_errors_never_worse_than_target(void** state)
{
    (void)state;
    check_against_truth_sigma(&iiwa7, 6U, 152, 10000, 0.05, 1e-3);
}

static void test_correct_5dof_axis_puts_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth(&seed5, 5U, 102, 10000);
}

static void test_correct_7dof_pose_puts_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth(&iiwa7, 6U, 103, 10000);
}

/* Redundant task spaces (n > G) and the other shapes, on fewer configurations. */
static void test_correct_other_task_spaces_put_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth(&puma6, 5U, 104, 1000);
    check_against_truth(&puma6, 3U, 105, 1000);
    check_against_truth(&iiwa7, 3U, 106, 1000);
    check_against_truth(&seed5, 3U, 107, 1000);
    const arm_t stanford = {rcal_test_stanford, 6, 0.05}; /* a prismatic joint */
    check_against_truth(&stanford, 6U, 108, 1000);
    const arm_t mixed8 = {rcal_test_mixed8, 8, 0.05}; /* RCAL_MAX_JOINTS, two prismatic */
    /* A compact arm (links of 5-35 cm): smaller errors, smaller singular values. */
    check_against_truth_sigma(&mixed8, 6U, 109, 1000, 0.01, 1e-4);
}

/* The step scheme a build does not default to: Newton steps only in float; chord
 * steps in double, with a fourth step, because the 1e-10 m tolerance needs the
 * quadratic Newton step that comes every other step. */
static void other_scheme(rcal_correction_config_t* const config)
{
    config->chord_steps = !config->chord_steps;
    if (config->chord_steps && !RCAL_SINGLE_PRECISION) {
        config->max_iterations = 4U;
    }
}

static void test_correct_other_step_scheme_puts_true_robot_on_target(void** state)
{
    (void)state;
    check_against_truth_adjusted(&puma6, 6U, 141, 10000, 0.08, 5e-4, other_scheme);
    check_against_truth_adjusted(&iiwa7, 6U, 142, 1000, 0.08, 5e-4, other_scheme);
    check_against_truth_adjusted(&seed5, 5U, 143, 1000, 0.08, 5e-4, other_scheme);
    check_against_truth_adjusted(&puma6, 3U, 144, 1000, 0.08, 5e-4, other_scheme);
}

/* A chord step solves the first step's system again: the same singularity estimate
 * (bit for bit), and the residual the first step left shrinks by the relative change
 * of J over that step (or to float's rounding). After a damped step the next one is
 * a Newton step, as without chord steps. */
static void test_correct_chord_step_reuses_an_undamped_factorisation(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 145, 5e-4, 5e-4);
    fixture.config.chord_steps = true;
    fixture.config.position_tolerance = RCAL_REAL_C(0.0);
    fixture.config.rotation_tolerance = RCAL_REAL_C(0.0);
    uint64_t rng = 146;
    int checked = 0;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        if (sigma_min(q_d, 6U) < 0.08) {
            continue;
        }
        rcal_real_t q_c[6];
        fixture.config.max_iterations = 1U;
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        const rcal_real_t sigma_first = fixture.data.sigma_estimate;
        double first = 0.0;
        double r = 0.0;
        truth_error(q_d, q_c, 6U, &first, &r);
        fixture.config.max_iterations = 2U;
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c),
                         RCAL_E_NOT_CONVERGED);
        assert_int_equal(fixture.data.iterations, 2);
        assert_memory_equal(&fixture.data.sigma_estimate, &sigma_first, sizeof(sigma_first));
        RCAL_ASSERT_NEAR(fixture.data.damping, 0.0, 0.0, 0.0);
        double second = 0.0;
        truth_error(q_d, q_c, 6U, &second, &r);
        assert_true(second <= 0.05 * first + RCAL_TOL(1e-13, 1e-6));
        ++checked;
    }
    assert_true(checked > 50);
    for (int k = 0; k < 50; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        q_d[4] = RCAL_REAL_C(0.0); /* wrist singularity: the first step is damped */
        rcal_real_t q_c[6];
        rcal_real_t newton[6];
        fixture.config.max_iterations = 1U;
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c),
                         RCAL_E_SINGULAR);
        fixture.config.max_iterations = 2U;
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        assert_int_equal(fixture.data.iterations, 2);
        fixture.config.chord_steps = false;
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, newton);
        fixture.config.chord_steps = true;
        assert_memory_equal(q_c, newton, sizeof(q_c));
    }
}

/* n > G: one undamped step is the minimum-norm one, J^T y, orthogonal to J's null
 * space. The null vector of a 6 x 7 J is v_i = (-1)^i det(J without column i). */
static double det6(double M[6][6])
{
    double det = 1.0;
    for (int c = 0; c < 6; ++c) {
        int p = c;
        for (int r = c + 1; r < 6; ++r) {
            p = (fabs(M[r][c]) > fabs(M[p][c])) ? r : p;
        }
        if (p != c) {
            for (int k = 0; k < 6; ++k) {
                const double t = M[c][k];
                M[c][k] = M[p][k];
                M[p][k] = t;
            }
            det = -det;
        }
        det *= M[c][c];
        for (int r = c + 1; r < 6; ++r) {
            const double f = M[r][c] / M[c][c];
            for (int k = c; k < 6; ++k) {
                M[r][k] -= f * M[c][k];
            }
        }
    }
    return det;
}

static void test_correct_redundant_step_is_minimum_norm(void** state)
{
    (void)state;
    load_arm(&iiwa7, 6U, 110, 5e-4, 5e-4);
    fixture.config.max_iterations = 1U;
    uint64_t rng = 111;
    for (int k = 0; k < 50; ++k) {
        rcal_real_t q_d[7];
        random_q(&rng, q_d);
        if (sigma_min(q_d, 6U) < 0.08) {
            continue;
        }
        double T[6][RCAL_MAX_JOINTS];
        task_jacobian(q_d, 6U, T);
        double v[7];
        double vv = 0.0;
        for (int i = 0; i < 7; ++i) {
            double M[6][6];
            for (int r = 0; r < 6; ++r) {
                for (int c = 0, cc = 0; c < 7; ++c) {
                    if (c != i) {
                        M[r][cc++] = T[r][c];
                    }
                }
            }
            v[i] = ((i % 2) ? -1.0 : 1.0) * det6(M);
            vv += v[i] * v[i];
        }
        rcal_real_t q_c[7];
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        double dv = 0.0;
        double dd = 0.0;
        for (int i = 0; i < 7; ++i) {
            const double dq = (double)q_c[i] - (double)q_d[i];
            dv += dq * v[i];
            dd += dq * dq;
        }
        assert_true(dd > 1e-12);
        RCAL_ASSERT_NEAR(dv / sqrt(dd * vv), 0.0, RCAL_TOL(1e-9, 1e-3), 0.0);
    }
}

/* n < G (a 5-DOF arm asked for the full pose): the result is the least-squares
 * compromise, where the gradient J^T e of the weighted residual vanishes. */
static void test_correct_under_actuated_reaches_least_squares_optimum(void** state)
{
    (void)state;
    load_arm(&seed5, 6U, 112, 5e-4, 5e-4);
    fixture.config.max_iterations = 8U;
    uint64_t rng = 113;
    int checked = 0;
    double worst = 0.0;
    for (int k = 0; (k < 500) && (checked < 50); ++k) {
        rcal_real_t q_d[5];
        random_q(&rng, q_d);
        if (sigma_min(q_d, 6U) < 0.08) {
            continue;
        }
        rcal_real_t q_c[5];
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_OK);
        /* The residual the true robot leaves, from the independent product. */
        double qd[5];
        double qc[5];
        for (int i = 0; i < 5; ++i) {
            qd[i] = (double)q_d[i];
            qc[i] = (double)q_c[i];
        }
        rcal_test_mat4_t promised;
        rcal_test_mat4_t reached;
        rcal_test_chain_fk(&fixture.nominal, qd, &promised);
        rcal_test_chain_fk(&fixture.truth, qc, &reached);
        double e[6] = {promised.m[3] - reached.m[3], promised.m[7] - reached.m[7], promised.m[11] - reached.m[11]};
        double E[3][3];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                E[r][c] = promised.m[4 * r] * reached.m[4 * c] + promised.m[4 * r + 1] * reached.m[4 * c + 1] +
                          promised.m[4 * r + 2] * reached.m[4 * c + 2];
            }
        }
        e[3] = 0.5 * (E[2][1] - E[1][2]);
        e[4] = 0.5 * (E[0][2] - E[2][0]);
        e[5] = 0.5 * (E[1][0] - E[0][1]);
        double T[6][RCAL_MAX_JOINTS];
        task_jacobian(q_c, 6U, T);
        double enorm = 0.0;
        for (int r = 0; r < 6; ++r) {
            enorm += e[r] * e[r];
        }
        worst = fmax(worst, enorm);
        for (int j = 0; j < 5; ++j) {
            double grad = 0.0;
            for (int r = 0; r < 6; ++r) {
                grad += T[r][j] * e[r];
            }
            /* |J^T J dq| for a last step below step_tolerance */
            RCAL_ASSERT_NEAR(grad, 0.0, RCAL_TOL(1e-8, 5e-5), 0.0);
        }
        ++checked;
    }
    assert_int_equal(checked, 50);
    assert_true(worst > 1e-8); /* a 5-DOF arm cannot cancel a 6-D error */
}

/* PUMA wrist singularity: q5 = 0 aligns the axes of joints 4 and 6, J has rank 5. */
static void test_correct_wrist_singularity_is_damped_and_bounded(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 114, 5e-4, 5e-4);
    uint64_t rng = 115;
    int singular = 0;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        q_d[2] = (rcal_real_t)rcal_test_uniform(&rng, 0.3, 1.2); /* elbow well bent */
        q_d[4] = RCAL_REAL_C(0.0);
        out_t out;
        guard_out(&out, 6);
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
        check_out_guards(&out, 6);
        if (s == RCAL_OK) {
            /* Damped steps may still get there (float's tolerance is wide): then truly. */
            double p = 0.0;
            double r = 0.0;
            truth_error(q_d, out.q, 6U, &p, &r);
            RCAL_ASSERT_NEAR(p, 0.0, RCAL_TOL(1e-9, 1e-5), 0.0);
            RCAL_ASSERT_NEAR(r, 0.0, RCAL_TOL(1e-9, 1e-5), 0.0);
        } else {
            assert_int_equal(s, RCAL_E_SINGULAR);
            ++singular;
        }
        for (int i = 0; i < 6; ++i) {
            assert_true(isfinite((double)out.q[i]));
            assert_true(fabs((double)out.q[i] - (double)q_d[i]) <= (double)fixture.cal.max_correction[i] + RCAL_TOL(1e-15, 4e-7));
        }
    }
    assert_true(singular > 150);
    assert_int_equal(fixture.data.counters.singular, (uint32_t)singular);
}

/* One damped step is never longer than |e| / (2 lambda) (the peak of s / (s^2 + l^2)). */
static void test_correct_damped_step_is_bounded_by_damping(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 116, 5e-4, 5e-4);
    fixture.config.max_iterations = 1U;
    uint64_t rng = 117;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        q_d[4] = (rcal_real_t)rcal_test_uniform(&rng, -0.001, 0.001); /* at or near the wrist singularity */
        double before_p = 0.0;
        double before_r = 0.0;
        truth_error(q_d, q_d, 6U, &before_p, &before_r);
        rcal_real_t q_c[6];
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        assert_int_equal(s, RCAL_E_SINGULAR);
        const double lambda = (double)fixture.data.damping;
        assert_true(lambda > 0.0);
        const double w = (double)fixture.config.rotation_weight;
        const double e = sqrt(before_p * before_p + w * w * before_r * before_r);
        double step = 0.0;
        for (int i = 0; i < 6; ++i) {
            const double d = (double)q_c[i] - (double)q_d[i];
            step += d * d;
        }
        assert_true(sqrt(step) <= e / (2.0 * lambda) * 1.01 + 1e-9);
    }
}

/* PUMA elbow stretched: q3 = -atan2(d4, a3) puts the wrist centre at full reach. The
 * true upper arm is 1 mm shorter, so the nominal target is out of its reach. */
static void test_correct_elbow_stretched_is_damped_and_bounded(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 118, 2e-4, 2e-4);
    rcal_test_mat4_t shorter;
    rcal_test_mat4_trans(-1e-3, 0.0, 0.0, &shorter);
    rcal_test_mat4_mul(&fixture.truth.link[2], &shorter, &fixture.truth.link[2]);
    rcal_test_model_from_chain(&fixture.cal.calibrated, &fixture.truth);
    const double stretched = -atan2(0.4318, 0.0203);
    uint64_t rng = 119;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        q_d[2] = (rcal_real_t)stretched;
        q_d[4] = (rcal_real_t)rcal_test_uniform(&rng, 0.5, 2.5); /* wrist well away from its singularity */
        assert_true(sigma_min(q_d, 6U) < 0.01);
        out_t out;
        guard_out(&out, 6);
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
        assert_int_equal(s, RCAL_E_SINGULAR);
        check_out_guards(&out, 6);
        for (int i = 0; i < 6; ++i) {
            assert_true(isfinite((double)out.q[i]));
            assert_true(fabs((double)out.q[i] - (double)q_d[i]) <= (double)fixture.cal.max_correction[i] + RCAL_TOL(1e-15, 4e-7));
        }
        /* It did not run away: never worse than q_d, and the damped steps still got
         * closer (no solution exists, the true arm is too short). */
        assert_true(truth_norm2(q_d, out.q, 6U) < truth_norm2(q_d, q_d, 6U));
    }
}

/* The singularity estimate brackets the true smallest singular value,
 * sigma / sqrt(m) <= estimate <= sigma, so every configuration below epsilon is damped
 * and none at or above sqrt(m) epsilon is. */
static void test_correct_singularity_estimate_brackets_sigma_min(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 120, 5e-4, 5e-4);
    fixture.config.max_iterations = 1U;
    fixture.config.position_tolerance = RCAL_REAL_C(0.0);
    fixture.config.singular_threshold = RCAL_REAL_C(0.05); /* many configurations on both sides */
    const double eps = 0.05;
    const double slack = RCAL_TOL(1e-12, 1e-6); /* float rounding of squares near 1 */
    uint64_t rng = 121;
    int damped = 0;
    int undamped = 0;
    for (int k = 0; k < 2000; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        const double sigma = sigma_min(q_d, 6U);
        rcal_real_t q_c[6];
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        const double est = (double)fixture.data.sigma_estimate;
        assert_true(est * est <= sigma * sigma + slack);
        assert_true(est * est >= sigma * sigma / 6.0 - slack);
        if (sigma * sigma < eps * eps - slack) {
            assert_true(fixture.data.damping > RCAL_REAL_C(0.0));
            ++damped;
        } else if (sigma * sigma > 6.0 * eps * eps + slack) {
            RCAL_ASSERT_NEAR(fixture.data.damping, 0.0, 0.0, 0.0);
            ++undamped;
        }
    }
    assert_true((damped > 100) && (undamped > 100));
}

static void test_correct_clamps_each_joint_to_its_bound(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 122, 5e-4, 5e-4);
    for (int i = 0; i < 6; ++i) {
        fixture.cal.max_correction[i] = RCAL_REAL_C(2e-4);
    }
    uint64_t rng = 123;
    int clamped = 0;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        if (sigma_min(q_d, 6U) < 0.08) {
            continue;
        }
        out_t out;
        guard_out(&out, 6);
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
        check_out_guards(&out, 6);
        double largest = 0.0;
        for (int i = 0; i < 6; ++i) {
            const double d = fabs((double)out.q[i] - (double)q_d[i]);
            assert_true(d <= 2e-4 + RCAL_TOL(1e-15, 1e-6));
            largest = fmax(largest, d);
        }
        if (s == RCAL_E_CLAMPED) {
            /* the step was shortened as a whole: the joint that limits it at its bound,
             * unless that trial was no better and the best iterate came before it */
            ++clamped;
            assert_true(largest <= 2e-4 + RCAL_TOL(1e-15, 1e-6));
            assert_true(truth_norm2(q_d, out.q, 6U) <= truth_norm2(q_d, q_d, 6U));
        } else {
            assert_int_equal(s, RCAL_OK);
        }
    }
    assert_true(clamped > 50);
    assert_int_equal(fixture.data.counters.clamped, (uint32_t)clamped);
}

static void test_correct_one_step_is_not_converged_but_closer(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 124, 5e-4, 5e-4);
    fixture.config.max_iterations = 1U;
    fixture.config.position_tolerance = RCAL_REAL_C(0.0);
    uint64_t rng = 125;
    for (int k = 0; k < 50; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        if (sigma_min(q_d, 6U) < 0.08) {
            continue;
        }
        rcal_real_t q_c[6];
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c),
                         RCAL_E_NOT_CONVERGED);
        assert_int_equal(fixture.data.iterations, 1);
        double before = 0.0;
        double after = 0.0;
        double r = 0.0;
        truth_error(q_d, q_d, 6U, &before, &r);
        truth_error(q_d, q_c, 6U, &after, &r);
        assert_true(after < 0.05 * before);
        RCAL_ASSERT_NEAR(fixture.data.position_error, after, RCAL_TOL(1e-12, 2e-6), 1e-6);
    }
}

static void test_correct_identity_calibration_returns_target_unchanged(void** state)
{
    (void)state;
    load_arm(&iiwa7, 6U, 126, 5e-4, 5e-4);
    rcal_calibration_init(&fixture.cal, &fixture.robot, hash);
    uint64_t rng = 127;
    for (int k = 0; k < 100; ++k) {
        rcal_real_t q_d[7];
        random_q(&rng, q_d);
        out_t out;
        guard_out(&out, 7);
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q), RCAL_OK);
        assert_memory_equal(out.q, q_d, sizeof(q_d));
        assert_int_equal(fixture.data.iterations, 0);
        check_out_guards(&out, 7);
    }
}

static void test_correct_in_place_equals_separate_output(void** state)
{
    (void)state;
    load_arm(&seed5, 5U, 128, 5e-4, 5e-4);
    uint64_t rng = 129;
    for (int k = 0; k < 100; ++k) {
        rcal_real_t q[5];
        random_q(&rng, q);
        rcal_real_t separate[5];
        const rcal_status_t a = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q, separate);
        const rcal_status_t b = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q, q);
        assert_int_equal(a, b);
        assert_memory_equal(q, separate, sizeof(q));
    }
}

static void test_correct_invalid_input_leaves_output_untouched(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 130, 5e-4, 5e-4);
    const rcal_real_t bad[3] = {(rcal_real_t)NAN, (rcal_real_t)INFINITY, (rcal_real_t)-INFINITY};
    uint32_t expected = 0;
    for (int b = 0; b < 3; ++b) {
        for (int j = 0; j < 6; ++j) {
            rcal_real_t q_d[6] = {RCAL_REAL_C(0.1), RCAL_REAL_C(0.2), RCAL_REAL_C(0.3),
                                  RCAL_REAL_C(0.4), RCAL_REAL_C(0.5), RCAL_REAL_C(0.6)};
            q_d[j] = bad[b];
            out_t out;
            guard_out(&out, 0);
            assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q),
                             RCAL_E_NONFINITE);
            check_out_guards(&out, 0); /* q_c untouched: still all guard values */
            ++expected;
        }
    }
    fixture.cal.task_dim = 4U;
    const rcal_real_t q_d[6] = {0};
    out_t out;
    guard_out(&out, 0);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q), RCAL_E_ARG);
    check_out_guards(&out, 0);
    ++expected;
    assert_int_equal(fixture.data.counters.invalid, expected);
    assert_int_equal(fixture.data.counters.corrections, expected);
    assert_int_equal(fixture.data.counters.converged, 0);
}

/* Absurd prismatic values overflow the chain: reported, never NaN in q_c. */
static void test_correct_overflow_is_reported_not_propagated(void** state)
{
    (void)state;
    const arm_t stanford = {rcal_test_stanford, 6, 0.05};
    load_arm(&stanford, 6U, 131, 5e-4, 5e-4);
    const rcal_real_t huge = RCAL_TOL((rcal_real_t)1e300, (rcal_real_t)3e38);
    const rcal_real_t q_d[6] = {RCAL_REAL_C(0.1), RCAL_REAL_C(0.2), huge, RCAL_REAL_C(0.4), RCAL_REAL_C(0.5),
                                RCAL_REAL_C(0.6)};
    out_t out;
    guard_out(&out, 0);
    const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
    if (s == RCAL_E_NONFINITE) {
        check_out_guards(&out, 0);
    } else {
        for (int i = 0; i < 6; ++i) {
            assert_true(isfinite((double)out.q[i]));
        }
    }
}

static void test_correct_counters_count_every_outcome(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 132, 5e-4, 5e-4);
    rcal_real_t q_d[6] = {RCAL_REAL_C(0.3), RCAL_REAL_C(-0.7), RCAL_REAL_C(0.4),
                          RCAL_REAL_C(1.1), RCAL_REAL_C(-0.9), RCAL_REAL_C(0.2)};
    rcal_real_t q_c[6];
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_OK);
    fixture.config.max_iterations = 1U;
    fixture.config.position_tolerance = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c),
                     RCAL_E_NOT_CONVERGED);
    q_d[4] = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_SINGULAR);
    q_d[4] = RCAL_REAL_C(-0.9);
    fixture.cal.max_correction[1] = RCAL_REAL_C(1e-6);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_CLAMPED);
    q_d[0] = (rcal_real_t)NAN;
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_NONFINITE);
    const rcal_correction_counters_t* c = &fixture.data.counters;
    assert_int_equal(c->corrections, 5);
    assert_int_equal(c->converged, 1);
    assert_int_equal(c->not_converged, 1);
    assert_int_equal(c->singular, 1);
    assert_int_equal(c->clamped, 1);
    assert_int_equal(c->invalid, 1);
    for (int i = 0; i < GUARDS; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
}

static void test_correction_config_defaults_and_validation(void** state)
{
    (void)state;
    rcal_correction_config_t c;
    memset(&c, 0xA5, sizeof(c));
    rcal_correction_config_init(&c);
    assert_int_equal(c.max_iterations, 5);
    RCAL_ASSERT_NEAR(c.position_tolerance, RCAL_TOL(1e-10, 5e-6), 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.rotation_weight, 1.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(c.singular_threshold, 0.002, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.max_step, 0.5, 0.0, 1e-6);
    assert_int_equal(c.chord_steps, RCAL_SINGLE_PRECISION ? true : false);
    assert_int_equal(rcal_correction_config_validate(&c), RCAL_OK);
    rcal_correction_config_t bad = c;
    bad.max_iterations = 0U;
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad.max_iterations = RCAL_CORRECTION_MAX_ITERATIONS + 1U;
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad = c;
    bad.max_iterations = RCAL_CORRECTION_MAX_ITERATIONS;
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_OK);
    const rcal_real_t bad_values[2] = {(rcal_real_t)NAN, RCAL_REAL_C(-1.0)};
    for (int f = 0; f < 6; ++f) {
        for (int v = 0; v < 2; ++v) {
            bad = c;
            rcal_real_t* const fields[6] = {&bad.position_tolerance, &bad.rotation_tolerance, &bad.step_tolerance,
                                            &bad.rotation_weight,    &bad.singular_threshold, &bad.max_step};
            *fields[f] = bad_values[v];
            assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
        }
    }
    bad = c;
    bad.rotation_weight = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad = c;
    bad.max_step = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
}

/* A measuring arm: the calibrated FK at measured joints is the true tool pose. */
static void test_corrected_fk_is_true_tool_pose(void** state)
{
    (void)state;
    load_arm(&seed5, 5U, 133, 5e-4, 5e-4);
    uint64_t rng = 134;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q[5];
        double qd[5];
        random_q(&rng, q);
        for (int i = 0; i < 5; ++i) {
            qd[i] = (double)q[i];
        }
        assert_int_equal(rcal_compute_corrected_fk(&fixture.cal, &fixture.kin, q), RCAL_OK);
        rcal_test_mat4_t truth;
        rcal_test_chain_fk(&fixture.truth, qd, &truth);
        const rcal_transform_t* t = rcal_get_tool_pose(&fixture.kin);
        for (int r = 0; r < 3; ++r) {
            RCAL_ASSERT_NEAR(t->p[r], truth.m[4 * r + 3], RCAL_TOL(1e-14, 2e-6), 0.0);
            for (int c = 0; c < 3; ++c) {
                RCAL_ASSERT_NEAR(t->R[3 * r + c], truth.m[4 * r + c], RCAL_TOL(1e-14, 2e-6), 0.0);
            }
        }
    }
    const rcal_real_t q_bad[5] = {0, (rcal_real_t)NAN, 0, 0, 0};
    assert_int_equal(rcal_compute_corrected_fk(&fixture.cal, &fixture.kin, q_bad), RCAL_E_NONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_correct_puma560_pose_puts_true_robot_on_target),
        cmocka_unit_test(test_correct_ur5_pose_puts_true_robot_on_target),
        cmocka_unit_test(test_correct_7dof_large_errors_never_worse_than_target),
        cmocka_unit_test(test_correct_5dof_axis_puts_true_robot_on_target),
        cmocka_unit_test(test_correct_7dof_pose_puts_true_robot_on_target),
        cmocka_unit_test(test_correct_other_task_spaces_put_true_robot_on_target),
        cmocka_unit_test(test_correct_other_step_scheme_puts_true_robot_on_target),
        cmocka_unit_test(test_correct_chord_step_reuses_an_undamped_factorisation),
        cmocka_unit_test(test_correct_redundant_step_is_minimum_norm),
        cmocka_unit_test(test_correct_under_actuated_reaches_least_squares_optimum),
        cmocka_unit_test(test_correct_wrist_singularity_is_damped_and_bounded),
        cmocka_unit_test(test_correct_damped_step_is_bounded_by_damping),
        cmocka_unit_test(test_correct_elbow_stretched_is_damped_and_bounded),
        cmocka_unit_test(test_correct_singularity_estimate_brackets_sigma_min),
        cmocka_unit_test(test_correct_clamps_each_joint_to_its_bound),
        cmocka_unit_test(test_correct_one_step_is_not_converged_but_closer),
        cmocka_unit_test(test_correct_identity_calibration_returns_target_unchanged),
        cmocka_unit_test(test_correct_in_place_equals_separate_output),
        cmocka_unit_test(test_correct_invalid_input_leaves_output_untouched),
        cmocka_unit_test(test_correct_overflow_is_reported_not_propagated),
        cmocka_unit_test(test_correct_counters_count_every_outcome),
        cmocka_unit_test(test_correction_config_defaults_and_validation),
        cmocka_unit_test(test_corrected_fk_is_true_tool_pose),
    };
    return cmocka_run_group_tests_name("correction", tests, NULL, NULL);
}
