/* Forward kinematics, Jacobian and pose differences of the firmware core, against
 * closed-form values, an independent 4x4 DH product, and central differences. */
#include <math.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_internal.h" /* the correction's kinematics steps */
#include "rcal_test.h"
#include "rcal_test_models.h"

#define PI 3.14159265358979323846

/* Static fixture: a model, its data, and guard words right behind the data. */
typedef struct {
    rcal_model_t model;
    rcal_data_t data;
    uint32_t guard[4];
} fixture_t;

static fixture_t fixture;

static void load(const rcal_test_dh_t* rows, const uint32_t n, const rcal_test_mat4_t* base,
                 const rcal_test_mat4_t* tool)
{
    memset(&fixture, 0, sizeof(fixture));
    rcal_test_model_from_dh(&fixture.model, rows, n, base, tool);
    assert_int_equal(rcal_model_validate(&fixture.model), RCAL_OK);
    rcal_data_init(&fixture.data, &fixture.model);
    for (int i = 0; i < 4; ++i) {
        fixture.guard[i] = RCAL_GUARD_WORD;
    }
}

static void check_guards(void)
{
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
}

static void to_real(const double* in, rcal_real_t* out, const uint32_t n)
{
    for (uint32_t i = 0; i < n; ++i) {
        out[i] = (rcal_real_t)in[i];
    }
}

static void expect_pose(const rcal_transform_t* t, const rcal_test_mat4_t* want, const double tol)
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            RCAL_ASSERT_NEAR(t->R[3 * r + c], want->m[4 * r + c], tol, 0.0);
        }
        RCAL_ASSERT_NEAR(t->p[r], want->m[4 * r + 3], tol, 0.0);
    }
}

static void random_base_tool(uint64_t* rng, rcal_test_mat4_t* base, rcal_test_mat4_t* tool)
{
    rcal_test_mat4_t a;
    rcal_test_mat4_t b;
    rcal_test_mat4_trans(rcal_test_uniform(rng, -1, 1), rcal_test_uniform(rng, -1, 1),
                         rcal_test_uniform(rng, -1, 1), base);
    rcal_test_mat4_rot('z', rcal_test_uniform(rng, -PI, PI), &a);
    rcal_test_mat4_rot('y', rcal_test_uniform(rng, -PI, PI), &b);
    rcal_test_mat4_mul(base, &a, base);
    rcal_test_mat4_mul(base, &b, base);
    rcal_test_mat4_trans(rcal_test_uniform(rng, -0.2, 0.2), rcal_test_uniform(rng, -0.2, 0.2),
                         rcal_test_uniform(rng, 0, 0.3), tool);
    rcal_test_mat4_rot('x', rcal_test_uniform(rng, -PI, PI), &a);
    rcal_test_mat4_mul(tool, &a, tool);
}

static void test_fk_planar_2r_matches_closed_form(void** state)
{
    (void)state;
    load(rcal_test_planar2r, 2, NULL, NULL);
    const double l1 = 0.7;
    const double l2 = 0.4;
    uint64_t rng = 1;
    for (int k = 0; k < 50; ++k) {
        const double q[2] = {rcal_test_uniform(&rng, -PI, PI), rcal_test_uniform(&rng, -PI, PI)};
        rcal_real_t qr[2];
        to_real(q, qr, 2);
        assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, qr), RCAL_OK);
        const rcal_transform_t* t = rcal_get_tool_pose(&fixture.data);
        const double tol = RCAL_TOL(1e-15, 2e-6);
        RCAL_ASSERT_NEAR(t->p[0], l1 * cos(q[0]) + l2 * cos(q[0] + q[1]), tol, 0.0);
        RCAL_ASSERT_NEAR(t->p[1], l1 * sin(q[0]) + l2 * sin(q[0] + q[1]), tol, 0.0);
        RCAL_ASSERT_NEAR(t->p[2], 0.0, tol, 0.0);
        RCAL_ASSERT_NEAR(t->R[0], cos(q[0] + q[1]), tol, 0.0);
        RCAL_ASSERT_NEAR(t->R[3], sin(q[0] + q[1]), tol, 0.0);
        RCAL_ASSERT_NEAR(t->R[8], 1.0, tol, 0.0);
        /* The elbow frame is joint 2's frame: at l1 from the base, turned by q1 + q2. */
        RCAL_ASSERT_NEAR(fixture.data.world_T_joint[1].p[0], l1 * cos(q[0]), tol, 0.0);
        RCAL_ASSERT_NEAR(fixture.data.world_T_joint[1].p[1], l1 * sin(q[0]), tol, 0.0);
    }
    check_guards();
}

static void test_fk_planar_3r_matches_closed_form(void** state)
{
    (void)state;
    load(rcal_test_planar3r, 3, NULL, NULL);
    uint64_t rng = 2;
    for (int k = 0; k < 50; ++k) {
        const double q[3] = {rcal_test_uniform(&rng, -PI, PI), rcal_test_uniform(&rng, -PI, PI),
                             rcal_test_uniform(&rng, -PI, PI)};
        rcal_real_t qr[3];
        to_real(q, qr, 3);
        assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, qr), RCAL_OK);
        const rcal_transform_t* t = rcal_get_tool_pose(&fixture.data);
        const double s1 = q[0];
        const double s2 = q[0] + q[1];
        const double s3 = q[0] + q[1] + q[2];
        const double tol = RCAL_TOL(1e-15, 2e-6);
        RCAL_ASSERT_NEAR(t->p[0], 0.5 * cos(s1) + 0.3 * cos(s2) + 0.2 * cos(s3), tol, 0.0);
        RCAL_ASSERT_NEAR(t->p[1], 0.5 * sin(s1) + 0.3 * sin(s2) + 0.2 * sin(s3), tol, 0.0);
        RCAL_ASSERT_NEAR(t->R[0], cos(s3), tol, 0.0);
        RCAL_ASSERT_NEAR(t->R[1], -sin(s3), tol, 0.0);
    }
}

/* By hand from the DH table at q = 0: frame 6 is frame 0 moved by
 * x = a2 + a3 = 0.4521, y = -d3 = -0.15005, z = d4 = 0.4318, with identity rotation. */
static void test_fk_puma560_zero_matches_hand_values(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    const rcal_real_t q[6] = {0};
    assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, q), RCAL_OK);
    const rcal_transform_t* t = rcal_get_tool_pose(&fixture.data);
    const double tol = RCAL_TOL(1e-15, 1e-6);
    RCAL_ASSERT_NEAR(t->p[0], 0.4521, tol, 0.0);
    RCAL_ASSERT_NEAR(t->p[1], -0.15005, tol, 0.0);
    RCAL_ASSERT_NEAR(t->p[2], 0.4318, tol, 0.0);
    const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int i = 0; i < 9; ++i) {
        RCAL_ASSERT_NEAR(t->R[i], eye[i], tol, 0.0);
    }
}

/* q2 = +90 deg swings the upper arm up: x = -d3 stays as y, the wrist centre rises to
 * z = a2 + ..., here derived by hand: p = (a3 cos... ) is covered by the DH product test;
 * this one pins the sign conventions: q1 = 90 deg turns the zero pose about z0. */
static void test_fk_puma560_q1_quarter_turn_rotates_about_base_z(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    const rcal_real_t q[6] = {RCAL_REAL_C(PI / 2), 0, 0, 0, 0, 0};
    assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, q), RCAL_OK);
    const rcal_transform_t* t = rcal_get_tool_pose(&fixture.data);
    const double tol = RCAL_TOL(1e-15, 1e-6);
    RCAL_ASSERT_NEAR(t->p[0], 0.15005, tol, 0.0);
    RCAL_ASSERT_NEAR(t->p[1], 0.4521, tol, 0.0);
    RCAL_ASSERT_NEAR(t->p[2], 0.4318, tol, 0.0);
}

static void check_against_dh_product(const rcal_test_dh_t* rows, const uint32_t n, const uint64_t seed)
{
    uint64_t rng = seed;
    rcal_test_mat4_t base;
    rcal_test_mat4_t tool;
    random_base_tool(&rng, &base, &tool);
    load(rows, n, &base, &tool);
    for (int k = 0; k < 100; ++k) {
        double q[RCAL_MAX_JOINTS];
        rcal_real_t qr[RCAL_MAX_JOINTS];
        for (uint32_t i = 0; i < n; ++i) {
            q[i] = (rows[i].type == RCAL_JOINT_REVOLUTE) ? rcal_test_uniform(&rng, -PI, PI)
                                                         : rcal_test_uniform(&rng, -0.5, 0.5);
        }
        to_real(q, qr, n);
        rcal_test_mat4_t want;
        rcal_test_dh_fk(rows, n, q, &base, &tool, &want);
        assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, qr), RCAL_OK);
        expect_pose(rcal_get_tool_pose(&fixture.data), &want, RCAL_TOL(1e-14, 1e-5));
    }
    check_guards();
}

static void test_fk_puma560_random_matches_dh_product(void** state)
{
    (void)state;
    check_against_dh_product(rcal_test_puma560, 6, 3);
}

static void test_fk_stanford_random_matches_dh_product(void** state)
{
    (void)state;
    check_against_dh_product(rcal_test_stanford, 6, 4);
}

static void test_fk_max_joints_random_matches_dh_product(void** state)
{
    (void)state;
    check_against_dh_product(rcal_test_mixed8, 8, 5);
}

/* Central differences: linear rows from the tool point, angular rows from
 * vee(dR/dq R^T), both independent of the Jacobian code. */
static void check_jacobian_fd(const rcal_test_dh_t* rows, const uint32_t n, const uint64_t seed)
{
    uint64_t rng = seed;
    rcal_test_mat4_t base;
    rcal_test_mat4_t tool;
    random_base_tool(&rng, &base, &tool);
    load(rows, n, &base, &tool);
    static rcal_data_t plus;
    static rcal_data_t minus;
    rcal_data_init(&plus, &fixture.model);
    rcal_data_init(&minus, &fixture.model);
    const double h = RCAL_TOL(1e-6, 1e-2);
    const double tol = RCAL_TOL(1e-8, 3e-3);
    for (int k = 0; k < 50; ++k) {
        rcal_real_t q[RCAL_MAX_JOINTS];
        for (uint32_t i = 0; i < n; ++i) {
            q[i] = (rcal_real_t)((rows[i].type == RCAL_JOINT_REVOLUTE) ? rcal_test_uniform(&rng, -PI, PI)
                                                                       : rcal_test_uniform(&rng, -0.5, 0.5));
        }
        assert_int_equal(rcal_compute_jacobian(&fixture.model, &fixture.data, q), RCAL_OK);
        assert_true(fixture.data.jacobian_valid);
        const rcal_transform_t* t = rcal_get_tool_pose(&fixture.data);
        for (uint32_t j = 0; j < n; ++j) {
            rcal_real_t qp[RCAL_MAX_JOINTS];
            rcal_real_t qm[RCAL_MAX_JOINTS];
            memcpy(qp, q, sizeof(qp));
            memcpy(qm, q, sizeof(qm));
            qp[j] = (rcal_real_t)(q[j] + h);
            qm[j] = (rcal_real_t)(q[j] - h);
            const double step = (double)qp[j] - (double)qm[j];
            assert_int_equal(rcal_compute_fk(&fixture.model, &plus, qp), RCAL_OK);
            assert_int_equal(rcal_compute_fk(&fixture.model, &minus, qm), RCAL_OK);
            double dR[9];
            for (int i = 0; i < 9; ++i) {
                dR[i] = ((double)plus.world_T_tool.R[i] - (double)minus.world_T_tool.R[i]) / step;
            }
            double W[9]; /* dR * R^T, skew-symmetric */
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    W[3 * r + c] = dR[3 * r] * t->R[3 * c] + dR[3 * r + 1] * t->R[3 * c + 1] +
                                   dR[3 * r + 2] * t->R[3 * c + 2];
                }
            }
            const double fd[6] = {
                ((double)plus.world_T_tool.p[0] - (double)minus.world_T_tool.p[0]) / step,
                ((double)plus.world_T_tool.p[1] - (double)minus.world_T_tool.p[1]) / step,
                ((double)plus.world_T_tool.p[2] - (double)minus.world_T_tool.p[2]) / step,
                0.5 * (W[7] - W[5]),
                0.5 * (W[2] - W[6]),
                0.5 * (W[3] - W[1]),
            };
            for (int r = 0; r < 6; ++r) {
                RCAL_ASSERT_NEAR(fixture.data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + (int)j], fd[r], tol, tol);
            }
        }
    }
    check_guards();
}

static void test_jacobian_puma560_matches_central_differences(void** state)
{
    (void)state;
    check_jacobian_fd(rcal_test_puma560, 6, 11);
}

static void test_jacobian_stanford_matches_central_differences(void** state)
{
    (void)state;
    check_jacobian_fd(rcal_test_stanford, 6, 12);
}

static void test_jacobian_max_joints_matches_central_differences(void** state)
{
    (void)state;
    check_jacobian_fd(rcal_test_mixed8, 8, 13);
}

/* J * dq predicts FK(q + dq) - FK(q) to first order (Pinocchio's "J q = v"). */
static void test_jacobian_times_small_step_predicts_motion(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    static rcal_data_t moved;
    rcal_data_init(&moved, &fixture.model);
    const rcal_real_t q[6] = {RCAL_REAL_C(0.3), RCAL_REAL_C(-0.7), RCAL_REAL_C(0.4),
                              RCAL_REAL_C(1.1), RCAL_REAL_C(-0.5), RCAL_REAL_C(0.2)};
    const double dq[6] = {1e-4, -2e-4, 1.5e-4, -1e-4, 2e-4, 3e-4};
    rcal_real_t q2[6];
    for (int i = 0; i < 6; ++i) {
        q2[i] = (rcal_real_t)(q[i] + dq[i]);
    }
    assert_int_equal(rcal_compute_jacobian(&fixture.model, &fixture.data, q), RCAL_OK);
    assert_int_equal(rcal_compute_fk(&fixture.model, &moved, q2), RCAL_OK);
    rcal_real_t e[6];
    rcal_pose_diff(&moved.world_T_tool, &fixture.data.world_T_tool, e);
    for (int r = 0; r < 6; ++r) {
        double v = 0.0;
        for (int c = 0; c < 6; ++c) {
            v += (double)fixture.data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + c] * ((double)q2[c] - (double)q[c]);
        }
        RCAL_ASSERT_NEAR(e[r], v, RCAL_TOL(1e-7, 2e-5), 0.0);
    }
}

/* The second half alone gives exactly what the combined call gives. */
static void test_jacobian_from_fk_matches_full_jacobian(void** state)
{
    (void)state;
    load(rcal_test_mixed8, 8, NULL, NULL);
    static rcal_data_t full;
    rcal_data_init(&full, &fixture.model);
    uint64_t rng = 14;
    for (int k = 0; k < 20; ++k) {
        rcal_real_t q[8];
        for (int i = 0; i < 8; ++i) {
            q[i] = (rcal_real_t)rcal_test_uniform(&rng, -PI, PI);
        }
        assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, q), RCAL_OK);
        assert_false(fixture.data.jacobian_valid);
        rcal_compute_jacobian_from_fk(&fixture.model, &fixture.data);
        assert_true(fixture.data.jacobian_valid);
        assert_int_equal(rcal_compute_jacobian(&fixture.model, &full, q), RCAL_OK);
        assert_memory_equal(fixture.data.world_J_tool, full.world_J_tool, sizeof(full.world_J_tool));
        assert_memory_equal(&fixture.data.world_T_tool, &full.world_T_tool, sizeof(full.world_T_tool));
    }
    check_guards();
}

/* Two chains at one q: each exactly what rcal_compute_fk gives it alone. */
static void test_fk_pair_equals_two_separate_fks(void** state)
{
    (void)state;
    load(rcal_test_stanford, 6, NULL, NULL);
    static rcal_model_t other;
    static rcal_data_t alone;
    rcal_test_mat4_t base;
    rcal_test_mat4_t tool;
    uint64_t rng = 15;
    random_base_tool(&rng, &base, &tool);
    rcal_test_model_from_dh(&other, rcal_test_stanford, 6, &base, &tool);
    rcal_data_init(&alone, &fixture.model);
    for (int k = 0; k < 20; ++k) {
        rcal_real_t q[6];
        for (int i = 0; i < 6; ++i) {
            q[i] = (rcal_real_t)rcal_test_uniform(&rng, -PI, PI);
        }
        struct {
            rcal_transform_t pose;
            uint32_t guard;
        } out;
        out.guard = RCAL_GUARD_WORD;
        assert_int_equal(rcal_compute_fk_pair(&fixture.model, &fixture.data, &other, q, &out.pose), RCAL_OK);
        assert_int_equal(out.guard, RCAL_GUARD_WORD);
        assert_int_equal(rcal_compute_fk(&other, &alone, q), RCAL_OK);
        assert_memory_equal(&out.pose, &alone.world_T_tool, sizeof(out.pose));
        assert_int_equal(rcal_compute_fk(&fixture.model, &alone, q), RCAL_OK);
        assert_memory_equal(&fixture.data, &alone, sizeof(alone));
    }
    const rcal_real_t bad[6] = {0, 0, (rcal_real_t)NAN, 0, 0, 0};
    static rcal_data_t before;
    before = fixture.data;
    rcal_transform_t pose;
    rcal_transform_identity(&pose);
    assert_int_equal(rcal_compute_fk_pair(&fixture.model, &fixture.data, &other, bad, &pose), RCAL_E_NONFINITE);
    assert_memory_equal(&before, &fixture.data, sizeof(before));
    check_guards();
}

/* Near the last q: within a few ulp of a fresh FK, for small and large steps, over a
 * sequence of steps (the error must not grow), and starting from an unset data. */
static void test_fk_near_matches_fresh_fk(void** state)
{
    (void)state;
    load(rcal_test_mixed8, 8, NULL, NULL);
    static rcal_data_t fresh;
    rcal_data_init(&fresh, &fixture.model);
    uint64_t rng = 16;
    rcal_real_t q[8];
    for (int i = 0; i < 8; ++i) {
        q[i] = (rcal_real_t)rcal_test_uniform(&rng, -PI, PI);
    }
    assert_int_equal(rcal_compute_fk_near(&fixture.model, &fixture.data, q), RCAL_OK); /* from unset */
    for (int k = 0; k < 200; ++k) {
        const double step = (k % 10 == 9) ? 1.0 : 0.0625; /* now and then beyond RCAL_FK_NEAR_STEP */
        for (int i = 0; i < 8; ++i) {
            q[i] = (rcal_real_t)(q[i] + rcal_test_uniform(&rng, -step, step));
        }
        assert_int_equal(rcal_compute_fk_near(&fixture.model, &fixture.data, q), RCAL_OK);
        assert_int_equal(rcal_compute_fk(&fixture.model, &fresh, q), RCAL_OK);
        for (int i = 0; i < 9; ++i) {
            RCAL_ASSERT_NEAR(fixture.data.world_T_tool.R[i], fresh.world_T_tool.R[i], RCAL_TOL(2e-15, 2e-6), 0.0);
        }
        for (int i = 0; i < 3; ++i) {
            RCAL_ASSERT_NEAR(fixture.data.world_T_tool.p[i], fresh.world_T_tool.p[i], RCAL_TOL(2e-15, 2e-6), RCAL_TOL(2e-15, 2e-6));
        }
        for (int i = 0; i < 8; ++i) {
            RCAL_ASSERT_NEAR(fixture.data.sin_q[i], sin((double)q[i]), RCAL_TOL(2e-15, 2e-6), 0.0);
            RCAL_ASSERT_NEAR(fixture.data.cos_q[i], cos((double)q[i]), RCAL_TOL(2e-15, 2e-6), 0.0);
        }
    }
    static rcal_data_t before;
    before = fixture.data;
    q[3] = (rcal_real_t)INFINITY;
    assert_int_equal(rcal_compute_fk_near(&fixture.model, &fixture.data, q), RCAL_E_NONFINITE);
    assert_memory_equal(&before, &fixture.data, sizeof(before));
    check_guards();
}

/* The tool pose alone: bit for bit what rcal_compute_fk_near gives over the same
 * sequence of q, the joint frames left as they were and marked stale; a full forward
 * kinematics makes them valid again. */
static void test_tool_near_equals_fk_near_without_frames(void** state)
{
    (void)state;
    load(rcal_test_stanford, 6, NULL, NULL); /* a prismatic joint */
    static rcal_data_t full;
    rcal_data_init(&full, &fixture.model);
    uint64_t rng = 17;
    rcal_real_t q[6];
    for (int i = 0; i < 6; ++i) {
        q[i] = (rcal_real_t)rcal_test_uniform(&rng, -PI, PI);
    }
    assert_int_equal(rcal_compute_tool_near(&fixture.model, &fixture.data, q), RCAL_OK); /* from unset */
    assert_int_equal(rcal_compute_fk_near(&fixture.model, &full, q), RCAL_OK);
    static rcal_transform_t frames[RCAL_MAX_JOINTS];
    for (int k = 0; k < 100; ++k) {
        const double step = (k % 10 == 9) ? 1.0 : 0.25;
        for (int i = 0; i < 6; ++i) {
            q[i] = (rcal_real_t)(q[i] + rcal_test_uniform(&rng, -step, step));
        }
        memcpy(frames, fixture.data.world_T_joint, sizeof(frames));
        assert_int_equal(rcal_compute_tool_near(&fixture.model, &fixture.data, q), RCAL_OK);
        assert_int_equal(rcal_compute_fk_near(&fixture.model, &full, q), RCAL_OK);
        assert_memory_equal(&fixture.data.world_T_tool, &full.world_T_tool, sizeof(full.world_T_tool));
        assert_memory_equal(fixture.data.sin_q, full.sin_q, sizeof(full.sin_q));
        assert_memory_equal(fixture.data.cos_q, full.cos_q, sizeof(full.cos_q));
        assert_memory_equal(fixture.data.q, full.q, sizeof(full.q));
        assert_memory_equal(fixture.data.world_T_joint, frames, sizeof(frames));
        assert_true(fixture.data.fk_valid);
        assert_false(fixture.data.frames_valid);
        assert_false(fixture.data.jacobian_valid);
        if (k % 10 == 0) { /* and back to full frames, from where the tool alone left off */
            assert_int_equal(rcal_compute_fk_near(&fixture.model, &fixture.data, q), RCAL_OK);
            assert_true(fixture.data.frames_valid);
            assert_memory_equal(fixture.data.world_T_joint, full.world_T_joint, sizeof(full.world_T_joint));
        }
    }
    static rcal_data_t before;
    before = fixture.data;
    q[2] = (rcal_real_t)NAN;
    assert_int_equal(rcal_compute_tool_near(&fixture.model, &fixture.data, q), RCAL_E_NONFINITE);
    assert_memory_equal(&before, &fixture.data, sizeof(before));
    check_guards();
}

static void test_jacobian_leaves_unused_columns_untouched(void** state)
{
    (void)state;
    load(rcal_test_planar2r, 2, NULL, NULL);
    for (int i = 0; i < 6 * RCAL_JACOBIAN_STRIDE; ++i) {
        fixture.data.world_J_tool[i] = RCAL_REAL_C(7.0);
    }
    const rcal_real_t q[2] = {RCAL_REAL_C(0.1), RCAL_REAL_C(0.2)};
    assert_int_equal(rcal_compute_jacobian(&fixture.model, &fixture.data, q), RCAL_OK);
    for (int r = 0; r < 6; ++r) {
        for (int c = 2; c < RCAL_JACOBIAN_STRIDE; ++c) {
            RCAL_ASSERT_NEAR(fixture.data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + c], 7.0, 0.0, 0.0);
        }
    }
    check_guards();
}

static void test_fk_nonfinite_joint_returns_error_and_leaves_data_unchanged(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    const rcal_real_t good[6] = {RCAL_REAL_C(0.1), 0, 0, 0, 0, 0};
    assert_int_equal(rcal_compute_jacobian(&fixture.model, &fixture.data, good), RCAL_OK);
    static rcal_data_t before;
    before = fixture.data;
    /* NaN, Inf, and finite values beyond the range of the real-time sincos (1e5 in
     * double, 4000 in float builds): no joint value, and no libm fallback. */
    const rcal_real_t beyond = (rcal_real_t)(RCAL_SINGLE_PRECISION ? 4000.5 : 1.0000001e5);
    const rcal_real_t bad_values[5] = {(rcal_real_t)NAN, (rcal_real_t)INFINITY, (rcal_real_t)-INFINITY, beyond, -beyond};
    for (int b = 0; b < 5; ++b) {
        for (int j = 0; j < 6; ++j) {
            rcal_real_t q[6] = {0};
            q[j] = bad_values[b];
            assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, q), RCAL_E_NONFINITE);
            assert_int_equal(rcal_compute_jacobian(&fixture.model, &fixture.data, q), RCAL_E_NONFINITE);
            assert_memory_equal(&before, &fixture.data, sizeof(before));
        }
    }
    check_guards();
}

static void test_model_validate_rejects_bad_chains(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    rcal_model_t m = fixture.model;
    m.joint_count = 0;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_ARG);
    m.joint_count = RCAL_MAX_JOINTS + 1;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_ARG);

    m = fixture.model;
    m.joint_type[3] = 2;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_ARG);

    m = fixture.model;
    m.link[2].p[1] = (rcal_real_t)NAN;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_NONFINITE);

    m = fixture.model;
    m.link[6].R[4] = (rcal_real_t)INFINITY;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_NONFINITE);

    /* A range failure early and a NaN later: NaN is reported. */
    m = fixture.model;
    m.link[0].R[0] = RCAL_REAL_C(1.1);
    m.link[5].p[0] = (rcal_real_t)NAN;
    assert_int_equal(rcal_model_validate(&m), RCAL_E_NONFINITE);

    m = fixture.model;
    m.link[1].R[0] = (rcal_real_t)(m.link[1].R[0] + RCAL_REAL_C(1e-3));
    assert_int_equal(rcal_model_validate(&m), RCAL_E_RANGE);

    /* A reflection has orthonormal columns but det = -1. */
    m = fixture.model;
    for (int r = 0; r < 3; ++r) {
        m.link[3].R[3 * r + 2] = -m.link[3].R[3 * r + 2];
    }
    assert_int_equal(rcal_model_validate(&m), RCAL_E_RANGE);

    /* Entries beyond joint_count are not looked at. */
    load(rcal_test_planar2r, 2, NULL, NULL);
    m = fixture.model;
    m.link[5].p[0] = (rcal_real_t)NAN;
    m.joint_type[4] = 9;
    assert_int_equal(rcal_model_validate(&m), RCAL_OK);
}

/* Builds R = exp([w]x) by Rodrigues in double, independently of the firmware. */
static void rodrigues(const double w[3], double R[9])
{
    const double th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    const double u[3] = {w[0] / th, w[1] / th, w[2] / th};
    const double c = cos(th);
    const double s = sin(th);
    const double K[9] = {0, -u[2], u[1], u[2], 0, -u[0], -u[1], u[0], 0};
    for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col) {
            R[3 * r + col] = (r == col ? c : 0.0) + s * K[3 * r + col] + (1 - c) * u[r] * u[col];
        }
    }
}

static void test_pose_diff_recovers_known_rotation_vector(void** state)
{
    (void)state;
    uint64_t rng = 21;
    /* Angles from tiny to just below a half turn, the hard cases included. */
    const double angles[] = {1e-9, 1e-5, 1e-3, 0.1, 1.0, 2.5, 3.0, 3.14, 3.1415};
    for (size_t a = 0; a < sizeof(angles) / sizeof(angles[0]); ++a) {
        for (int k = 0; k < 20; ++k) {
            const double u[3] = {rcal_test_uniform(&rng, -1, 1), rcal_test_uniform(&rng, -1, 1),
                           rcal_test_uniform(&rng, -1, 1)};
            const double nu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            const double w[3] = {angles[a] * u[0] / nu, angles[a] * u[1] / nu, angles[a] * u[2] / nu};
            double Rw[9];
            double Rc[9];
            const double wc[3] = {rcal_test_uniform(&rng, -2, 2), rcal_test_uniform(&rng, -2, 2),
                                  rcal_test_uniform(&rng, -2, 2)};
            rodrigues(w, Rw);
            rodrigues(wc, Rc);
            rcal_transform_t current;
            rcal_transform_t target;
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    current.R[3 * r + c] = (rcal_real_t)Rc[3 * r + c];
                    target.R[3 * r + c] = (rcal_real_t)(Rw[3 * r] * Rc[c] + Rw[3 * r + 1] * Rc[3 + c] +
                                                        Rw[3 * r + 2] * Rc[6 + c]);
                }
                current.p[r] = (rcal_real_t)rcal_test_uniform(&rng, -1, 1);
                target.p[r] = (rcal_real_t)(current.p[r] + 0.25 * (r + 1));
            }
            struct {
                rcal_real_t e[6];
                uint32_t guard;
            } out;
            out.guard = RCAL_GUARD_WORD;
            rcal_pose_diff(&target, &current, out.e);
            assert_int_equal(out.guard, RCAL_GUARD_WORD);
            const double tol = RCAL_TOL(1e-12, 2e-4);
            for (int r = 0; r < 3; ++r) {
                RCAL_ASSERT_NEAR(out.e[r], 0.25 * (r + 1), RCAL_TOL(1e-15, 1e-6), 0.0);
                RCAL_ASSERT_NEAR(out.e[3 + r], w[r], tol, 0.0);
            }
        }
    }
}

static void test_pose_diff_of_identical_poses_is_zero(void** state)
{
    (void)state;
    load(rcal_test_puma560, 6, NULL, NULL);
    const rcal_real_t q[6] = {RCAL_REAL_C(0.3), RCAL_REAL_C(-0.7), RCAL_REAL_C(0.4),
                              RCAL_REAL_C(1.1), RCAL_REAL_C(-0.5), RCAL_REAL_C(0.2)};
    assert_int_equal(rcal_compute_fk(&fixture.model, &fixture.data, q), RCAL_OK);
    rcal_real_t e[6];
    rcal_pose_diff(&fixture.data.world_T_tool, &fixture.data.world_T_tool, e);
    for (int r = 0; r < 6; ++r) {
        RCAL_ASSERT_NEAR(e[r], 0.0, RCAL_TOL(1e-15, 1e-6), 0.0);
    }
}

static void test_axis_diff_turns_current_axis_onto_target(void** state)
{
    (void)state;
    uint64_t rng = 31;
    for (int k = 0; k < 200; ++k) {
        const double wc[3] = {rcal_test_uniform(&rng, -2, 2), rcal_test_uniform(&rng, -2, 2),
                              rcal_test_uniform(&rng, -2, 2)};
        const double wt[3] = {rcal_test_uniform(&rng, -2, 2), rcal_test_uniform(&rng, -2, 2),
                              rcal_test_uniform(&rng, -2, 2)};
        double Rc[9];
        double Rt[9];
        rodrigues(wc, Rc);
        rodrigues(wt, Rt);
        rcal_transform_t current;
        rcal_transform_t target;
        for (int i = 0; i < 9; ++i) {
            current.R[i] = (rcal_real_t)Rc[i];
            target.R[i] = (rcal_real_t)Rt[i];
        }
        for (int r = 0; r < 3; ++r) {
            current.p[r] = RCAL_REAL_C(0.0);
            target.p[r] = RCAL_REAL_C(0.0);
        }
        rcal_real_t e[6];
        rcal_axis_diff(&target, &current, e);
        /* exp([w]x) z_current == z_target, and w is perpendicular to z_current. */
        const double w[3] = {e[3], e[4], e[5]};
        const double zc[3] = {Rc[2], Rc[5], Rc[8]};
        const double zt[3] = {Rt[2], Rt[5], Rt[8]};
        RCAL_ASSERT_NEAR(w[0] * zc[0] + w[1] * zc[1] + w[2] * zc[2], 0.0, RCAL_TOL(1e-12, 1e-5), 0.0);
        double Rw[9];
        rodrigues(w, Rw);
        for (int r = 0; r < 3; ++r) {
            const double moved = Rw[3 * r] * zc[0] + Rw[3 * r + 1] * zc[1] + Rw[3 * r + 2] * zc[2];
            RCAL_ASSERT_NEAR(moved, zt[r], RCAL_TOL(1e-12, 1e-5), 0.0);
        }
    }
}

static void test_axis_diff_opposite_axes_gives_half_turn(void** state)
{
    (void)state;
    rcal_transform_t current;
    rcal_transform_t target;
    rcal_transform_identity(&current);
    rcal_transform_identity(&target);
    target.R[4] = RCAL_REAL_C(-1.0); /* Rx(pi): z -> -z */
    target.R[8] = RCAL_REAL_C(-1.0);
    rcal_real_t e[6];
    rcal_axis_diff(&target, &current, e);
    RCAL_ASSERT_NEAR(e[3], PI, RCAL_TOL(1e-15, 1e-6), 0.0);
    RCAL_ASSERT_NEAR(e[4], 0.0, 0.0, 0.0);
    RCAL_ASSERT_NEAR(e[5], 0.0, 0.0, 0.0);
}

static void test_status_str_names_every_code(void** state)
{
    (void)state;
    assert_string_equal(rcal_status_str(RCAL_OK), "ok");
    assert_string_equal(rcal_status_str(RCAL_E_NONFINITE), "non-finite value");
    assert_string_equal(rcal_status_str((rcal_status_t)-1), "unknown");
    const rcal_status_t all[] = {
        RCAL_E_ARG,      RCAL_E_NONFINITE, RCAL_E_RANGE,   RCAL_E_SINGULAR,      RCAL_E_MSG_FORMAT, RCAL_E_MSG_VERSION,
        RCAL_E_MISMATCH, RCAL_E_BOUNDS,    RCAL_E_CLAMPED, RCAL_E_NOT_CONVERGED, RCAL_E_STALE,      RCAL_E_BUSY,
        RCAL_E_ORIENTATION_LIMITED, RCAL_E_JOINT_LIMIT,
    };
    for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); ++i) {
        assert_string_not_equal(rcal_status_str(all[i]), "unknown");
    }
    /* The list the enum and the names are generated from: every code has its own
     * name, and its value is the enum's (one code per reason). */
#define STATUS_ENTRY(name, value, text) {name, value, text},
    const struct {
        rcal_status_t status;
        int value;
        const char* text;
    } listed[] = {RCAL_STATUS_LIST(STATUS_ENTRY)};
#undef STATUS_ENTRY
    const size_t n = sizeof(listed) / sizeof(listed[0]);
    assert_true(n >= 16U);
    for (size_t i = 0; i < n; ++i) {
        assert_int_equal((int)listed[i].status, listed[i].value);
        assert_string_equal(rcal_status_str(listed[i].status), listed[i].text);
        for (size_t k = 0; k < i; ++k) {
            assert_int_not_equal((int)listed[i].status, (int)listed[k].status);
            assert_string_not_equal(listed[i].text, listed[k].text);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fk_planar_2r_matches_closed_form),
        cmocka_unit_test(test_fk_planar_3r_matches_closed_form),
        cmocka_unit_test(test_fk_puma560_zero_matches_hand_values),
        cmocka_unit_test(test_fk_puma560_q1_quarter_turn_rotates_about_base_z),
        cmocka_unit_test(test_fk_puma560_random_matches_dh_product),
        cmocka_unit_test(test_fk_stanford_random_matches_dh_product),
        cmocka_unit_test(test_fk_max_joints_random_matches_dh_product),
        cmocka_unit_test(test_jacobian_puma560_matches_central_differences),
        cmocka_unit_test(test_jacobian_stanford_matches_central_differences),
        cmocka_unit_test(test_jacobian_max_joints_matches_central_differences),
        cmocka_unit_test(test_jacobian_times_small_step_predicts_motion),
        cmocka_unit_test(test_jacobian_from_fk_matches_full_jacobian),
        cmocka_unit_test(test_fk_pair_equals_two_separate_fks),
        cmocka_unit_test(test_fk_near_matches_fresh_fk),
        cmocka_unit_test(test_tool_near_equals_fk_near_without_frames),
        cmocka_unit_test(test_jacobian_leaves_unused_columns_untouched),
        cmocka_unit_test(test_fk_nonfinite_joint_returns_error_and_leaves_data_unchanged),
        cmocka_unit_test(test_model_validate_rejects_bad_chains),
        cmocka_unit_test(test_pose_diff_recovers_known_rotation_vector),
        cmocka_unit_test(test_pose_diff_of_identical_poses_is_zero),
        cmocka_unit_test(test_axis_diff_turns_current_axis_onto_target),
        cmocka_unit_test(test_axis_diff_opposite_axes_gives_half_turn),
        cmocka_unit_test(test_status_str_names_every_code),
    };
    return cmocka_run_group_tests_name("kinematics", tests, NULL, NULL);
}
