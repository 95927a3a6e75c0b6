/* The error a joint correction leaves, measured on the TRUE robot by the plain 4x4
 * products of rcal_test_models (independent of the firmware's kinematics): for the
 * firmware correction tests and bench_continuity. Header-only (static inline). */
#ifndef RCAL_TEST_ERROR_H
#define RCAL_TEST_ERROR_H

#include <math.h>

#include "rcal_test_models.h"

/* rcal_test_rotation_angle: the angle between the rotations of two poses [rad],
 * accurate for small angles; rcal_test_axis_angle: between their z axes.
 * rcal_test_truth_error: where truth is at q_c against where nominal promised at q_d,
 * the position error [m] and the rotation error [rad] that G = g measures: 6 the whole
 * rotation, 5 the tool z axis, 3 on six or more joints the rotation with the true
 * tool's own rotation taken as nominal (position data does not identify it), 3 on
 * fewer joints 0. */

static inline double rcal_test_rotation_angle(const rcal_test_mat4_t* a, const rcal_test_mat4_t* b)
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

static inline double rcal_test_axis_angle(const rcal_test_mat4_t* a, const rcal_test_mat4_t* b)
{
    const double za[3] = {a->m[2], a->m[6], a->m[10]};
    const double zb[3] = {b->m[2], b->m[6], b->m[10]};
    const double x[3] = {za[1] * zb[2] - za[2] * zb[1], za[2] * zb[0] - za[0] * zb[2], za[0] * zb[1] - za[1] * zb[0]};
    return atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), za[0] * zb[0] + za[1] * zb[1] + za[2] * zb[2]);
}

static inline void rcal_test_truth_error(const rcal_test_chain_t* nominal, const rcal_test_chain_t* truth, const rcal_real_t* q_d,
                           const rcal_real_t* q_c, const uint32_t g, double* position, double* rotation)
{
    const uint32_t n = nominal->joint_count;
    double qd[RCAL_MAX_JOINTS];
    double qc[RCAL_MAX_JOINTS];
    for (uint32_t i = 0; i < n; ++i) {
        qd[i] = (double)q_d[i];
        qc[i] = (double)q_c[i];
    }
    rcal_test_mat4_t promised;
    rcal_test_mat4_t reached;
    rcal_test_chain_fk(nominal, qd, &promised);
    rcal_test_chain_fk(truth, qc, &reached);
    const double d[3] = {promised.m[3] - reached.m[3], promised.m[7] - reached.m[7], promised.m[11] - reached.m[11]};
    *position = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if ((g == 3U) && (n >= 6U)) {
        /* the true tool's own rotation swapped for the nominal one */
        const rcal_test_mat4_t* tn = &nominal->link[n];
        const rcal_test_mat4_t* tt = &truth->link[n];
        rcal_test_mat4_t swap;
        rcal_test_mat4_identity(&swap);
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) {
                double v = 0.0;
                for (int k = 0; k < 3; ++k) {
                    v += tt->m[4 * k + a] * tn->m[4 * k + b];
                }
                swap.m[4 * a + b] = v;
            }
        }
        rcal_test_mat4_t moved;
        rcal_test_mat4_mul(&reached, &swap, &moved);
        *rotation = rcal_test_rotation_angle(&promised, &moved);
        return;
    }
    *rotation = (g == 6U)   ? rcal_test_rotation_angle(&promised, &reached)
                : (g == 5U) ? rcal_test_axis_angle(&promised, &reached)
                            : 0.0;
}

#endif /* RCAL_TEST_ERROR_H */
