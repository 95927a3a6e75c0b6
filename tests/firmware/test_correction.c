/* Joint correction against independent truth: a nominal chain, a "true robot" made
 * from it by known random link errors (mm / mrad), a calibration equal to the truth;
 * the corrected commands must put the TRUE robot (its double-precision 4x4 product,
 * tests/support) on the pose the nominal robot promised. Plus singular configurations
 * (position first, continuity by finite differences along lines through them), the
 * bound and the joint limits, G = 3's orientation, invalid input, counters and guard
 * words. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_error.h"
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
static const uint64_t hash = UINT64_C(0xCAFEF00D0BADC0DE);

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

/* Smallest singular values of the two task blocks at q, in double: the position
 * Jacobian J1 (3 x n) and the rotation rows projected into J1's null space, J2 P1 with
 * P1 = I - J1^T (J1 J1^T)^-1 J1 (the Schur complement of J1 J1^T in J J^T), for the
 * rotation rows r the correction uses (r = 0: *s2 = 1e9). */
static uint32_t rotation_rows(const uint32_t g, const uint32_t n)
{
    return (g == 5U) ? 2U : (((g == 6U) || (n >= 6U)) ? 3U : 0U);
}

static void block_sigmas(const rcal_real_t* q, const uint32_t g, double* s1, double* s2)
{
    double T[6][RCAL_MAX_JOINTS];
    task_jacobian(q, (g == 5U) ? 5U : 6U, T);
    const uint32_t n = fixture.robot.joint_count;
    const int m = 3 + (int)rotation_rows(g, n);
    double A[6][6];
    for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) {
            double s = 0.0;
            for (uint32_t k = 0; k < n; ++k) {
                s += T[a][k] * T[b][k];
            }
            A[a][b] = s;
        }
    }
    double A11[6][6];
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
            A11[a][b] = A[a][b];
        }
    }
    /* inverse of A11 by cofactors */
    const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                       A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                       A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    double inv[3][3];
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
            const int r0 = (b + 1) % 3, r1 = (b + 2) % 3, c0 = (a + 1) % 3, c1 = (a + 2) % 3;
            inv[a][b] = (A[r0][c0] * A[r1][c1] - A[r0][c1] * A[r1][c0]) / det;
        }
    }
    *s1 = sqrt(fmax(min_eigenvalue(A11, 3), 0.0));
    *s2 = 1e9;
    if (m > 3) {
        double S[6][6];
        for (int a = 3; a < m; ++a) {
            for (int b = 3; b < m; ++b) {
                double v = A[a][b];
                for (int i = 0; i < 3; ++i) {
                    for (int j = 0; j < 3; ++j) {
                        v -= A[a][i] * inv[i][j] * A[j][b];
                    }
                }
                S[a - 3][b - 3] = v;
            }
        }
        *s2 = sqrt(fmax(min_eigenvalue(S, m - 3), 0.0));
    }
}

/* Where the nominal robot promised to be at q_d, and where the TRUE robot is at q_c:
 * position error [m] and the rotation error G measures [rad] (tests/support). */
static void truth_error(const rcal_real_t* q_d, const rcal_real_t* q_c, const uint32_t g, double* position,
                        double* rotation)
{
    rcal_test_truth_error(&fixture.nominal, &fixture.truth, q_d, q_c, g, position, rotation);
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
    /* Rows whose two task blocks both have sigma >= min_sigma must converge: a block is
     * undamped from sqrt(3) x its threshold on, the whole task from sqrt(6) x its own. */
    if (2.5 * (double)fixture.config.damping_threshold > min_sigma) {
        fixture.config.damping_threshold = (rcal_real_t)(min_sigma / 2.5);
    }
    if (2.5 * (double)fixture.config.rotation_damping_threshold > min_sigma) {
        fixture.config.rotation_damping_threshold = (rcal_real_t)(min_sigma / 2.5);
    }
    if (3.0 * (double)fixture.config.task_damping_threshold > min_sigma) {
        fixture.config.task_damping_threshold = (rcal_real_t)(min_sigma / 3.0);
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
        double sigma = 0.0;
        double sigma_rotation = 0.0;
        block_sigmas(q_d, g, &sigma, &sigma_rotation);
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
        if ((sigma >= min_sigma) && (sigma_rotation >= min_sigma) && (sigma_min(q_d, ((g == 3U) && (n >= 6U)) ? 6U : g) >= min_sigma)) {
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
        case RCAL_E_ORIENTATION_LIMITED:
            /* a block damped somewhere within the bound of q_d */
            assert_true((sigma < 3.0 * min_sigma) || (sigma_rotation < 3.0 * min_sigma) ||
                        (sigma_min(q_d, ((g == 3U) && (n >= 6U)) ? 6U : g) < 3.0 * min_sigma));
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
                  "%d singular or orientation limited, %d clamped, %d not converged; error before up to %.3g mm, after %.3g mm / "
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
    assert_int_equal(fixture.data.counters.singular + fixture.data.counters.orientation_limited,
                     (uint32_t)status_count[1]);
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

/* n < G (a 5-DOF arm asked for the full pose): no priority, the result is the
 * least-squares compromise, where the gradient J^T e of the weighted residual
 * vanishes. */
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
        const rcal_status_t st = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        if (st != RCAL_OK) {
            print_error("status %s, position %.3g m, %u steps\n", rcal_status_str(st),
                        (double)fixture.data.position_error, fixture.data.iterations);
        }
        assert_int_equal(st, RCAL_OK);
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

/* PUMA wrist singularity: q5 = 0 aligns the axes of joints 4 and 6, J has rank 5. The
 * tool point still lands on target (position first); only the rotation is limited. */
static void test_correct_wrist_singularity_keeps_position_first(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 114, 5e-4, 5e-4);
    uint64_t rng = 115;
    int limited = 0;
    int tried = 0;
    int held_back = 0;
    for (int k = 0; k < 200; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        q_d[2] = (rcal_real_t)rcal_test_uniform(&rng, 0.3, 1.2); /* elbow well bent */
        q_d[4] = RCAL_REAL_C(0.0);
        double s1 = 0.0;
        double s2 = 0.0;
        block_sigmas(q_d, 6U, &s1, &s2);
        if (s1 < 0.25) {
            continue; /* the position task near its own singularities */
        }
        out_t out;
        guard_out(&out, 6);
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
        check_out_guards(&out, 6);
        double p = 0.0;
        double r = 0.0;
        truth_error(q_d, out.q, 6U, &p, &r);
        ++tried;
        if (fixture.data.blend < RCAL_REAL_C(1.0)) {
            /* the rotation given up for the position counts more: held back, never worse */
            assert_true(truth_norm2(q_d, out.q, 6U) <= truth_norm2(q_d, q_d, 6U) + RCAL_TOL(1e-24, 1e-13));
            ++held_back;
            continue;
        }
        RCAL_ASSERT_NEAR(p, 0.0, RCAL_TOL(1e-6, 1e-5), 0.0); /* 1 um */
        double p0 = 0.0;
        double r0 = 0.0;
        truth_error(q_d, q_d, 6U, &p0, &r0);
        assert_true(p0 > 1e-4);
        /* not converged (singular when the whole task was damped): the position within
         * 1 um but not within 1e-10 m after 5 steps */
        assert_true((s == RCAL_OK) || (s == RCAL_E_ORIENTATION_LIMITED) || (s == RCAL_E_NOT_CONVERGED) ||
                    (s == RCAL_E_SINGULAR));
        limited += (s == RCAL_E_ORIENTATION_LIMITED) ? 1 : 0;
        assert_true(fixture.data.rotation_damping > RCAL_REAL_C(0.0));
        for (int i = 0; i < 6; ++i) {
            assert_true(isfinite((double)out.q[i]));
            assert_true(fabs((double)out.q[i] - (double)q_d[i]) <= (double)fixture.cal.max_correction[i] + RCAL_TOL(1e-15, 4e-7));
        }
    }
    print_message("    %d wrist-singular targets: tool point on target at %d, %d orientation limited, %d held back "
                  "by the never-worse safeguard\n", tried, tried - held_back, limited, held_back);
    assert_true(limited > 20);
    assert_true(held_back * 5 <= tried);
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

/* The position block's conditioning estimate s brackets the true smallest singular
 * value sigma of the position Jacobian, sigma^2 / 3 <= s <= sigma^2, so every
 * configuration with sigma < eps is damped and none with sigma >= sqrt(3) eps is; the
 * damping is max_damping^2 (1 - s / eps^2)^2. */
static void test_correct_singularity_estimate_brackets_sigma_min(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 120, 5e-4, 5e-4);
    fixture.config.max_iterations = 1U;
    fixture.config.position_tolerance = RCAL_REAL_C(0.0);
    fixture.config.damping_threshold = RCAL_REAL_C(0.12); /* many configurations on both sides */
    const double eps = 0.12;
    const double slack = RCAL_TOL(1e-12, 1e-5); /* float rounding of squares near 1 */
    uint64_t rng = 121;
    int damped = 0;
    int undamped = 0;
    for (int k = 0; k < 2000; ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        double sigma = 0.0;
        double s2 = 0.0;
        block_sigmas(q_d, 6U, &sigma, &s2);
        rcal_real_t q_c[6];
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        const double est = (double)fixture.data.sigma_estimate;
        assert_true(est * est <= sigma * sigma + slack);
        assert_true(est * est >= sigma * sigma / 3.0 - slack);
        const double lambda = (double)fixture.data.damping;
        const double t = fmax(0.0, 1.0 - est * est / (eps * eps));
        RCAL_ASSERT_NEAR(lambda * lambda, 0.06 * 0.06 * t * t, RCAL_TOL(1e-12, 1e-6), 0.0);
        if (sigma < eps - 1e-6) {
            assert_true(fixture.data.damping > RCAL_REAL_C(0.0));
            ++damped;
        } else if (sigma > sqrt(3.0) * eps) {
            RCAL_ASSERT_NEAR(fixture.data.damping, 0.0, 0.0, 0.0);
            ++undamped;
        }
    }
    print_message("    %d damped, %d undamped\n", damped, undamped);
    assert_true((damped > 50) && (undamped > 50));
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
        assert_true(truth_norm2(q_d, out.q, 6U) <= truth_norm2(q_d, q_d, 6U));
        if (s == RCAL_E_CLAMPED) {
            ++clamped;
        } else {
            assert_true((s == RCAL_OK) || (s == RCAL_E_ORIENTATION_LIMITED) || (s == RCAL_E_NOT_CONVERGED));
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
        double s1 = 0.0;
        double s2 = 0.0;
        block_sigmas(q_d, 6U, &s1, &s2);
        if ((s1 < 0.25) || (s2 < 0.2)) {
            continue; /* both blocks undamped: a Newton step */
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
    rcal_correction_config_init(&fixture.config);
    /* the elbow stretched: the position task's own singularity */
    const rcal_real_t elbow = q_d[2];
    q_d[2] = (rcal_real_t)-atan2(0.4318, 0.0203);
    fixture.config.max_iterations = 1U; /* one damped step, far from the bound */
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_SINGULAR);
    fixture.config.max_iterations = 5U;
    q_d[2] = elbow;
    /* the wrist singularity: the rotation is limited, the position is not */
    const rcal_real_t wrist = q_d[4];
    q_d[4] = RCAL_REAL_C(0.0);
    fixture.config.position_tolerance = RCAL_REAL_C(1e-6);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c),
                     RCAL_E_ORIENTATION_LIMITED);
    rcal_correction_config_init(&fixture.config);
    q_d[4] = wrist;
    const rcal_calibration_t saved = fixture.cal;
    for (int i = 0; i < 6; ++i) {
        fixture.cal.max_correction[i] = RCAL_REAL_C(1e-6);
    }
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_CLAMPED);
    fixture.cal = saved;
    fixture.cal.joint_max[1] = q_d[1] - RCAL_REAL_C(1e-3);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_JOINT_LIMIT);
    fixture.cal = saved;
    q_d[0] = (rcal_real_t)NAN;
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_E_NONFINITE);
    const rcal_correction_counters_t* c = &fixture.data.counters;
    assert_int_equal(c->corrections, 7);
    assert_int_equal(c->converged, 1);
    assert_int_equal(c->not_converged, 1);
    assert_int_equal(c->singular, 1);
    assert_int_equal(c->orientation_limited, 1);
    assert_int_equal(c->clamped, 1);
    assert_int_equal(c->joint_limit, 1);
    assert_int_equal(c->invalid, 1);
    for (int i = 0; i < GUARDS; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
}

/* The never-worse safeguard's one jump, its fallback to q_d (a blend towards q_d still
 * worse than q_d), met honestly: the default configuration at one of bench_continuity's
 * random targets (PUMA 560 with its joint limits, a true robot off by up to 2 mm / 2 mrad
 * per link axis, seed 21; target 268 of the 1 000 within 0.8 x the limits, one of the 3
 * there at which counters.fallbacks counts it), near the wrist singularity (q5 = -0.004
 * rad), where position first gives up rotation worth about as much as the position it
 * gains: the last iterate's combined residual is close to q_d's and the blend is still
 * worse. There q_c is q_d bit for bit and the true robot exactly as far from the target
 * as uncorrected. Along +-0.01 rad through it, joint by joint (0.5 mrad apart), the
 * fallback fires again and again, and the correction beside it is q_d's or close: no
 * step of q_c - q_d larger than the 50 x the step the blend's slope is bounded by in
 * test_correct_is_continuous_through_singularities; every row no worse than q_d on the
 * true robot. */
static void test_correct_never_worse_fallback_returns_q_d(void** state)
{
    (void)state;
    load_arm(&puma6, 6U, 21, 2e-3, 2e-3);
    const double limit[6] = {160, 225, 250, 270, 100, 266}; /* deg, as bench_continuity */
    for (int i = 0; i < 6; ++i) {
        fixture.cal.joint_min[i] = (rcal_real_t)(-limit[i] * PI / 180.0);
        fixture.cal.joint_max[i] = (rcal_real_t)(limit[i] * PI / 180.0);
    }
    const double q0[6] = {1.0803159242466212,  1.2516349395968733,     0.38553896224910678,
                          0.12000489023107903, -0.0038352174590386315, 1.4555694863689468};
    rcal_real_t q_d[6];
    out_t out;
    guard_out(&out, 6U);
    for (int i = 0; i < 6; ++i) {
        q_d[i] = (rcal_real_t)q0[i];
    }
    const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, out.q);
    assert_true((s != RCAL_OK) && (s != RCAL_E_ORIENTATION_LIMITED));
    assert_int_equal(fixture.data.counters.fallbacks, 1);
    assert_true(fixture.data.blend == RCAL_REAL_C(0.0));
    assert_memory_equal(out.q, q_d, sizeof(q_d));
    check_out_guards(&out, 6U);
    double p_c = 0.0;
    double r_c = 0.0;
    double p_d = 0.0;
    double r_d = 0.0;
    truth_error(q_d, out.q, 6U, &p_c, &r_c);
    truth_error(q_d, q_d, 6U, &p_d, &r_d);
    assert_true((p_c == p_d) && (r_c == r_d));
    const int steps = 40;
    const double h = 0.02 / steps;
    double worst = 0.0;
    const uint32_t before = fixture.data.counters.fallbacks;
    for (int j = 0; j < 6; ++j) {
        double prev[6];
        for (int k = 0; k <= steps; ++k) {
            rcal_real_t q[6];
            rcal_real_t q_c[6];
            for (int i = 0; i < 6; ++i) {
                q[i] = (rcal_real_t)q0[i];
            }
            q[j] = (rcal_real_t)(q0[j] - 0.01 + h * k);
            (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q, q_c);
            assert_true(truth_norm2(q, q_c, 6U) <= truth_norm2(q, q, 6U) + RCAL_TOL(1e-24, 1e-13));
            for (int i = 0; i < 6; ++i) {
                const double d = (double)q_c[i] - (double)q[i];
                if (k > 0) {
                    worst = fmax(worst, fabs(d - prev[i]));
                }
                prev[i] = d;
            }
        }
    }
    const uint32_t fired = fixture.data.counters.fallbacks - before;
    print_message("    fallback to q_d at PUMA 560 target 268: q_c = q_d, true error %.3f mm as uncorrected; "
                  "along +-0.01 rad lines through it it fires at %u of %d rows, largest step of q_c - q_d %.2g rad "
                  "(%.2g x the step)\n",
                  1e3 * p_c, fired, 6 * (steps + 1), worst, worst / h);
    assert_true(fired > 0U);
    assert_true(worst <= 50.0 * h);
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
    RCAL_ASSERT_NEAR(c.damping_threshold, 0.06, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.trust_radius, 0.02, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.max_damping, 0.06, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.rotation_damping_threshold, 0.1, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.rotation_max_damping, 0.06, 0.0, 1e-6);
    RCAL_ASSERT_NEAR(c.saturation_margin, 0.2, 0.0, 1e-6);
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
    for (int f = 0; f < 10; ++f) {
        for (int v = 0; v < 2; ++v) {
            bad = c;
            rcal_real_t* const fields[10] = {&bad.position_tolerance,         &bad.rotation_tolerance,
                                             &bad.step_tolerance,             &bad.rotation_weight,
                                             &bad.damping_threshold,          &bad.max_damping,
                                             &bad.rotation_damping_threshold, &bad.rotation_max_damping,
                                             &bad.saturation_margin,          &bad.trust_radius};
            *fields[f] = bad_values[v];
            assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
        }
    }
    bad = c;
    bad.rotation_weight = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad = c;
    bad.saturation_margin = RCAL_REAL_C(0.6);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad.saturation_margin = RCAL_REAL_C(0.0);
    bad.max_damping = RCAL_REAL_C(0.0);
    bad.trust_radius = RCAL_REAL_C(0.0); /* off */
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_OK);
}

/* A measuring arm: the calibrated FK (rcal_compute_fk of cal.calibrated) at measured
 * joints is the true tool pose. */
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
        assert_int_equal(rcal_compute_fk(&fixture.cal.calibrated, &fixture.kin, q), RCAL_OK);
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
    assert_int_equal(rcal_compute_fk(&fixture.cal.calibrated, &fixture.kin, q_bad), RCAL_E_NONFINITE);
}

/* Continuity (issue 12): along random lines in joint space through a singular
 * configuration, the finite-difference slope of dq(q_d) = q_c - q_d between targets
 * h = 1e-4 rad apart stays bounded: max_i |dq_i(q + h u) - dq_i(q)| / h <= slope_max
 * (|u| = 1), bound 10. The lines cross the singularity at t = 0 and run 0.1 rad either
 * side. A jump of the old kind (accept/reject, whole-step scaling, a switched damping)
 * would show as a slope of jump / h: 0.1 deg reads 17, the 0.63 deg of issue 12 110.
 * Where the never-worse safeguard blends the last iterate back towards q_d (targets
 * beyond the bound, whose iterate got worse than q_d) the slope is steeper, and is
 * bounded separately. */
static double blended_slope; /* the worst slope between rows where the safeguard blends */

static double line_slope(const rcal_real_t* q_s, uint64_t* rng, const double half_length, const int steps)
{
    const uint32_t n = fixture.robot.joint_count;
    double u[RCAL_MAX_JOINTS];
    double norm = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        u[i] = rcal_test_uniform(rng, -1.0, 1.0);
        norm += u[i] * u[i];
    }
    for (uint32_t i = 0; i < n; ++i) {
        u[i] /= sqrt(norm);
    }
    const double h = 2.0 * half_length / steps;
    double worst = 0.0;
    double prev[RCAL_MAX_JOINTS];
    int prev_blended = 0;
    for (int k = 0; k <= steps; ++k) {
        const double t = -half_length + h * k;
        rcal_real_t q_d[RCAL_MAX_JOINTS];
        rcal_real_t q_c[RCAL_MAX_JOINTS];
        for (uint32_t i = 0; i < n; ++i) {
            q_d[i] = (rcal_real_t)((double)q_s[i] + t * u[i]);
        }
        const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        assert_true((s == RCAL_OK) || (s == RCAL_E_ORIENTATION_LIMITED) || (s == RCAL_E_SINGULAR) ||
                    (s == RCAL_E_CLAMPED) || (s == RCAL_E_NOT_CONVERGED));
        assert_true(truth_norm2(q_d, q_c, fixture.cal.task_dim) <=
                    truth_norm2(q_d, q_d, fixture.cal.task_dim) + RCAL_TOL(1e-24, 1e-13));
        const int blended = fixture.data.blend < RCAL_REAL_C(1.0);
        for (uint32_t i = 0; i < n; ++i) {
            const double d = (double)q_c[i] - (double)q_d[i];
            if (k > 0) {
                if (blended || prev_blended) {
                    blended_slope = fmax(blended_slope, fabs(d - prev[i]) / h);
                } else {
                    worst = fmax(worst, fabs(d - prev[i]) / h);
                }
            }
            prev[i] = d;
        }
        prev_blended = blended;
    }
    return worst;
}

typedef struct {
    const char* what;
    int joint;    /* the joint set to the singular value */
    double value; /* [rad] */
} singular_t;

static void check_continuity(const arm_t* arm, const uint64_t seed, const singular_t* cases, const int count,
                             const double slope_max)
{
    load_arm(arm, 6U, seed, 1e-3, 1e-3); /* a few mm and about 0.3 deg at the tool */
    uint64_t rng = seed * 13U + 5U;
    for (int c = 0; c < count; ++c) {
        double worst = 0.0;
        for (int line = 0; line < 6; ++line) {
            rcal_real_t q_s[RCAL_MAX_JOINTS];
            random_q(&rng, q_s);
            if (cases[c].joint >= 0) {
                q_s[cases[c].joint] = (rcal_real_t)cases[c].value;
            }
            worst = fmax(worst, line_slope(q_s, &rng, 0.1, 2000));
        }
        print_message("    %s: largest slope of dq along 6 lines of +-0.1 rad: %.3f (bound %.1f); where the "
                      "never-worse safeguard blends: %.3f (bound 50)\n",
                      cases[c].what, worst, slope_max, blended_slope);
        assert_true(worst <= slope_max);
        assert_true(blended_slope <= 50.0);
        blended_slope = 0.0;
    }
}

static void test_correct_is_continuous_through_singularities(void** state)
{
    (void)state;
    const singular_t puma_cases[] = {
        {"PUMA 560 wrist (q5 = 0)", 4, 0.0},
        {"PUMA 560 elbow stretched", 2, -atan2(0.4318, 0.0203)},
        {"PUMA 560 anywhere", -1, 0.0},
    };
    check_continuity(&puma6, 160, puma_cases, 3, 10.0);
    const singular_t ur5_cases[] = {
        {"UR5 wrist (q5 = 0)", 4, 0.0},
        {"UR5 elbow (q3 = 0)", 2, 0.0},
    };
    check_continuity(&ur5, 161, ur5_cases, 2, 10.0);
    const singular_t iiwa_cases[] = {
        {"iiwa elbow (q4 = 0)", 3, 0.0},
        {"iiwa wrist (q6 = 0)", 5, 0.0},
        {"iiwa shoulder (q2 = 0)", 1, 0.0},
    };
    check_continuity(&iiwa7, 162, iiwa_cases, 3, 10.0);
}

/* UR5 shoulder singularity: the wrist centre (joint 5's origin) on the axis of joint 1,
 * found on a line of q2 by the tests' own double FK. */
static void test_correct_is_continuous_through_ur5_shoulder(void** state)
{
    (void)state;
    load_arm(&ur5, 6U, 163, 1e-3, 1e-3);
    uint64_t rng = 164;
    double worst = 0.0;
    for (int line = 0; line < 6; ++line) {
        rcal_real_t q_s[6];
        random_q(&rng, q_s);
        q_s[2] = (rcal_real_t)rcal_test_uniform(&rng, 0.5, 2.0);
        q_s[4] = (rcal_real_t)rcal_test_uniform(&rng, 0.5, 1.5);
        double best = 1e9;
        double at = 0.0;
        for (int k = -3600; k <= 3600; ++k) {
            double q[6];
            for (int i = 0; i < 6; ++i) {
                q[i] = (double)q_s[i];
            }
            q[1] = k * PI / 3600.0;
            rcal_test_mat4_t w;
            rcal_test_dh_fk(ur5_rows, 4, q, NULL, NULL, &w); /* joint 5's frame */
            const double d = hypot(w.m[3], w.m[7]);
            if (d < best) {
                best = d;
                at = q[1];
            }
        }
        (void)best; /* UR5's shoulder offset keeps it a few cm off: the nearest approach */
        q_s[1] = (rcal_real_t)at;
        worst = fmax(worst, line_slope(q_s, &rng, 0.1, 2000));
    }
    print_message("    UR5 shoulder: largest slope of dq along 6 lines of +-0.1 rad: %.3f (bound 10); where the "
                  "safeguard blends: %.3f (bound 50)\n", worst, blended_slope);
    assert_true(worst <= 10.0);
    assert_true(blended_slope <= 50.0);
    blended_slope = 0.0;
}

/* G = 3 on a 6-DOF arm: the correction matches the full pose with the tool's rotation
 * taken as nominal, so where position data leaves the tool's own rotation nominal the
 * true tool orientation lands on the nominal promise too (a minimum-norm tool-point
 * correction would turn it by about the correction's size). */
static void test_correct_position_data_keeps_nominal_tool_orientation(void** state)
{
    (void)state;
    load_arm(&ur5, 3U, 165, 1e-3, 1e-3);
    /* the true tool rotation = nominal: the chain before it carries the rotation errors */
    for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) {
            fixture.truth.link[6].m[4 * k + c] = fixture.nominal.link[6].m[4 * k + c];
        }
    }
    rcal_test_model_from_chain(&fixture.cal.calibrated, &fixture.truth);
    uint64_t rng = 166;
    int checked = 0;
    double worst_before = 0.0;
    for (int k = 0; (k < 2000) && (checked < 100); ++k) {
        rcal_real_t q_d[6];
        random_q(&rng, q_d);
        double s1 = 0.0;
        double s2 = 0.0;
        block_sigmas(q_d, 3U, &s1, &s2);
        if ((s1 < 0.25) || (s2 < 0.2) || (sigma_min(q_d, 6U) < 0.06)) {
            continue;
        }
        rcal_real_t q_c[6];
        assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_OK);
        double p = 0.0;
        double r = 0.0;
        truth_error(q_d, q_c, 6U, &p, &r); /* the true robot's whole rotation */
        RCAL_ASSERT_NEAR(p, 0.0, RCAL_TOL(1e-9, 1e-5), 0.0);
        RCAL_ASSERT_NEAR(r, 0.0, RCAL_TOL(1e-9, 2e-5), 0.0);
        RCAL_ASSERT_NEAR(fixture.data.rotation_error, r, RCAL_TOL(1e-9, 2e-5), 0.0);
        truth_error(q_d, q_d, 6U, &p, &r);
        worst_before = fmax(worst_before, r);
        ++checked;
    }
    assert_int_equal(checked, 100);
    assert_true(worst_before > 1e-3); /* the orientation error was real */
}

/* Joint limits: targets near and on a limit of every joint never give a command
 * beyond it; targets beyond a limit are refused with their own status, q_c untouched. */
static void test_correct_never_leaves_joint_limits(void** state)
{
    (void)state;
    const arm_t* arms[2] = {&puma6, &ur5};
    for (int a = 0; a < 2; ++a) {
        load_arm(arms[a], 6U, 167 + (uint64_t)a, 1e-3, 1e-3);
        uint64_t rng = 170 + (uint64_t)a;
        int beyond_wanted = 0;
        for (int k = 0; k < 600; ++k) {
            rcal_real_t q_d[6];
            random_q(&rng, q_d);
            for (int i = 0; i < 6; ++i) {
                fixture.cal.joint_min[i] = q_d[i] - RCAL_REAL_C(1.0);
                fixture.cal.joint_max[i] = q_d[i] + RCAL_REAL_C(1.0);
            }
            const int j = k % 6;
            /* on the limit, or within 0.001..2 deg of it */
            const double gap = (k % 3 == 0) ? 0.0 : rcal_test_uniform(&rng, 1.7e-5, 0.035);
            if ((k / 6) % 2) {
                fixture.cal.joint_max[j] = (rcal_real_t)((double)q_d[j] + gap);
            } else {
                fixture.cal.joint_min[j] = (rcal_real_t)((double)q_d[j] - gap);
            }
            rcal_real_t free_c[6];
            const rcal_calibration_t limited = fixture.cal;
            for (int i = 0; i < 6; ++i) {
                fixture.cal.joint_min[i] = -RCAL_JOINT_LIMIT_NONE;
                fixture.cal.joint_max[i] = RCAL_JOINT_LIMIT_NONE;
            }
            (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, free_c);
            fixture.cal = limited;
            beyond_wanted += ((free_c[j] > fixture.cal.joint_max[j]) || (free_c[j] < fixture.cal.joint_min[j])) ? 1 : 0;
            rcal_real_t q_c[6];
            const rcal_status_t s = rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
            assert_int_not_equal(s, RCAL_E_JOINT_LIMIT);
            for (int i = 0; i < 6; ++i) {
                assert_true(q_c[i] >= fixture.cal.joint_min[i]);
                assert_true(q_c[i] <= fixture.cal.joint_max[i]);
            }
            assert_true(truth_norm2(q_d, q_c, 6U) <= truth_norm2(q_d, q_d, 6U) + RCAL_TOL(1e-24, 1e-13));
            /* beyond the limit: refused */
            out_t out;
            guard_out(&out, 0);
            rcal_real_t beyond[6];
            memcpy(beyond, q_d, sizeof(beyond));
            beyond[j] = ((k / 6) % 2) ? (rcal_real_t)((double)fixture.cal.joint_max[j] + 1e-3)
                                      : (rcal_real_t)((double)fixture.cal.joint_min[j] - 1e-3);
            assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, beyond, out.q),
                             RCAL_E_JOINT_LIMIT);
            check_out_guards(&out, 0);
        }
        print_message("    %s: 600 targets on or near a joint limit, %d of whose unlimited corrections cross it: "
                      "none beyond\n", a ? "UR5" : "PUMA 560", beyond_wanted);
        assert_true(beyond_wanted > 100);
    }
}

/* rotation_error is an angle [rad], not its sine: a calibration whose tool is turned by
 * 2.5 rad about x, with joints that may not move, leaves exactly that angle (sin 2.5 =
 * 0.598), for G = 6 the rotation and for G = 5 the tool axis. */
static void test_correct_rotation_error_is_an_angle(void** state)
{
    (void)state;
    const uint32_t gs[2] = {6U, 5U};
    for (int k = 0; k < 2; ++k) {
        load_arm(&puma6, gs[k], 180, 0.0, 0.0);
        rcal_test_mat4_t turn;
        rcal_test_mat4_rot('x', 2.5, &turn);
        rcal_test_mat4_mul(&fixture.truth.link[6], &turn, &fixture.truth.link[6]);
        rcal_test_model_from_chain(&fixture.cal.calibrated, &fixture.truth);
        for (int i = 0; i < 6; ++i) {
            fixture.cal.max_correction[i] = RCAL_REAL_C(1e-9);
        }
        const rcal_real_t q_d[6] = {RCAL_REAL_C(0.3), RCAL_REAL_C(-0.7), RCAL_REAL_C(0.4),
                                    RCAL_REAL_C(1.1), RCAL_REAL_C(-0.9), RCAL_REAL_C(0.2)};
        rcal_real_t q_c[6];
        (void)rcal_correct_joints(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        RCAL_ASSERT_NEAR(fixture.data.rotation_error, 2.5, RCAL_TOL(1e-6, 1e-4), 0.0);
        RCAL_ASSERT_NEAR(fixture.data.position_error, 0.0, RCAL_TOL(1e-8, 1e-5), 0.0);
    }
}

/* --- tracking mode (rcal_correct_joints_tracking) -------------------------------- */

/* A q_d whose stateless correction converges (status RCAL_OK), drawn at random. */
static void ordinary_q(uint64_t* rng, rcal_real_t* q_d)
{
    rcal_correction_data_t probe;
    rcal_correction_data_init(&probe, &fixture.robot);
    for (int attempt = 0; attempt < 100; ++attempt) {
        random_q(rng, q_d);
        rcal_real_t q_c[RCAL_MAX_JOINTS];
        if (rcal_correct_joints(&fixture.cal, &fixture.config, &probe, q_d, q_c) == RCAL_OK) {
            return;
        }
    }
    fail_msg("no ordinary target in 100 draws");
}

/* load_arm (G = 6, errors `error` m and rad) with a rate limit [rad/s] at 1 kHz; r. */
static double load_tracking(const arm_t* arm, const uint64_t seed, const double error, const double rate)
{
    load_arm(arm, 6U, seed, error, error);
    fixture.config.max_correction_rate = (rcal_real_t)rate;
    fixture.config.period = RCAL_REAL_C(0.001);
    assert_int_equal(rcal_correction_config_validate(&fixture.config), RCAL_OK);
    return rate * 0.001;
}

/* The per-tick change of the correction, measured from the commands: max_i
 * |(q_c - q_d)[i] - (prev_c - prev_d)[i]| in double. */
static double tick_change(const rcal_real_t* q_d, const rcal_real_t* q_c, const double* previous, double* delta)
{
    double worst = 0.0;
    for (uint32_t i = 0; i < fixture.robot.joint_count; ++i) {
        delta[i] = (double)q_c[i] - (double)q_d[i];
        worst = fmax(worst, fabs(delta[i] - previous[i]));
    }
    return worst;
}

/* Rounding of q_d + delta in the command (a few ulps of a joint value near pi). */
#define TICK_SLACK RCAL_TOL(1e-14, 1e-6)

/* Through the PUMA 560 and UR5 wrist singularities at 0.002 rad per tick (a fast move:
 * the stateless correction changes faster than the limit allows), rate limit 0.2 rad/s
 * at 1 kHz: no tick changes the correction by more than 2e-4 rad, the stateless answer
 * would have; once the target stops the output catches up with the stateless answer
 * exactly and puts the true robot on target. */
static void test_tracking_rate_limit_holds_every_tick(void** state)
{
    (void)state;
    const arm_t* arms[2] = {&puma6, &ur5};
    for (int a = 0; a < 2; ++a) {
        const double r = load_tracking(arms[a], 180 + (uint64_t)a, 2e-3, 0.2);
        const uint32_t n = fixture.robot.joint_count;
        uint64_t rng = 190 + (uint64_t)a;
        rcal_real_t start[RCAL_MAX_JOINTS];
        ordinary_q(&rng, start);
        start[4] = RCAL_REAL_C(-0.3); /* q5 from -0.3 to +0.3 rad through the wrist singularity */
        rcal_correction_data_t stateless_data;
        rcal_correction_data_init(&stateless_data, &fixture.robot);
        double previous[RCAL_MAX_JOINTS] = {0};
        double previous_free[RCAL_MAX_JOINTS] = {0};
        double worst = 0.0;
        double worst_free = 0.0;
        double worst_reported = 0.0;
        rcal_real_t q_d[RCAL_MAX_JOINTS];
        rcal_real_t q_c[RCAL_MAX_JOINTS];
        rcal_real_t q_free[RCAL_MAX_JOINTS];
        const int moving = 300;
        int k = 0;
        for (; k < moving + 2000; ++k) {
            memcpy(q_d, start, sizeof(q_d));
            const int t = (k < moving) ? k : moving;
            q_d[4] = (rcal_real_t)(-0.3 + 0.002 * t);
            q_d[3] = (rcal_real_t)((double)start[3] + 0.001 * t);
            const rcal_status_t s = rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
            assert_true((s == RCAL_OK) || (s == RCAL_E_ORIENTATION_LIMITED) || (s == RCAL_E_SINGULAR) ||
                        (s == RCAL_E_CLAMPED) || (s == RCAL_E_NOT_CONVERGED));
            (void)rcal_correct_joints(&fixture.cal, &fixture.config, &stateless_data, q_d, q_free);
            double delta[RCAL_MAX_JOINTS];
            double delta_free[RCAL_MAX_JOINTS];
            worst = fmax(worst, tick_change(q_d, q_c, previous, delta));
            if (k > 0) {
                worst_free = fmax(worst_free, tick_change(q_d, q_free, previous_free, delta_free));
            } else {
                (void)tick_change(q_d, q_free, previous_free, delta_free);
            }
            memcpy(previous, delta, sizeof(previous));
            memcpy(previous_free, delta_free, sizeof(previous_free));
            worst_reported = fmax(worst_reported, (double)fixture.data.tracking.max_change);
            assert_false(fixture.data.tracking.forced);
            for (uint32_t i = 0; i < n; ++i) {
                assert_true(fabs((double)q_c[i] - (double)q_d[i]) <= (double)fixture.cal.max_correction[i]);
            }
            if ((k >= moving) && (fixture.data.tracking.lag == RCAL_REAL_C(0.0))) {
                break;
            }
        }
        print_message("    %s: largest per-tick change of the correction %.3g rad tracking (limit %.3g), %.3g "
                      "stateless; caught up %d ticks after the target stopped\n",
                      a ? "UR5" : "PUMA 560", worst, r, worst_free, k - moving);
        assert_true(worst <= r + TICK_SLACK);
        /* The reported change is the stored delta's, fl(previous +- r), which differs from
         * previous +- r by half an ulp of |delta| <= the bound (float: 5.2e-9 rad at 5 deg). */
        const double ulp_slack = RCAL_TOL(1e-16, 0.5 * FLT_EPSILON * (double)fixture.cal.max_correction[0]);
        assert_true(worst_reported <= r * (1.0 + 1e-6) + ulp_slack);
        assert_true(worst_reported >= r * 0.999); /* it did limit */
        assert_true(worst_free > 3.0 * r);        /* the stateless answer would have stepped */
        assert_true(fixture.data.tracking.rate_limited > 10U);
        assert_true(k < moving + 2000);
        /* caught up: the stateless answer exactly, the true robot where it would be */
        assert_memory_equal(q_c, q_free, n * sizeof(rcal_real_t));
        double p = 0.0;
        double rot = 0.0;
        double p0 = 0.0;
        truth_error(q_d, q_c, 6U, &p, &rot);
        truth_error(q_d, q_d, 6U, &p0, &rot);
        assert_true(p < 0.05 * p0);
    }
}

/* A calibration swap in the slot, at rest and mid-trajectory: the identity record
 * (sequence 0) gives no correction; installing the calibration of the true robot
 * blends its correction in at the rate limit, each tick <= r, in ceil(max|dq*| / r)
 * ticks, after which the command is the stateless one exactly and the true robot is on
 * target; a second calibration (a different true robot, sequence 2) installed while the
 * target moves blends in the same way. */
static void test_tracking_blends_in_a_new_calibration(void** state)
{
    (void)state;
    const double r = load_tracking(&puma6, 200, 2e-3, 0.5);
    const uint32_t n = fixture.robot.joint_count;
    static rcal_slot_t slot;
    assert_int_equal(rcal_slot_init(&slot, &fixture.robot, hash, NULL), RCAL_OK);
    uint64_t rng = 201;
    rcal_real_t q_d[RCAL_MAX_JOINTS];
    ordinary_q(&rng, q_d);
    rcal_real_t q_c[RCAL_MAX_JOINTS];
    double previous[RCAL_MAX_JOINTS] = {0};
    double delta[RCAL_MAX_JOINTS];
    for (int k = 0; k < 5; ++k) {
        const rcal_calibration_t* cal = rcal_slot_acquire(&slot);
        assert_int_equal(rcal_correct_joints_tracking(cal, &fixture.config, &fixture.data, q_d, q_c), RCAL_OK);
        rcal_slot_release(&slot, cal);
        assert_memory_equal(q_c, q_d, n * sizeof(rcal_real_t)); /* identity: no correction */
    }
    assert_int_equal(fixture.data.tracking.calibration_changes, 0U);
    fixture.cal.sequence = 1U;
    assert_int_equal(rcal_slot_install(&slot, &fixture.cal), RCAL_OK);
    rcal_real_t q_free[RCAL_MAX_JOINTS];
    rcal_correction_data_t stateless_data;
    rcal_correction_data_init(&stateless_data, &fixture.robot);
    assert_int_equal(rcal_correct_joints(&fixture.cal, &fixture.config, &stateless_data, q_d, q_free), RCAL_OK);
    double wanted = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        wanted = fmax(wanted, fabs((double)q_free[i] - (double)q_d[i]));
    }
    const int expected = (int)ceil(wanted / r);
    int ticks = 0;
    double worst = 0.0;
    while (ticks < 100000) {
        const rcal_calibration_t* cal = rcal_slot_acquire(&slot);
        (void)rcal_correct_joints_tracking(cal, &fixture.config, &fixture.data, q_d, q_c);
        rcal_slot_release(&slot, cal);
        ticks++;
        worst = fmax(worst, tick_change(q_d, q_c, previous, delta));
        memcpy(previous, delta, sizeof(previous));
        if (fixture.data.tracking.lag == RCAL_REAL_C(0.0)) {
            break;
        }
    }
    print_message("    swap at rest: largest correction %.4f deg blended in over %d ticks (expected %d), largest "
                  "per-tick change %.3g rad (limit %.3g)\n",
                  wanted * 180.0 / PI, ticks, expected, worst, r);
    assert_int_equal(fixture.data.tracking.calibration_changes, 1U);
    assert_true(expected > 5);
    assert_true(abs(ticks - expected) <= 1);
    assert_true(worst <= r + TICK_SLACK);
    assert_memory_equal(q_c, q_free, n * sizeof(rcal_real_t));
    double p = 0.0;
    double rot = 0.0;
    truth_error(q_d, q_c, 6U, &p, &rot);
    assert_true(p < RCAL_TOL(1e-9, 2e-5));
    assert_true(rot < RCAL_TOL(1e-9, 2e-5));

    /* Mid-trajectory: another true robot, installed while q_d moves 1e-4 rad per tick. */
    rcal_test_chain_t truth2;
    uint64_t prng = 202;
    rcal_test_chain_perturb(&fixture.nominal, &prng, 3e-3, 3e-3, &truth2);
    static rcal_calibration_t cal2;
    rcal_model_t robot2;
    rcal_test_calibration(&cal2, &robot2, &fixture.nominal, &truth2, 6U, hash);
    cal2.sequence = 2U;
    double moved_wanted = 0.0;
    worst = 0.0;
    int swap_tick = 50;
    int caught = -1;
    rcal_real_t start[RCAL_MAX_JOINTS];
    memcpy(start, q_d, sizeof(start));
    for (int k = 0; k < 20000; ++k) {
        for (uint32_t i = 0; i < n; ++i) {
            q_d[i] = (rcal_real_t)((double)start[i] + 1e-4 * (double)((k < 1000) ? k : 1000) * ((i % 2) ? 1.0 : -1.0));
        }
        if (k == swap_tick) {
            assert_int_equal(rcal_slot_install(&slot, &cal2), RCAL_OK);
        }
        const rcal_calibration_t* cal = rcal_slot_acquire(&slot);
        (void)rcal_correct_joints_tracking(cal, &fixture.config, &fixture.data, q_d, q_c);
        (void)rcal_correct_joints(cal, &fixture.config, &stateless_data, q_d, q_free);
        rcal_slot_release(&slot, cal);
        worst = fmax(worst, tick_change(q_d, q_c, previous, delta));
        memcpy(previous, delta, sizeof(previous));
        if (k == swap_tick) {
            for (uint32_t i = 0; i < n; ++i) {
                moved_wanted = fmax(moved_wanted, fabs(delta[i] - ((double)q_free[i] - (double)q_d[i])));
            }
            moved_wanted = fmax(moved_wanted, (double)fixture.data.tracking.lag);
            assert_true(fixture.data.tracking.lag > RCAL_REAL_C(0.0)); /* it did not step */
        }
        if ((k > swap_tick) && (caught < 0) && (fixture.data.tracking.lag == RCAL_REAL_C(0.0))) {
            caught = k;
        }
        if (caught >= 0) {
            assert_memory_equal(q_c, q_free, n * sizeof(rcal_real_t));
            if (k > caught + 10) {
                break;
            }
        }
    }
    print_message("    swap mid-trajectory: %.4f deg apart at the swap, caught up after %d ticks, largest per-tick "
                  "change %.3g rad (limit %.3g)\n",
                  moved_wanted * 180.0 / PI, caught - swap_tick, worst, r);
    assert_int_equal(fixture.data.tracking.calibration_changes, 2U);
    assert_true(caught > swap_tick + 5);
    assert_true(worst <= r + TICK_SLACK);
    /* the true robot of the second calibration lands on target */
    fixture.truth = truth2;
    truth_error(q_d, q_c, 6U, &p, &rot);
    assert_true(p < RCAL_TOL(1e-9, 2e-5));
}

/* The first call after init, and after a reset, starts from a zero correction; refused
 * targets leave q_c and the tracking state untouched; bad rates and periods are
 * refused by validation. */
static void test_tracking_reset_and_refusals(void** state)
{
    (void)state;
    load_arm(&ur5, 6U, 210, 3e-3, 3e-3);
    const uint32_t n = fixture.robot.joint_count;
    const double r = (double)fixture.config.max_correction_rate * (double)fixture.config.period;
    assert_true(fabs(r - 5e-4) < 1e-9); /* defaults 0.5 rad/s, 1 ms */
    uint64_t rng = 211;
    rcal_real_t q_d[RCAL_MAX_JOINTS];
    ordinary_q(&rng, q_d);
    rcal_real_t q_c[RCAL_MAX_JOINTS];
    const double zero[RCAL_MAX_JOINTS] = {0};
    double delta[RCAL_MAX_JOINTS];
    assert_false(fixture.data.tracking.active);
    (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
    assert_true(fixture.data.tracking.active);
    assert_true(tick_change(q_d, q_c, zero, delta) <= r + TICK_SLACK);
    assert_true(fixture.data.tracking.lag > RCAL_REAL_C(0.0));
    for (int k = 0; k < 2000 && fixture.data.tracking.lag > RCAL_REAL_C(0.0); ++k) {
        (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
    }
    assert_true(fixture.data.tracking.lag == RCAL_REAL_C(0.0));
    assert_true(tick_change(q_d, q_c, zero, delta) > 3.0 * r);
    /* refusals: q_c and the state untouched */
    const rcal_correction_tracking_t before = fixture.data.tracking;
    out_t out;
    guard_out(&out, 0);
    rcal_real_t beyond[RCAL_MAX_JOINTS];
    memcpy(beyond, q_d, sizeof(beyond));
    fixture.cal.joint_max[2] = q_d[2];
    beyond[2] = (rcal_real_t)((double)q_d[2] + 1e-3);
    assert_int_equal(rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, beyond, out.q),
                     RCAL_E_JOINT_LIMIT);
    beyond[2] = q_d[2];
    beyond[1] = (rcal_real_t)NAN;
    assert_int_equal(rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, beyond, out.q),
                     RCAL_E_NONFINITE);
    check_out_guards(&out, 0);
    assert_memory_equal(&before, &fixture.data.tracking, sizeof(before));
    fixture.cal.joint_max[2] = RCAL_JOINT_LIMIT_NONE;
    /* reset: from zero again, counters kept */
    const uint32_t limited = fixture.data.tracking.rate_limited;
    rcal_correction_tracking_reset(&fixture.data);
    assert_false(fixture.data.tracking.active);
    assert_int_equal(fixture.data.tracking.rate_limited, limited);
    (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
    assert_true(tick_change(q_d, q_c, zero, delta) <= r + TICK_SLACK);
    assert_true(tick_change(q_d, q_c, zero, delta) >= 0.999 * r);
    assert_int_equal(fixture.data.tracking.calibration_changes, 0U);
    /* in place */
    rcal_real_t in_place[RCAL_MAX_JOINTS];
    memcpy(in_place, q_d, sizeof(in_place));
    rcal_correction_data_t copy = fixture.data;
    (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
    (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &copy, in_place, in_place);
    assert_memory_equal(q_c, in_place, n * sizeof(rcal_real_t));
    /* validation */
    rcal_correction_config_t bad = fixture.config;
    bad.max_correction_rate = RCAL_REAL_C(0.0);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad.max_correction_rate = (rcal_real_t)INFINITY;
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad = fixture.config;
    bad.period = RCAL_REAL_C(-0.001);
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
    bad.period = (rcal_real_t)NAN;
    assert_int_equal(rcal_correction_config_validate(&bad), RCAL_E_ARG);
}

/* A target driven towards a joint limit faster than its correction, which points past
 * the limit, may shrink: q_c stays within the limit (held on it), `forced` says so, and
 * the change per tick is within r plus the target's own motion. */
static void test_tracking_keeps_joint_limits(void** state)
{
    (void)state;
    const double r = load_tracking(&puma6, 220, 3e-3, 0.01);
    const uint32_t n = fixture.robot.joint_count;
    uint64_t rng = 221;
    rcal_real_t q_d[RCAL_MAX_JOINTS];
    ordinary_q(&rng, q_d);
    rcal_real_t q_c[RCAL_MAX_JOINTS];
    for (int k = 0; k < 100000 && !(fixture.data.tracking.active && fixture.data.tracking.lag == RCAL_REAL_C(0.0));
         ++k) {
        (void)rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
    }
    /* the joint with the largest correction, and a limit 0.05 rad beyond q_d in its direction */
    uint32_t j = 0;
    for (uint32_t i = 1; i < n; ++i) {
        j = (fabs((double)fixture.data.tracking.delta[i]) > fabs((double)fixture.data.tracking.delta[j])) ? i : j;
    }
    const double dj = (double)fixture.data.tracking.delta[j];
    assert_true(fabs(dj) > 1e-3);
    const double sign = (dj > 0.0) ? 1.0 : -1.0;
    if (sign > 0.0) {
        fixture.cal.joint_max[j] = (rcal_real_t)((double)q_d[j] + 0.05);
    } else {
        fixture.cal.joint_min[j] = (rcal_real_t)((double)q_d[j] - 0.05);
    }
    const double step = 0.002;
    double previous[RCAL_MAX_JOINTS];
    double delta[RCAL_MAX_JOINTS];
    for (uint32_t i = 0; i < n; ++i) {
        previous[i] = (double)fixture.data.tracking.delta[i];
    }
    const double start = (double)q_d[j];
    double worst = 0.0;
    for (int k = 1; k <= 25; ++k) { /* q_d[j] onto the limit itself */
        q_d[j] = (rcal_real_t)(start + sign * step * k);
        if (k == 25) {
            q_d[j] = (sign > 0.0) ? fixture.cal.joint_max[j] : fixture.cal.joint_min[j];
        }
        const rcal_status_t s = rcal_correct_joints_tracking(&fixture.cal, &fixture.config, &fixture.data, q_d, q_c);
        assert_int_not_equal(s, RCAL_E_JOINT_LIMIT);
        for (uint32_t i = 0; i < n; ++i) {
            assert_true(q_c[i] >= fixture.cal.joint_min[i]);
            assert_true(q_c[i] <= fixture.cal.joint_max[i]);
        }
        worst = fmax(worst, tick_change(q_d, q_c, previous, delta));
        memcpy(previous, delta, sizeof(previous));
    }
    print_message("    target driven onto a joint limit: %u forced ticks, largest per-tick change %.3g rad "
                  "(r %.3g + target step %.3g)\n",
                  (unsigned)fixture.data.tracking.forced_count, worst, r, step);
    assert_true(fixture.data.tracking.forced_count > 0U);
    assert_true(worst <= r + step + TICK_SLACK);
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
        cmocka_unit_test(test_correct_redundant_step_is_minimum_norm),
        cmocka_unit_test(test_correct_under_actuated_reaches_least_squares_optimum),
        cmocka_unit_test(test_correct_wrist_singularity_keeps_position_first),
        cmocka_unit_test(test_correct_elbow_stretched_is_damped_and_bounded),
        cmocka_unit_test(test_correct_singularity_estimate_brackets_sigma_min),
        cmocka_unit_test(test_correct_clamps_each_joint_to_its_bound),
        cmocka_unit_test(test_correct_one_step_is_not_converged_but_closer),
        cmocka_unit_test(test_correct_never_worse_fallback_returns_q_d),
        cmocka_unit_test(test_correct_identity_calibration_returns_target_unchanged),
        cmocka_unit_test(test_correct_in_place_equals_separate_output),
        cmocka_unit_test(test_correct_invalid_input_leaves_output_untouched),
        cmocka_unit_test(test_correct_overflow_is_reported_not_propagated),
        cmocka_unit_test(test_correct_counters_count_every_outcome),
        cmocka_unit_test(test_correction_config_defaults_and_validation),
        cmocka_unit_test(test_corrected_fk_is_true_tool_pose),
        cmocka_unit_test(test_correct_is_continuous_through_singularities),
        cmocka_unit_test(test_correct_is_continuous_through_ur5_shoulder),
        cmocka_unit_test(test_correct_position_data_keeps_nominal_tool_orientation),
        cmocka_unit_test(test_correct_never_leaves_joint_limits),
        cmocka_unit_test(test_correct_rotation_error_is_an_angle),
        cmocka_unit_test(test_tracking_rate_limit_holds_every_tick),
        cmocka_unit_test(test_tracking_blends_in_a_new_calibration),
        cmocka_unit_test(test_tracking_reset_and_refusals),
        cmocka_unit_test(test_tracking_keeps_joint_limits),
    };
    return cmocka_run_group_tests_name("correction", tests, NULL, NULL);
}
