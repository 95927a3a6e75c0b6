#include "rcal_test_models.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846

const rcal_test_dh_t rcal_test_planar2r[2] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.7, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.4, 0.0},
};

const rcal_test_dh_t rcal_test_planar3r[3] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.5, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.3, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.2, 0.0},
};

/* P. Corke, "A robotics toolbox for MATLAB", standard DH model of the PUMA 560. */
const rcal_test_dh_t rcal_test_puma560[6] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},     {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.4318, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.15005, 0.0203, -PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.4318, 0.0, PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, -PI / 2},    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, 0.0},
};

const rcal_test_dh_t rcal_test_stanford[6] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.412, 0.0, -PI / 2},  {RCAL_JOINT_REVOLUTE, 0.0, 0.154, 0.0, PI / 2},
    {RCAL_JOINT_PRISMATIC, -PI / 2, 0.3, 0.0, 0.0},   {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, -PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},     {RCAL_JOINT_REVOLUTE, 0.0, 0.263, 0.0, 0.0},
};

const rcal_test_dh_t rcal_test_mixed8[8] = {
    {RCAL_JOINT_REVOLUTE, 0.1, 0.3, 0.05, PI / 2},  {RCAL_JOINT_PRISMATIC, 0.0, 0.2, 0.0, -PI / 2},
    {RCAL_JOINT_REVOLUTE, -0.2, 0.0, 0.35, 0.0},    {RCAL_JOINT_REVOLUTE, 0.3, 0.05, 0.25, PI / 2},
    {RCAL_JOINT_PRISMATIC, 0.0, 0.1, 0.02, PI / 3}, {RCAL_JOINT_REVOLUTE, 0.0, 0.15, 0.0, -PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.4, 0.0, 0.1, PI / 2},   {RCAL_JOINT_REVOLUTE, 0.0, 0.08, 0.0, 0.0},
};

/* tests/data/robots/seed5.yaml in SI (its tool, z = 161 mm, is passed separately). */
const rcal_test_dh_t rcal_test_seed5[5] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.252, 0.0, PI / 2},    {RCAL_JOINT_REVOLUTE, PI / 2, 0.0, 0.32, 0.0},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},      {RCAL_JOINT_REVOLUTE, 0.0, 0.33, 0.0, -PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},
};

/* Standard DH of a KUKA LBR iiwa 14 R820 (flange, no tool). */
const rcal_test_dh_t rcal_test_iiwa7[7] = {
    {RCAL_JOINT_REVOLUTE, 0.0, 0.36, 0.0, -PI / 2}, {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.42, 0.0, PI / 2},  {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, -PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.4, 0.0, -PI / 2},  {RCAL_JOINT_REVOLUTE, 0.0, 0.0, 0.0, PI / 2},
    {RCAL_JOINT_REVOLUTE, 0.0, 0.126, 0.0, 0.0},
};

void rcal_test_mat4_identity(rcal_test_mat4_t* const out)
{
    memset(out, 0, sizeof(*out));
    out->m[0] = out->m[5] = out->m[10] = out->m[15] = 1.0;
}

void rcal_test_mat4_mul(const rcal_test_mat4_t* const a, const rcal_test_mat4_t* const b,
                        rcal_test_mat4_t* const out)
{
    rcal_test_mat4_t r;
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k) {
                s += a->m[4 * i + k] * b->m[4 * k + j];
            }
            r.m[4 * i + j] = s;
        }
    }
    *out = r;
}

void rcal_test_mat4_rot(const char axis, const double angle, rcal_test_mat4_t* const out)
{
    const double c = cos(angle);
    const double s = sin(angle);
    rcal_test_mat4_identity(out);
    int i = 1;
    int j = 2;
    if (axis == 'y') {
        i = 2;
        j = 0;
    } else if (axis == 'z') {
        i = 0;
        j = 1;
    }
    out->m[4 * i + i] = c;
    out->m[4 * i + j] = -s;
    out->m[4 * j + i] = s;
    out->m[4 * j + j] = c;
}

void rcal_test_mat4_trans(const double x, const double y, const double z, rcal_test_mat4_t* const out)
{
    rcal_test_mat4_identity(out);
    out->m[3] = x;
    out->m[7] = y;
    out->m[11] = z;
}

static void dh_row(const rcal_test_dh_t* const row, const double q, rcal_test_mat4_t* const out)
{
    const double theta = row->theta + ((row->type == RCAL_JOINT_REVOLUTE) ? q : 0.0);
    const double d = row->d + ((row->type == RCAL_JOINT_PRISMATIC) ? q : 0.0);
    rcal_test_mat4_t rz;
    rcal_test_mat4_t tz;
    rcal_test_mat4_t tx;
    rcal_test_mat4_t rx;
    rcal_test_mat4_rot('z', theta, &rz);
    rcal_test_mat4_trans(0.0, 0.0, d, &tz);
    rcal_test_mat4_trans(row->a, 0.0, 0.0, &tx);
    rcal_test_mat4_rot('x', row->alpha, &rx);
    rcal_test_mat4_mul(&rz, &tz, out);
    rcal_test_mat4_mul(out, &tx, out);
    rcal_test_mat4_mul(out, &rx, out);
}

void rcal_test_dh_fk(const rcal_test_dh_t* const rows, const uint32_t n, const double* const q,
                     const rcal_test_mat4_t* const base, const rcal_test_mat4_t* const tool,
                     rcal_test_mat4_t* const out)
{
    rcal_test_mat4_identity(out);
    if (base != NULL) {
        *out = *base;
    }
    for (uint32_t i = 0; i < n; ++i) {
        rcal_test_mat4_t a;
        dh_row(&rows[i], q[i], &a);
        rcal_test_mat4_mul(out, &a, out);
    }
    if (tool != NULL) {
        rcal_test_mat4_mul(out, tool, out);
    }
}

void rcal_test_transform_from_mat4(const rcal_test_mat4_t* const m, rcal_transform_t* const out)
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out->R[3 * r + c] = (rcal_real_t)m->m[4 * r + c];
        }
        out->p[r] = (rcal_real_t)m->m[4 * r + 3];
    }
}

/* Joint i's motion sits at the front of its row: A_i(q) = M(q) * [Rz(theta) Tz(d) Tx(a) Rx(alpha)],
 * since Rz/Tz along the same axis commute. So link[i] = row i's constant part, link[0] = base. */
void rcal_test_chain_from_dh(rcal_test_chain_t* const chain, const rcal_test_dh_t* const rows, const uint32_t n,
                             const rcal_test_mat4_t* const base, const rcal_test_mat4_t* const tool)
{
    memset(chain, 0, sizeof(*chain));
    chain->joint_count = n;
    rcal_test_mat4_identity(&chain->link[0]);
    if (base != NULL) {
        chain->link[0] = *base;
    }
    for (uint32_t i = 0; i < n; ++i) {
        chain->joint_type[i] = rows[i].type;
        dh_row(&rows[i], 0.0, &chain->link[i + 1]);
        if ((i + 1 == n) && (tool != NULL)) {
            rcal_test_mat4_mul(&chain->link[i + 1], tool, &chain->link[i + 1]);
        }
    }
}

void rcal_test_model_from_chain(rcal_model_t* const model, const rcal_test_chain_t* const chain)
{
    memset(model, 0, sizeof(*model));
    model->joint_count = chain->joint_count;
    for (uint32_t i = 0; i < chain->joint_count; ++i) {
        model->joint_type[i] = chain->joint_type[i];
    }
    for (uint32_t i = 0; i <= chain->joint_count; ++i) {
        rcal_test_transform_from_mat4(&chain->link[i], &model->link[i]);
    }
}

void rcal_test_model_from_dh(rcal_model_t* const model, const rcal_test_dh_t* const rows, const uint32_t n,
                             const rcal_test_mat4_t* const base, const rcal_test_mat4_t* const tool)
{
    static rcal_test_chain_t chain; /* static: large, and the tests are single-threaded */
    rcal_test_chain_from_dh(&chain, rows, n, base, tool);
    rcal_test_model_from_chain(model, &chain);
}

void rcal_test_chain_fk(const rcal_test_chain_t* const chain, const double* const q, rcal_test_mat4_t* const out)
{
    *out = chain->link[0];
    for (uint32_t i = 0; i < chain->joint_count; ++i) {
        rcal_test_mat4_t m;
        if (chain->joint_type[i] == RCAL_JOINT_REVOLUTE) {
            rcal_test_mat4_rot('z', q[i], &m);
        } else {
            rcal_test_mat4_trans(0.0, 0.0, q[i], &m);
        }
        rcal_test_mat4_mul(out, &m, out);
        rcal_test_mat4_mul(out, &chain->link[i + 1], out);
    }
}

void rcal_test_chain_perturb(const rcal_test_chain_t* const in, uint64_t* const rng, const double max_translation,
                             const double max_rotation, rcal_test_chain_t* const out)
{
    *out = *in;
    for (uint32_t i = 0; i <= in->joint_count; ++i) {
        rcal_test_mat4_t d;
        rcal_test_mat4_t r;
        rcal_test_mat4_trans(rcal_test_uniform(rng, -max_translation, max_translation),
                             rcal_test_uniform(rng, -max_translation, max_translation),
                             rcal_test_uniform(rng, -max_translation, max_translation), &d);
        const char axes[3] = {'x', 'y', 'z'};
        for (int k = 0; k < 3; ++k) {
            rcal_test_mat4_rot(axes[k], rcal_test_uniform(rng, -max_rotation, max_rotation), &r);
            rcal_test_mat4_mul(&d, &r, &d);
        }
        rcal_test_mat4_mul(&in->link[i], &d, &out->link[i]);
    }
}

void rcal_test_calibration(rcal_calibration_t* const cal, rcal_model_t* const robot,
                           const rcal_test_chain_t* const nominal, const rcal_test_chain_t* const truth,
                           const uint32_t g, const uint64_t model_hash)
{
    rcal_model_t m;
    rcal_test_model_from_chain(&m, nominal);
    rcal_calibration_init(cal, &m, model_hash);
    rcal_test_model_from_chain(&cal->calibrated, truth);
    cal->task_dim = g;
    if (robot != NULL) {
        *robot = m;
    }
}

double rcal_test_uniform(uint64_t* const state, const double lo, const double hi)
{
    uint64_t x = *state;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *state = x;
    const uint64_t r = x * 0x2545F4914F6CDD1DULL;
    return lo + (hi - lo) * ((double)(r >> 11) / 9007199254740992.0);
}
