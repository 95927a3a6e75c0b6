/* Host side of the emulated Cortex-M4F check: builds the sample robots, draws random
 * configurations and pose pairs, runs every m4_harness.h entry on them with the host
 * float build of the firmware, and writes inputs and results to one file that
 * tools/m4-estimate replays on the emulated M4F (check) and times (bench).
 *
 * usage: m4-vectors OUT_FILE
 *
 * File format, little-endian, reals as rcal_real_t:
 *   "RCM4", u32 version (1), u32 layout[4] (see harness_layout)
 *   u32 model_count, then per model: char name[16], the rcal_model_t bytes
 *   u32 case_count, then per case: char entry[16], i32 model_a, i32 model_b (-1: none),
 *     u32 flags (M4_CASE_TYPICAL: a real-time-loop input, used for timing),
 *     u32 n_in, real in[n_in], i32 status, u32 n_out, real out[n_out] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "m4_harness.h"
#include "rcal_test_models.h"

#define PI 3.14159265358979323846
#define M4_CASE_TYPICAL 1U
#define CONFIGS_PER_MODEL 30
#define WIDE_CONFIGS_PER_MODEL 3
#define MAX_MODELS 8
#define MAX_CASES 1024

typedef struct {
    const char* name;
    rcal_model_t model;
} named_model_t;

typedef struct {
    const char* entry;
    int32_t a;
    int32_t b;
    uint32_t flags;
    uint32_t n_in;
    rcal_real_t in[M4_HARNESS_IN_MAX];
} case_t;

static named_model_t models[MAX_MODELS];
static uint32_t model_count;
static case_t cases[MAX_CASES];
static uint32_t case_count;

static void add_model(const char* const name, const rcal_test_dh_t* const rows, const uint32_t n,
                      const rcal_test_mat4_t* const base, const rcal_test_mat4_t* const tool)
{
    if (model_count == MAX_MODELS) {
        abort();
    }
    models[model_count].name = name;
    rcal_test_model_from_dh(&models[model_count].model, rows, n, base, tool);
    ++model_count;
}

static case_t* add_case(const char* const entry, const int32_t a, const uint32_t flags)
{
    if (case_count == MAX_CASES) {
        abort();
    }
    case_t* const c = &cases[case_count++];
    memset(c, 0, sizeof(*c));
    c->entry = entry;
    c->a = a;
    c->b = -1;
    c->flags = flags;
    return c;
}

/* out = Trans(x, y, z) * Rot(axis, angle). */
static void moved_turn(const double x, const double y, const double z, const char axis, const double angle,
                       rcal_test_mat4_t* const out)
{
    rcal_test_mat4_t t;
    rcal_test_mat4_t r;
    rcal_test_mat4_trans(x, y, z, &t);
    rcal_test_mat4_rot(axis, angle, &r);
    rcal_test_mat4_mul(&t, &r, out);
}

/* PUMA 560 with a plausible calibration error: every DH parameter off by a little,
 * the base shifted and turned. The calibrated model of the correction benchmark. */
static void add_puma_calibrated(void)
{
    rcal_test_dh_t rows[6];
    memcpy(rows, rcal_test_puma560, sizeof(rows));
    for (int i = 0; i < 6; ++i) {
        const double s = (i % 2 == 0) ? 1.0 : -1.0;
        rows[i].theta += s * 0.002 * (double)(i + 1);
        rows[i].d += s * 0.0005;
        rows[i].a += 0.001;
        rows[i].alpha -= s * 0.001;
    }
    rcal_test_mat4_t base;
    moved_turn(0.002, -0.001, 0.003, 'z', 0.01, &base);
    add_model("puma560_cal", rows, 6, &base, NULL);
}

static void add_models(void)
{
    rcal_test_mat4_t base;
    rcal_test_mat4_t tool;
    moved_turn(0.1, -0.2, 0.05, 'x', 0.3, &base);
    moved_turn(0.0, 0.02, 0.15, 'y', -0.7, &tool);
    add_model("planar2r", rcal_test_planar2r, 2, NULL, NULL);
    add_model("planar3r", rcal_test_planar3r, 3, NULL, NULL);
    add_model("puma560", rcal_test_puma560, 6, NULL, NULL);
    add_model("stanford", rcal_test_stanford, 6, &base, &tool);
    add_model("mixed8", rcal_test_mixed8, 8, &base, &tool);
    add_puma_calibrated();
}

static int32_t model_index(const char* const name)
{
    for (uint32_t m = 0U; m < model_count; ++m) {
        if (strcmp(models[m].name, name) == 0) {
            return (int32_t)m;
        }
    }
    abort();
}

static void random_q(const rcal_model_t* const m, uint64_t* const rng, const double range, rcal_real_t* const q)
{
    for (uint32_t i = 0U; i < m->joint_count; ++i) {
        const int prismatic = m->joint_type[i] == RCAL_JOINT_PRISMATIC;
        q[i] = (rcal_real_t)(prismatic ? rcal_test_uniform(rng, -0.2, 0.5) : rcal_test_uniform(rng, -range, range));
    }
}

static void add_kinematics_cases(uint64_t* const rng)
{
    for (uint32_t m = 0U; m < model_count; ++m) {
        const rcal_model_t* const model = &models[m].model;
        for (int k = 0; k < CONFIGS_PER_MODEL + WIDE_CONFIGS_PER_MODEL; ++k) {
            /* A few configurations far outside [-pi, pi] exercise the range reduction. */
            const int wide = k >= CONFIGS_PER_MODEL;
            case_t* const fk = add_case("fk", (int32_t)m, wide ? 0U : M4_CASE_TYPICAL);
            fk->n_in = model->joint_count;
            random_q(model, rng, wide ? 40.0 : PI, fk->in);
            case_t* const jac = add_case("jacobian", (int32_t)m, fk->flags);
            *jac = *fk;
            jac->entry = "jacobian";
        }
    }
    /* Beyond the sincos range limit (libm's sinf/cosf on both sides), NaN and Inf. */
    const int32_t puma = model_index("puma560");
    const rcal_real_t odd[3] = {RCAL_REAL_C(5000.25), (rcal_real_t)NAN, (rcal_real_t)INFINITY};
    for (int k = 0; k < 3; ++k) {
        case_t* const c = add_case((k == 0) ? "fk" : "jacobian", puma, 0U);
        c->n_in = 6;
        random_q(&models[puma].model, rng, PI, c->in);
        c->in[k + 1] = odd[k];
    }
}

static void put_mat4(const rcal_test_mat4_t* const m, rcal_real_t* const out)
{
    rcal_transform_t t;
    rcal_test_transform_from_mat4(m, &t);
    memcpy(out, t.R, sizeof(t.R));
    memcpy(out + 9, t.p, sizeof(t.p));
}

/* A random rotation (three random elementary turns) with a random origin. */
static void random_pose(uint64_t* const rng, rcal_test_mat4_t* const out)
{
    rcal_test_mat4_t a;
    rcal_test_mat4_t b;
    rcal_test_mat4_t c;
    rcal_test_mat4_t t;
    rcal_test_mat4_rot('z', rcal_test_uniform(rng, -PI, PI), &a);
    rcal_test_mat4_rot('y', rcal_test_uniform(rng, -PI, PI), &b);
    rcal_test_mat4_rot('x', rcal_test_uniform(rng, -PI, PI), &c);
    /* One draw per statement: argument evaluation order is unspecified. */
    const double x = rcal_test_uniform(rng, -1.0, 1.0);
    const double y = rcal_test_uniform(rng, -1.0, 1.0);
    const double z = rcal_test_uniform(rng, -1.0, 1.0);
    rcal_test_mat4_trans(x, y, z, &t);
    rcal_test_mat4_mul(&t, &a, out);
    rcal_test_mat4_mul(out, &b, out);
    rcal_test_mat4_mul(out, &c, out);
}

/* target = current * Rot(axis, angle) * Trans(small): random pairs, and pairs at the
 * small-angle and half-turn branches of the difference functions. */
static void add_diff_cases(uint64_t* const rng)
{
    const char axes[3] = {'x', 'y', 'z'};
    const double angles[] = {0.0, 1e-5, 3e-4, 2e-3, 0.5, 2.0, PI - 0.02, PI - 3e-3, PI - 1e-4, PI};
    const int n_angles = (int)(sizeof(angles) / sizeof(angles[0]));
    for (int k = 0; k < 20 + 3 * n_angles; ++k) {
        rcal_test_mat4_t current;
        rcal_test_mat4_t target;
        random_pose(rng, &current);
        if (k < 20) {
            random_pose(rng, &target);
        } else {
            rcal_test_mat4_t r;
            rcal_test_mat4_t t;
            rcal_test_mat4_rot(axes[k % 3], angles[(k - 20) / 3], &r);
            const double x = rcal_test_uniform(rng, -0.01, 0.01);
            const double z = rcal_test_uniform(rng, -0.01, 0.01);
            rcal_test_mat4_trans(x, 0.0, z, &t);
            rcal_test_mat4_mul(&current, &r, &target);
            rcal_test_mat4_mul(&target, &t, &target);
        }
        case_t* const pose = add_case("pose_diff", -1, (k < 20) ? M4_CASE_TYPICAL : 0U);
        pose->n_in = 24;
        put_mat4(&target, pose->in);
        put_mat4(&current, pose->in + 12);
        case_t* const axis = add_case("axis_diff", -1, pose->flags);
        *axis = *pose;
        axis->entry = "axis_diff";
    }
}

static const m4_harness_entry_t* find_entry(const char* const name)
{
    for (const m4_harness_entry_t* e = m4_harness_entries; e->name != NULL; ++e) {
        if (strcmp(e->name, name) == 0) {
            return e;
        }
    }
    return NULL;
}

/* The joint correction, once the harness has it (see m4_harness.c): the targets of
 * the PUMA 560 with its calibrated twin, as in the benchmark. */
static void add_correction_cases(uint64_t* const rng)
{
    if (find_entry("correction") == NULL) {
        return;
    }
    const int32_t nominal = model_index("puma560");
    for (int k = 0; k < CONFIGS_PER_MODEL; ++k) {
        case_t* const c = add_case("correction", nominal, M4_CASE_TYPICAL);
        c->b = model_index("puma560_cal");
        c->n_in = models[nominal].model.joint_count;
        random_q(&models[nominal].model, rng, PI, c->in);
    }
}

/* The correction's other paths (m4_harness.c, harness_correct_paths): the PUMA
 * wrist (q5 = 0) and elbow (stretched) singularities, G = 3 and G = 5, a joint on its
 * limit or near it, and a bound the correction needs more than. */
static void add_correction_path_cases(uint64_t* const rng)
{
    if (find_entry("correct_paths") == NULL) {
        return;
    }
    const int32_t nominal = model_index("puma560");
    for (int k = 0; k < 24; ++k) {
        case_t* const c = add_case("correct_paths", nominal, 0U);
        c->b = model_index("puma560_cal");
        c->n_in = 10U;
        random_q(&models[nominal].model, rng, PI, c->in);
        const int kind = k % 6;
        c->in[6] = (kind == 2) ? RCAL_REAL_C(3.0) : ((kind == 3) ? RCAL_REAL_C(5.0) : RCAL_REAL_C(6.0));
        c->in[7] = (rcal_real_t)(k % 6);
        c->in[8] = RCAL_REAL_C(-1.0);
        c->in[9] = RCAL_REAL_C(0.08726646259971647);
        if (kind == 0) {
            c->in[4] = RCAL_REAL_C(0.0); /* wrist */
        } else if (kind == 1) {
            c->in[2] = (rcal_real_t)-atan2(0.4318, 0.0203); /* elbow stretched */
        } else if (kind == 4) {
            c->in[8] = (k % 12 < 6) ? RCAL_REAL_C(0.0) : RCAL_REAL_C(0.002); /* on / near a limit */
        } else if (kind == 5) {
            c->in[9] = RCAL_REAL_C(0.002); /* less than it needs */
        }
    }
}

/* Tracking mode (harness_correct_track): the PUMA 560 blending its calibrated twin
 * in while the target moves, through the wrist singularity at every third case, with
 * rate limits that hold it back (0.05 rad/s) or hardly (5 rad/s). */
static void add_correction_tracking_cases(uint64_t* const rng)
{
    if (find_entry("correct_track") == NULL) {
        return;
    }
    const int32_t nominal = model_index("puma560");
    for (int k = 0; k < 12; ++k) {
        case_t* const c = add_case("correct_track", nominal, 0U);
        c->b = model_index("puma560_cal");
        c->n_in = 14U;
        random_q(&models[nominal].model, rng, PI, c->in);
        c->in[6] = (rcal_real_t)(8 + 2 * k);
        for (int i = 0; i < 6; ++i) {
            c->in[7 + i] = (rcal_real_t)(0.001 * (double)((i + k) % 3 - 1));
        }
        if (k % 3 == 0) {
            c->in[4] = (rcal_real_t)(-0.004 * (double)(4 + k)); /* q5 crosses 0 half way */
            c->in[11] = RCAL_REAL_C(0.008);
        }
        c->in[13] = (k % 2) ? RCAL_REAL_C(5.0) : RCAL_REAL_C(0.05);
    }
}

static void put_u32(FILE* const f, const uint32_t v)
{
    const unsigned char b[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                                (unsigned char)(v >> 24)};
    fwrite(b, 1, 4, f);
}

static void put_name(FILE* const f, const char* const name)
{
    char buf[16] = {0};
    if (strlen(name) >= sizeof(buf)) {
        abort();
    }
    memcpy(buf, name, strlen(name));
    fwrite(buf, 1, sizeof(buf), f);
}

/* The host is little-endian x86_64 or arm64 and rcal_model_t holds only 4-byte and
 * 1-byte fields, so its bytes are the M4F's (harness_layout lets the emulator check). */
static void write_file(FILE* const f)
{
    fwrite("RCM4", 1, 4, f);
    put_u32(f, 1U);
    for (int i = 0; i < 4; ++i) {
        put_u32(f, harness_layout[i]);
    }
    put_u32(f, model_count);
    for (uint32_t m = 0U; m < model_count; ++m) {
        put_name(f, models[m].name);
        fwrite(&models[m].model, sizeof(rcal_model_t), 1, f);
    }
    put_u32(f, case_count);
    for (uint32_t k = 0U; k < case_count; ++k) {
        const case_t* const c = &cases[k];
        const rcal_model_t* const a = (c->a >= 0) ? &models[c->a].model : NULL;
        const rcal_model_t* const b = (c->b >= 0) ? &models[c->b].model : NULL;
        static rcal_real_t out[M4_HARNESS_OUT_MAX];
        memset(out, 0, sizeof(out));
        const m4_harness_entry_t* const e = find_entry(c->entry);
        if (e == NULL) {
            fprintf(stderr, "m4-vectors: no harness entry %s\n", c->entry);
            exit(1);
        }
        const int32_t status = e->fn(a, b, c->in, out);
        const uint32_t n_out = e->out_fixed + e->out_per_joint * ((a != NULL) ? a->joint_count : 0U);
        put_name(f, c->entry);
        put_u32(f, (uint32_t)c->a);
        put_u32(f, (uint32_t)c->b);
        put_u32(f, c->flags);
        put_u32(f, c->n_in);
        fwrite(c->in, sizeof(rcal_real_t), c->n_in, f);
        put_u32(f, (uint32_t)status);
        put_u32(f, n_out);
        fwrite(out, sizeof(rcal_real_t), n_out, f);
    }
}

int main(int argc, char** argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: m4-vectors OUT_FILE\n");
        return 2;
    }
    uint64_t rng = 20240605;
    add_models();
    add_kinematics_cases(&rng);
    add_diff_cases(&rng);
    add_correction_cases(&rng);
    add_correction_path_cases(&rng);
    add_correction_tracking_cases(&rng);
    FILE* const f = fopen(argv[1], "wb");
    if (f == NULL) {
        perror(argv[1]);
        return 1;
    }
    write_file(f);
    if (fclose(f) != 0) {
        perror(argv[1]);
        return 1;
    }
    return 0;
}
