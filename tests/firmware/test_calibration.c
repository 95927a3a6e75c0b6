/* The calibration record: defaults, and validation against the controller's robot,
 * one test per reason a record is refused, each checking that nothing changed. */
#include <math.h>
#include <string.h>

#include "rcal/rcal.h"
#include "rcal_test.h"
#include "rcal_test_models.h"

#define PI 3.14159265358979323846

typedef struct {
    rcal_test_chain_t nominal;
    rcal_test_chain_t truth;
    rcal_model_t robot;
    rcal_calibration_t good;
    rcal_calibration_limits_t limits;
    uint32_t guard[4];
} fixture_t;

static fixture_t fixture;
static const uint64_t hash = UINT64_C(0x123456789abcdef0);

static int setup(void** state)
{
    (void)state;
    memset(&fixture, 0, sizeof(fixture));
    rcal_test_chain_from_dh(&fixture.nominal, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = 3;
    rcal_test_chain_perturb(&fixture.nominal, &rng, 5e-4, 5e-4, &fixture.truth);
    rcal_test_calibration(&fixture.good, &fixture.robot, &fixture.nominal, &fixture.truth, 6U, hash);
    rcal_calibration_limits_init(&fixture.limits);
    for (int i = 0; i < 4; ++i) {
        fixture.guard[i] = RCAL_GUARD_WORD;
    }
    return 0;
}

/* Validates cal and checks that validation changed nothing. */
static rcal_status_t validate(const rcal_calibration_t* cal)
{
    static rcal_calibration_t before;
    before = *cal;
    const rcal_status_t s = rcal_calibration_validate(cal, &fixture.robot, hash, &fixture.limits);
    assert_memory_equal(&before, cal, sizeof(before));
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(fixture.guard[i], RCAL_GUARD_WORD);
    }
    return s;
}

/* t = t * Rz(angle): turns a link about its own z axis. */
static void turn_z(rcal_transform_t* t, const double angle)
{
    const double c = cos(angle);
    const double s = sin(angle);
    for (int r = 0; r < 3; ++r) {
        const double x = (double)t->R[3 * r];
        const double y = (double)t->R[3 * r + 1];
        t->R[3 * r] = (rcal_real_t)(c * x + s * y);
        t->R[3 * r + 1] = (rcal_real_t)(-s * x + c * y);
    }
}

static void test_limits_init_gives_documented_defaults(void** state)
{
    (void)state;
    rcal_calibration_limits_t l;
    memset(&l, 0xA5, sizeof(l));
    rcal_calibration_limits_init(&l);
    RCAL_ASSERT_NEAR(l.max_link_translation_m, 0.025, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(l.max_link_rotation_rad, 3.0 * PI / 180.0, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(l.max_correction_revolute, 5.0 * PI / 180.0, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(l.max_correction_prismatic, 0.025, 0.0, 1e-7);
    assert_int_equal(rcal_calibration_limits_validate(&l), RCAL_OK);
}

static void test_limits_validate_rejects_unusable_limits(void** state)
{
    (void)state;
    rcal_calibration_limits_t l;
    rcal_calibration_limits_init(&l);
    rcal_real_t* const fields[4] = {&l.max_link_translation_m, &l.max_link_rotation_rad, &l.max_correction_revolute,
                                    &l.max_correction_prismatic};
    const rcal_real_t bad[3] = {RCAL_REAL_C(0.0), RCAL_REAL_C(-1.0), (rcal_real_t)NAN};
    for (int f = 0; f < 4; ++f) {
        for (int b = 0; b < 3; ++b) {
            rcal_calibration_limits_init(&l);
            *fields[f] = bad[b];
            assert_int_equal(rcal_calibration_limits_validate(&l), RCAL_E_ARG);
        }
    }
    rcal_calibration_limits_init(&l);
    l.max_link_rotation_rad = RCAL_REAL_C(3.2); /* beyond pi: every rotation would pass */
    assert_int_equal(rcal_calibration_limits_validate(&l), RCAL_E_ARG);
}

static void test_calibration_init_is_valid_identity(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    memset(&cal, 0xA5, sizeof(cal));
    rcal_calibration_init(&cal, &fixture.robot, hash);
    assert_memory_equal(&cal.nominal, &fixture.robot, sizeof(fixture.robot));
    assert_memory_equal(&cal.calibrated, &fixture.robot, sizeof(fixture.robot));
    assert_int_equal(cal.task_dim, 6);
    assert_true((cal.sequence >> 32) == 0U);
    assert_true((cal.sequence & 0xFFFFFFFFU) == 0U);
    assert_true(cal.sequence == 0U);
    assert_true((cal.model_hash >> 32) == (hash >> 32));
    assert_true((cal.model_hash & 0xFFFFFFFFU) == (hash & 0xFFFFFFFFU));
    for (int i = 0; i < 6; ++i) {
        RCAL_ASSERT_NEAR(cal.max_correction[i], 5.0 * PI / 180.0, 0.0, 1e-7);
    }
    for (int i = 0; i < 6; ++i) {
        assert_true(cal.joint_min[i] == -RCAL_JOINT_LIMIT_NONE);
        assert_true(cal.joint_max[i] == RCAL_JOINT_LIMIT_NONE);
    }
    for (int i = 6; i < RCAL_MAX_JOINTS; ++i) {
        RCAL_ASSERT_NEAR(cal.max_correction[i], 0.0, 0.0, 0.0);
        RCAL_ASSERT_NEAR(cal.joint_min[i], 0.0, 0.0, 0.0);
        RCAL_ASSERT_NEAR(cal.joint_max[i], 0.0, 0.0, 0.0);
    }
    assert_int_equal(validate(&cal), RCAL_OK);
}

static void test_calibration_init_bounds_follow_joint_types(void** state)
{
    (void)state;
    rcal_model_t stanford;
    rcal_test_model_from_dh(&stanford, rcal_test_stanford, 6, NULL, NULL);
    static rcal_calibration_t cal;
    rcal_calibration_init(&cal, &stanford, hash);
    RCAL_ASSERT_NEAR(cal.max_correction[1], 5.0 * PI / 180.0, 0.0, 1e-7);
    RCAL_ASSERT_NEAR(cal.max_correction[2], 0.025, 0.0, 1e-7); /* the prismatic joint */
}

static void test_validate_accepts_small_true_errors(void** state)
{
    (void)state;
    assert_int_equal(validate(&fixture.good), RCAL_OK);
}

static void test_validate_rejects_other_robot(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    cal = fixture.good;
    cal.model_hash ^= UINT64_C(1) << 32;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.model_hash ^= UINT64_C(0x80000000);
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.calibrated.joint_count = 5;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.nominal.joint_count = 7;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.nominal.joint_count = 0;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.calibrated.joint_type[2] = RCAL_JOINT_PRISMATIC;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.nominal.joint_type[5] = RCAL_JOINT_PRISMATIC;
    cal.calibrated.joint_type[5] = RCAL_JOINT_PRISMATIC;
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    /* The same joints but another nominal geometry (a longer upper arm). */
    cal = fixture.good;
    cal.nominal.link[2].p[0] = (rcal_real_t)(cal.nominal.link[2].p[0] + 1e-4);
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
}

static void test_validate_rejects_nonfinite_numbers(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    cal = fixture.good;
    cal.calibrated.link[3].p[1] = (rcal_real_t)NAN;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    cal = fixture.good;
    cal.nominal.link[6].R[8] = (rcal_real_t)INFINITY;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    cal = fixture.good;
    cal.max_correction[4] = (rcal_real_t)NAN;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    /* Beyond joint_count nothing is looked at. */
    cal = fixture.good;
    cal.joint_min[2] = (rcal_real_t)-INFINITY;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    cal = fixture.good;
    cal.joint_max[5] = (rcal_real_t)NAN;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    cal = fixture.good;
    cal.max_correction[6] = (rcal_real_t)NAN;
    cal.joint_min[6] = (rcal_real_t)NAN;
    cal.calibrated.link[7].p[0] = (rcal_real_t)NAN;
    assert_int_equal(validate(&cal), RCAL_OK);
}

static void test_validate_rejects_non_orthonormal_rotations(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    cal = fixture.good;
    cal.calibrated.link[1].R[4] = (rcal_real_t)(cal.calibrated.link[1].R[4] + 1e-3);
    assert_int_equal(validate(&cal), RCAL_E_RANGE);
    cal = fixture.good;
    for (int r = 0; r < 3; ++r) { /* a reflection: orthonormal, det = -1 */
        cal.calibrated.link[4].R[3 * r] = -cal.calibrated.link[4].R[3 * r];
    }
    assert_int_equal(validate(&cal), RCAL_E_RANGE);
}

static void test_validate_rejects_bad_task_dim_and_bounds(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    const uint32_t dims[4] = {0U, 4U, 7U, 12U};
    for (int k = 0; k < 4; ++k) {
        cal = fixture.good;
        cal.task_dim = dims[k];
        assert_int_equal(validate(&cal), RCAL_E_ARG);
    }
    for (uint32_t g = 3U; g <= 6U; ++g) {
        cal = fixture.good;
        cal.task_dim = g;
        assert_int_equal(validate(&cal), (g == 4U) ? RCAL_E_ARG : RCAL_OK);
    }
    cal = fixture.good;
    cal.max_correction[0] = RCAL_REAL_C(0.0);
    assert_int_equal(validate(&cal), RCAL_E_ARG);
    cal = fixture.good;
    cal.max_correction[5] = RCAL_REAL_C(-0.01);
    assert_int_equal(validate(&cal), RCAL_E_ARG);
    /* Joint limits that leave no room: equal, or the wrong way round. */
    cal = fixture.good;
    cal.joint_min[1] = cal.joint_max[1];
    assert_int_equal(validate(&cal), RCAL_E_ARG);
    cal = fixture.good;
    cal.joint_min[3] = RCAL_REAL_C(1.0);
    cal.joint_max[3] = RCAL_REAL_C(-1.0);
    assert_int_equal(validate(&cal), RCAL_E_ARG);
    /* Asking for more correction than the controller allows (6 deg > 5 deg). */
    cal = fixture.good;
    cal.max_correction[2] = (rcal_real_t)(6.0 * PI / 180.0);
    assert_int_equal(validate(&cal), RCAL_E_BOUNDS);
}

/* A calibration that moves a joint axis by 10 cm is not a calibration. */
static void test_validate_rejects_joint_axis_moved_by_10_cm(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    for (uint32_t link = 0U; link <= 6U; ++link) {
        cal = fixture.good;
        cal.calibrated.link[link].p[link % 3U] = (rcal_real_t)(cal.calibrated.link[link].p[link % 3U] + 0.1);
        assert_int_equal(validate(&cal), RCAL_E_BOUNDS);
    }
}

/* nominal^-1 * calibrated per link: |p| against 25 mm, its angle against 3 deg. */
static void test_validate_link_bounds_are_25_mm_and_3_deg(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    const double dir[3] = {0.6, -0.48, 0.64}; /* unit */
    for (int k = 0; k < 2; ++k) {
        const double length = (k == 0) ? 0.0245 : 0.0255;
        cal = fixture.good;
        cal.calibrated = cal.nominal;
        for (int r = 0; r < 3; ++r) {
            cal.calibrated.link[3].p[r] = (rcal_real_t)(cal.nominal.link[3].p[r] + length * dir[r]);
        }
        assert_int_equal(validate(&cal), (k == 0) ? RCAL_OK : RCAL_E_BOUNDS);
    }
    for (int k = 0; k < 2; ++k) {
        cal = fixture.good;
        cal.calibrated = cal.nominal;
        turn_z(&cal.calibrated.link[2], ((k == 0) ? 2.9 : 3.1) * PI / 180.0);
        assert_int_equal(validate(&cal), (k == 0) ? RCAL_OK : RCAL_E_BOUNDS);
    }
    /* Tighter limits of the integrator's own reject what the defaults accept. */
    cal = fixture.good;
    cal.calibrated = cal.nominal;
    turn_z(&cal.calibrated.link[2], 1.0 * PI / 180.0);
    assert_int_equal(validate(&cal), RCAL_OK);
    fixture.limits.max_link_rotation_rad = (rcal_real_t)(0.5 * PI / 180.0);
    assert_int_equal(validate(&cal), RCAL_E_BOUNDS);
    rcal_calibration_limits_init(&fixture.limits);
}

/* The documented order: the robot first, then NaN, then form, then size. */
static void test_validate_reports_first_failure_in_documented_order(void** state)
{
    (void)state;
    static rcal_calibration_t cal;
    cal = fixture.good;
    cal.calibrated.link[2].p[0] = (rcal_real_t)NAN;
    cal.model_hash &= UINT64_C(0xFFFFFFFF);
    assert_int_equal(validate(&cal), RCAL_E_MISMATCH);
    cal = fixture.good;
    cal.calibrated.link[5].p[0] = (rcal_real_t)NAN;
    cal.calibrated.link[1].R[0] = RCAL_REAL_C(2.0);
    cal.task_dim = 4U;
    assert_int_equal(validate(&cal), RCAL_E_NONFINITE);
    cal = fixture.good;
    cal.calibrated.link[1].R[0] = RCAL_REAL_C(2.0);
    cal.task_dim = 4U;
    assert_int_equal(validate(&cal), RCAL_E_RANGE);
    cal = fixture.good;
    cal.task_dim = 4U;
    cal.calibrated.link[1].p[0] = (rcal_real_t)(cal.calibrated.link[1].p[0] + 0.1);
    assert_int_equal(validate(&cal), RCAL_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_limits_init_gives_documented_defaults),
        cmocka_unit_test(test_limits_validate_rejects_unusable_limits),
        cmocka_unit_test_setup(test_calibration_init_is_valid_identity, setup),
        cmocka_unit_test_setup(test_calibration_init_bounds_follow_joint_types, setup),
        cmocka_unit_test_setup(test_validate_accepts_small_true_errors, setup),
        cmocka_unit_test_setup(test_validate_rejects_other_robot, setup),
        cmocka_unit_test_setup(test_validate_rejects_nonfinite_numbers, setup),
        cmocka_unit_test_setup(test_validate_rejects_non_orthonormal_rotations, setup),
        cmocka_unit_test_setup(test_validate_rejects_bad_task_dim_and_bounds, setup),
        cmocka_unit_test_setup(test_validate_rejects_joint_axis_moved_by_10_cm, setup),
        cmocka_unit_test_setup(test_validate_link_bounds_are_25_mm_and_3_deg, setup),
        cmocka_unit_test_setup(test_validate_reports_first_failure_in_documented_order, setup),
    };
    return cmocka_run_group_tests_name("calibration", tests, NULL, NULL);
}
