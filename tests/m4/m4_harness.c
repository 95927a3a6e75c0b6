/* The entry points of m4_harness.h. The same file is compiled for the emulated
 * Cortex-M4F (tests/m4/m4.ld, no OS, no startup code) and for the host float build,
 * so both sides pack their outputs identically.
 *
 * Adding an entry is two steps: write int32_t harness_<name>(a, b, in, out) below,
 * calling the library, and list it in m4_harness_entries (declare it in the header).
 * Its cases are made in m4_vectors.c; tools/m4-estimate then replays them on the
 * M4F and, if its BENCH table lists the entry, estimates its cycles.
 *
 * The joint correction (issue 5) is expected as harness_correction: model a the
 * nominal chain, b the calibrated one, in = q_d, out = q_c (n reals), run with at
 * most 2 iterations and a zero tolerance so both always run (the benchmark case).
 * m4_vectors.c already makes its cases (PUMA 560, nominal and calibrated) as soon
 * as the entry exists, and tools/m4-estimate measures whichever of its
 * CORRECTION_SYMBOLS the library defines. With the API's real names, e.g.:
 *
 *   int32_t harness_correction(const rcal_model_t* const a, const rcal_model_t* const b,
 *                              const rcal_real_t* const in, rcal_real_t* const out)
 *   {
 *       static rcal_correction_t work;                  // its workspace, if any
 *       rcal_correction_options_t options;
 *       rcal_correction_options_init(&options);
 *       options.max_iterations = 2U;
 *       options.tolerance = RCAL_REAL_C(0.0);
 *       return (int32_t)rcal_compute_correction(a, b, &work, &options, in, out);
 *   }
 *
 * and {"correction", harness_correction, 0U, 1U} in m4_harness_entries. If the
 * status is not RCAL_OK but q_c is still written (clamped, singular), write it
 * anyway: the host and the M4F must then agree on it too. */
#include "m4_harness.h"

#include <string.h>

/* Buffers the emulator writes the inputs into and reads the outputs from (it finds
 * them by name; the linker script keeps them). Unused on the host. */
rcal_model_t harness_model_a;
rcal_model_t harness_model_b;
rcal_real_t harness_in[M4_HARNESS_IN_MAX];
rcal_real_t harness_out[M4_HARNESS_OUT_MAX];

const uint32_t harness_layout[4] = {(uint32_t)sizeof(rcal_model_t), (uint32_t)sizeof(rcal_transform_t),
                                    (uint32_t)RCAL_MAX_JOINTS, (uint32_t)sizeof(rcal_real_t)};

/* One workspace: the emulator and the generator run one call at a time. */
static rcal_data_t data;

static void put_transform(const rcal_transform_t* const t, rcal_real_t* const out)
{
    memcpy(out, t->R, sizeof(t->R));
    memcpy(out + 9, t->p, sizeof(t->p));
}

static void get_transform(const rcal_real_t* const in, rcal_transform_t* const t)
{
    memcpy(t->R, in, sizeof(t->R));
    memcpy(t->p, in + 9, sizeof(t->p));
}

static void put_frames(const rcal_model_t* const model, rcal_real_t* const out)
{
    put_transform(&data.world_T_tool, out);
    for (uint32_t i = 0U; i < model->joint_count; ++i) {
        put_transform(&data.world_T_joint[i], out + 12U * (i + 1U));
    }
}

int32_t harness_fk(const rcal_model_t* const a, const rcal_model_t* const b, const rcal_real_t* const in,
                   rcal_real_t* const out)
{
    (void)b;
    rcal_data_init(&data, a);
    const rcal_status_t status = rcal_compute_fk(a, &data, in);
    if (status == RCAL_OK) {
        put_frames(a, out);
    }
    return (int32_t)status;
}

int32_t harness_jacobian(const rcal_model_t* const a, const rcal_model_t* const b, const rcal_real_t* const in,
                         rcal_real_t* const out)
{
    (void)b;
    rcal_data_init(&data, a);
    const rcal_status_t status = rcal_compute_jacobian(a, &data, in);
    if (status == RCAL_OK) {
        put_frames(a, out);
        const uint32_t n = a->joint_count;
        rcal_real_t* const J = out + 12U * (n + 1U);
        for (uint32_t r = 0U; r < 6U; ++r) {
            for (uint32_t c = 0U; c < n; ++c) {
                J[r * n + c] = data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + c];
            }
        }
    }
    return (int32_t)status;
}

typedef void diff_fn(const rcal_transform_t* target, const rcal_transform_t* current, rcal_real_t e[6]);

/* target = in[0..12), current = in[12..24). */
static int32_t run_diff(diff_fn* const diff, const rcal_real_t* const in, rcal_real_t* const out)
{
    rcal_transform_t target;
    rcal_transform_t current;
    get_transform(in, &target);
    get_transform(in + 12, &current);
    diff(&target, &current, out);
    return (int32_t)RCAL_OK;
}

int32_t harness_pose_diff(const rcal_model_t* const a, const rcal_model_t* const b, const rcal_real_t* const in,
                          rcal_real_t* const out)
{
    (void)a;
    (void)b;
    return run_diff(rcal_pose_diff, in, out);
}

int32_t harness_axis_diff(const rcal_model_t* const a, const rcal_model_t* const b, const rcal_real_t* const in,
                          rcal_real_t* const out)
{
    (void)a;
    (void)b;
    return run_diff(rcal_axis_diff, in, out);
}

const m4_harness_entry_t m4_harness_entries[] = {
    {"fk", harness_fk, 12U, 12U},
    {"jacobian", harness_jacobian, 12U, 18U},
    {"pose_diff", harness_pose_diff, 6U, 0U},
    {"axis_diff", harness_axis_diff, 6U, 0U},
    {NULL, NULL, 0U, 0U},
};
