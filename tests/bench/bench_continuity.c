/* Benchmark of the correction's continuity and accuracy (issue 12's targets), in the
 * build's real type: slow sweeps through the singularities of a PUMA 560 and a UR5
 * (one joint moves 0.01 deg per row, 2001 rows, stateless corrections), and random
 * targets within 0.8 x the joint limits. The calibration is the true robot (link
 * errors of 2-7 mm / up to 0.5 deg at the tool), so the errors printed are the true
 * robot's, from the tests' own double 4 x 4 products (tests/support).
 *   bench_continuity   prints one line per sweep and per arm */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rcal/rcal_correction.h"
#include "rcal_test_error.h"
#include "rcal_test_models.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define ROWS 2001

static const rcal_test_dh_t ur5_rows[6] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.089159, 0.0, PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.0, -0.425, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, -0.39225, 0.0},    {RCAL_JOINT_REVOLUTE, 0.0, 0.10915, 0.0, PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.09465, 0.0, -PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.0823, 0.0, 0.0},
};

typedef struct {
    const char* name;
    const rcal_test_dh_t* rows;
    double limit[6]; /* symmetric joint limits [deg] */
} arm_t;

static const arm_t puma = {"PUMA 560", rcal_test_puma560, {160, 225, 250, 270, 100, 266}};
static const arm_t ur5 = {"UR5", ur5_rows, {360, 360, 180, 360, 360, 360}};
static const arm_t stanford = {"Stanford arm", rcal_test_stanford, {170, 170, 0, 170, 170, 170}};

static rcal_test_chain_t nominal;
static rcal_test_chain_t truth;
static rcal_model_t robot;
static rcal_calibration_t cal;
static rcal_correction_config_t config;
static rcal_correction_data_t data;

static void load(const arm_t* arm, const uint64_t seed)
{
    rcal_test_mat4_t tool;
    rcal_test_mat4_trans(0.0, 0.0, 0.05, &tool);
    rcal_test_chain_from_dh(&nominal, arm->rows, 6, NULL, &tool);
    uint64_t rng = seed;
    rcal_test_chain_perturb(&nominal, &rng, 2e-3, 2e-3, &truth);
    const uint64_t hash = 0U;
    rcal_test_calibration(&cal, &robot, &nominal, &truth, 6U, hash);
    for (int i = 0; i < 6; ++i) {
        if (arm->limit[i] > 0.0) {
            cal.joint_min[i] = (rcal_real_t)(-arm->limit[i] * DEG);
            cal.joint_max[i] = (rcal_real_t)(arm->limit[i] * DEG);
        } else { /* prismatic */
            cal.joint_min[i] = RCAL_REAL_C(-0.5);
            cal.joint_max[i] = RCAL_REAL_C(0.5);
        }
    }
    rcal_correction_config_init(&config);
    rcal_correction_data_init(&data, &robot);
}

/* The true robot's error at q_c against the nominal promise at q_d [m, rad] (G = 6;
 * tests/support). */
static void truth_error(const rcal_real_t* q_d, const rcal_real_t* q_c, double* position, double* rotation)
{
    rcal_test_truth_error(&nominal, &truth, q_d, q_c, 6U, position, rotation);
}

typedef struct {
    int status[8]; /* ok, orientation limited, singular, clamped, not converged, other */
} tally_t;

static void count(tally_t* t, const rcal_status_t s)
{
    const int i = (s == RCAL_OK) ? 0
                  : (s == RCAL_E_ORIENTATION_LIMITED) ? 1
                  : (s == RCAL_E_SINGULAR)            ? 2
                  : (s == RCAL_E_CLAMPED)             ? 3
                  : (s == RCAL_E_NOT_CONVERGED)       ? 4
                                                      : 5;
    t->status[i]++;
}

/* One sweep: joint j from center - 10 deg to center + 10 deg, 0.01 deg per row. */
static void sweep(const char* what, const double* q0, const int j, const double center)
{
    rcal_real_t prev[6];
    rcal_real_t q_d[6];
    rcal_real_t q_c[6];
    double worst = 0.0;
    double worst_at = 0.0;
    int over = 0;
    double pos_max = 0.0;
    double pos_sum = 0.0;
    double rot_max = 0.0;
    double before_sum = 0.0;
    tally_t t;
    memset(&t, 0, sizeof(t));
    for (int k = 0; k < ROWS; ++k) {
        for (int i = 0; i < 6; ++i) {
            q_d[i] = (rcal_real_t)q0[i];
        }
        q_d[j] = (rcal_real_t)(center + (-10.0 + 0.01 * k) * DEG);
        const rcal_status_t s = rcal_correct_joints(&cal, &config, &data, q_d, q_c);
        count(&t, s);
        double p = 0.0;
        double r = 0.0;
        truth_error(q_d, q_c, &p, &r);
        pos_max = fmax(pos_max, p);
        pos_sum += p;
        rot_max = fmax(rot_max, r);
        truth_error(q_d, q_d, &p, &r);
        before_sum += p;
        if (k > 0) {
            double change = 0.0;
            for (int i = 0; i < 6; ++i) {
                const double d = ((double)q_c[i] - (double)q_d[i]) - ((double)prev[i] - ((double)q_d[i] - (i == j ? 0.01 * DEG : 0.0)));
                change = fmax(change, fabs(d));
            }
            if (change > worst) {
                worst = change;
                worst_at = (-10.0 + 0.01 * k);
            }
            over += (change > 0.05 * DEG) ? 1 : 0;
        }
        memcpy(prev, q_c, sizeof(prev));
    }
    printf("continuity %s: %s (q%d %+.1f..%+.1f deg, %d rows): largest per-row change of dq %.4f deg (at %+.2f deg "
           "from it; target <= 0.05), %d rows over; true tool point %.3f mm mean, %.3f mm max (uncorrected %.3f mm "
           "mean), rotation up to %.3f deg; %d ok, %d orientation limited, %d singular, %d clamped, %d not converged\n",
           RCAL_SINGLE_PRECISION ? "float" : "double", what, j + 1, center / DEG - 10.0, center / DEG + 10.0, ROWS,
           worst / DEG, worst_at, over, 1e3 * pos_sum / ROWS, 1e3 * pos_max, 1e3 * before_sum / ROWS, rot_max / DEG,
           t.status[0], t.status[1], t.status[2], t.status[3], t.status[4]);
}

/* The exact position-only correction, solved independently of the firmware: Newton's
 * method on the TRUE chain's tool point alone (the tests' own double 4 x 4 products,
 * a central-difference Jacobian), minimum-norm steps dq = J^T (J J^T)^-1 e from q_d,
 * so it ends at the solution nearest q_d it can reach. Returns 1 when it reaches the
 * target within 1e-9 m and every joint stays within its bound max_correction[i] of
 * q_d and within the joint limits: the targets at which a position-first correction
 * can put the tool point on target at all. */
static int position_correction_fits(const rcal_real_t* q_d)
{
    rcal_test_mat4_t promised;
    rcal_test_mat4_t reached;
    double qd[6];
    double q[6];
    for (int i = 0; i < 6; ++i) {
        qd[i] = (double)q_d[i];
        q[i] = qd[i];
    }
    rcal_test_chain_fk(&nominal, qd, &promised);
    const double target[3] = {promised.m[3], promised.m[7], promised.m[11]};
    for (int it = 0; it < 60; ++it) {
        rcal_test_chain_fk(&truth, q, &reached);
        const double e[3] = {target[0] - reached.m[3], target[1] - reached.m[7], target[2] - reached.m[11]};
        if (sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) <= 1e-9) {
            for (int i = 0; i < 6; ++i) {
                const double d = q[i] - qd[i];
                if ((fabs(d) > (double)cal.max_correction[i]) || (q[i] < (double)cal.joint_min[i]) ||
                    (q[i] > (double)cal.joint_max[i])) {
                    return 0;
                }
            }
            return 1;
        }
        double J[3][6];
        for (int j = 0; j < 6; ++j) {
            const double h = 1e-6;
            double qp[6];
            double qm[6];
            memcpy(qp, q, sizeof(qp));
            memcpy(qm, q, sizeof(qm));
            qp[j] += h;
            qm[j] -= h;
            rcal_test_mat4_t fp;
            rcal_test_mat4_t fm;
            rcal_test_chain_fk(&truth, qp, &fp);
            rcal_test_chain_fk(&truth, qm, &fm);
            J[0][j] = (fp.m[3] - fm.m[3]) / (2.0 * h);
            J[1][j] = (fp.m[7] - fm.m[7]) / (2.0 * h);
            J[2][j] = (fp.m[11] - fm.m[11]) / (2.0 * h);
        }
        double A[3][3];
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) {
                A[a][b] = 0.0;
                for (int j = 0; j < 6; ++j) {
                    A[a][b] += J[a][j] * J[b][j];
                }
            }
        }
        /* y = A^-1 e by the adjugate */
        const double c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1];
        const double c01 = A[1][2] * A[2][0] - A[1][0] * A[2][2];
        const double c02 = A[1][0] * A[2][1] - A[1][1] * A[2][0];
        const double det = A[0][0] * c00 + A[0][1] * c01 + A[0][2] * c02;
        if (!(fabs(det) > 1e-30)) {
            return 0; /* singular: no minimum-norm step */
        }
        const double inv[3][3] = {
            {c00 / det, (A[0][2] * A[2][1] - A[0][1] * A[2][2]) / det, (A[0][1] * A[1][2] - A[0][2] * A[1][1]) / det},
            {c01 / det, (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det, (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / det},
            {c02 / det, (A[0][1] * A[2][0] - A[0][0] * A[2][1]) / det, (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det},
        };
        double y[3];
        for (int a = 0; a < 3; ++a) {
            y[a] = inv[a][0] * e[0] + inv[a][1] * e[1] + inv[a][2] * e[2];
        }
        for (int j = 0; j < 6; ++j) {
            q[j] += J[0][j] * y[0] + J[1][j] * y[1] + J[2][j] * y[2];
        }
    }
    return 0;
}

/* Random targets within 0.8 x the limits: how many put the true tool point within
 * 0.01 mm of target (2.5 x a 4 um noise floor), of all, and of those whose exact
 * position-only correction fits within the bound (position_correction_fits: the
 * issue's target, >= 95%). */
static void random_targets(const arm_t* arm, const uint64_t seed)
{
    load(arm, seed);
    uint64_t rng = seed * 31U + 7U;
    tally_t t;
    memset(&t, 0, sizeof(t));
    int on_target = 0;
    int fits = 0;
    int fits_on_target = 0;
    double fits_pos_sum = 0.0;
    double fits_pos_max = 0.0;
    double pos_sum = 0.0;
    double before_sum = 0.0;
    const int targets = 1000;
    for (int k = 0; k < targets; ++k) {
        rcal_real_t q_d[6];
        rcal_real_t q_c[6];
        for (int i = 0; i < 6; ++i) {
            q_d[i] = (rcal_real_t)(0.8 * rcal_test_uniform(&rng, (double)cal.joint_min[i], (double)cal.joint_max[i]));
        }
        const rcal_status_t s = rcal_correct_joints(&cal, &config, &data, q_d, q_c);
        count(&t, s);
        double p = 0.0;
        double r = 0.0;
        truth_error(q_d, q_c, &p, &r);
        pos_sum += p;
        on_target += (p <= 1e-5) ? 1 : 0;
        if (position_correction_fits(q_d)) {
            fits++;
            fits_on_target += (p <= 1e-5) ? 1 : 0;
            fits_pos_sum += p;
            fits_pos_max = fmax(fits_pos_max, p);
        }
        truth_error(q_d, q_d, &p, &r);
        before_sum += p;
    }
    printf("accuracy %s: %s, %d random targets within 0.8 x limits: true tool point within 0.01 mm at %d (%.1f%%), "
           "mean %.4f mm (uncorrected %.3f mm); %d ok, %d orientation limited, %d singular, %d clamped, %d not "
           "converged; the never-worse safeguard fell back to q_d at %u\n",
           RCAL_SINGLE_PRECISION ? "float" : "double", arm->name, targets, on_target, 100.0 * on_target / targets,
           1e3 * pos_sum / targets, 1e3 * before_sum / targets, t.status[0], t.status[1], t.status[2], t.status[3],
           t.status[4], (unsigned)data.counters.fallbacks);
    printf("accuracy %s: %s, the %d targets whose exact position-only correction fits within the bound: true tool "
           "point within 0.01 mm (2.5 x a 4 um noise floor) at %d (%.1f%%; target >= 95%%), mean %.4f mm, max %.3f "
           "mm\n",
           RCAL_SINGLE_PRECISION ? "float" : "double", arm->name, fits, fits_on_target,
           fits > 0 ? 100.0 * fits_on_target / fits : 0.0, fits > 0 ? 1e3 * fits_pos_sum / fits : 0.0,
           1e3 * fits_pos_max);
}

int main(void)
{
    load(&puma, 12);
    const double puma_q[6] = {20 * DEG, -40 * DEG, 30 * DEG, 35 * DEG, 0.0, -25 * DEG};
    sweep("PUMA 560 wrist", puma_q, 4, 0.0);
    sweep("PUMA 560 elbow", puma_q, 2, -atan2(0.4318, 0.0203));
    load(&ur5, 13);
    const double ur5_q[6] = {20 * DEG, -60 * DEG, 70 * DEG, -40 * DEG, 50 * DEG, 30 * DEG};
    sweep("UR5 wrist", ur5_q, 4, 0.0);
    sweep("UR5 elbow", ur5_q, 2, 0.0);
    /* Shoulder: the wrist centre on the plane of axes 1 and 2, found by the joint-2 angle
     * where joint 1's column of the position Jacobian... found numerically below. */
    {
        rcal_data_t kin;
        rcal_data_init(&kin, &robot);
        double best = 1e9;
        double at = 0.0;
        for (int k = -1800; k <= 1800; ++k) {
            rcal_real_t q[6];
            for (int i = 0; i < 6; ++i) {
                q[i] = (rcal_real_t)ur5_q[i];
            }
            q[1] = (rcal_real_t)(0.1 * k * DEG);
            (void)rcal_compute_fk(&cal.nominal, &kin, q);
            /* wrist centre: joint 5's frame origin; distance to axis 1 (world z) */
            const rcal_real_t* p = kin.world_T_joint[4].p;
            const double d = sqrt((double)p[0] * (double)p[0] + (double)p[1] * (double)p[1]);
            if (d < best) {
                best = d;
                at = 0.1 * k * DEG;
            }
        }
        (void)best;
        sweep("UR5 shoulder", ur5_q, 1, at);
    }
    random_targets(&puma, 21);
    random_targets(&ur5, 22);
    random_targets(&stanford, 23);
    return 0;
}
