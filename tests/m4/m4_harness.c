/* The entry points of m4_harness.h. The same file is compiled for the emulated
 * Cortex-M4F (tests/m4/m4.ld, no OS, no startup code) and for the host float build,
 * so both sides pack their outputs identically.
 *
 * Adding an entry is two steps: write int32_t harness_<name>(a, b, in, out) below,
 * calling the library, and list it in m4_harness_entries (declare it in the header).
 * Its cases are made in m4_vectors.c; tools/m4-estimate then replays them on the
 * M4F and, if its BENCH table lists the entry, estimates its cycles. */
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

/* The whole joint correction, the benchmark case: G = 6, exactly 2 steps (zero
 * tolerances; the default configuration otherwise, so in float a Newton and a chord
 * step), a bound no step reaches. */
int32_t harness_correction(const rcal_model_t* const a, const rcal_model_t* const b, const rcal_real_t* const in,
                           rcal_real_t* const out)
{
    static rcal_calibration_t cal;
    static rcal_correction_data_t work;
    const uint64_t hash = 0U;
    rcal_calibration_init(&cal, a, hash);
    cal.calibrated = *b;
    cal.task_dim = 6U;
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    config.max_iterations = 2U;
    config.position_tolerance = RCAL_REAL_C(0.0);
    config.rotation_tolerance = RCAL_REAL_C(0.0);
    config.step_tolerance = RCAL_REAL_C(0.0);
    rcal_correction_data_init(&work, a);
    const rcal_status_t s = rcal_correct_joints(&cal, &config, &work, in, out);
    /* With zero tolerances "not converged" is the expected end of both steps. */
    return (int32_t)((s == RCAL_E_NOT_CONVERGED) ? RCAL_OK : s);
}

/* The correction's other paths, with the defaults: in = q_d (6), G (in[6]: 3, 5 or 6),
 * a joint j (in[7]) whose upper limit sits gap = in[8] above q_d[j] (in[8] < 0: no
 * limits), and the bound of every joint (in[9]); out = q_c, then the status,
 * position_error, rotation_error and blend. Targets at singularities, on a joint
 * limit, beyond the bound, G = 3 on six joints (the nominal tool rotation) and G = 5. */
int32_t harness_correct_paths(const rcal_model_t* const a, const rcal_model_t* const b,
                                 const rcal_real_t* const in, rcal_real_t* const out)
{
    static rcal_calibration_t cal;
    static rcal_correction_data_t work;
    const uint64_t hash = 0U;
    rcal_calibration_init(&cal, a, hash);
    cal.calibrated = *b;
    cal.task_dim = (uint32_t)in[6];
    const uint32_t n = a->joint_count;
    if (in[8] >= RCAL_REAL_C(0.0)) {
        const uint32_t j = (uint32_t)in[7];
        for (uint32_t i = 0U; i < n; ++i) {
            cal.joint_min[i] = in[i] - RCAL_REAL_C(1.0);
            cal.joint_max[i] = in[i] + RCAL_REAL_C(1.0);
        }
        cal.joint_max[j] = in[j] + in[8];
    }
    for (uint32_t i = 0U; i < n; ++i) {
        cal.max_correction[i] = in[9];
    }
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    rcal_correction_data_init(&work, a);
    const rcal_status_t s = rcal_correct_joints(&cal, &config, &work, in, out);
    if ((s == RCAL_E_NONFINITE) || (s == RCAL_E_ARG) || (s == RCAL_E_JOINT_LIMIT)) {
        return (int32_t)s;
    }
    out[n] = (rcal_real_t)s;
    out[n + 1U] = work.position_error;
    out[n + 2U] = work.rotation_error;
    out[n + 3U] = work.blend;
    return (int32_t)RCAL_OK;
}

/* Tracking mode (rcal_correct_joints_tracking), a calibration swap mid-trajectory:
 * in = q_d (6), the ticks K (in[6], 2..40), the target's motion per tick (in[7..13)),
 * max_correction_rate (in[13], period 1 ms). The first tick runs with the identity
 * calibration of a (sequence 0), the other K - 1 with the calibrated chain b (sequence
 * 1) while q_d moves; out = q_c of the last tick, then tracking max_change, lag,
 * calibration_changes and rate_limited. */
int32_t harness_correct_track(const rcal_model_t* const a, const rcal_model_t* const b,
                                 const rcal_real_t* const in, rcal_real_t* const out)
{
    static rcal_calibration_t identity;
    static rcal_calibration_t cal;
    static rcal_correction_data_t work;
    const uint64_t hash = 0U;
    rcal_calibration_init(&identity, a, hash);
    rcal_calibration_init(&cal, a, hash);
    cal.calibrated = *b;
    cal.task_dim = 6U;
    cal.sequence = 1U;
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    config.max_correction_rate = in[13];
    if (rcal_correction_config_validate(&config) != RCAL_OK) {
        return (int32_t)RCAL_E_ARG;
    }
    rcal_correction_data_init(&work, a);
    const uint32_t n = a->joint_count;
    const uint32_t ticks = (uint32_t)in[6];
    if ((n > 6U) || (ticks < 2U) || (ticks > 40U)) {
        return (int32_t)RCAL_E_ARG;
    }
    rcal_real_t q_d[6];
    rcal_real_t q_c[6];
    for (uint32_t k = 0U; k < ticks; ++k) {
        for (uint32_t i = 0U; i < n; ++i) {
            q_d[i] = in[i] + (rcal_real_t)k * in[7U + i];
        }
        const rcal_status_t s = rcal_correct_joints_tracking((k == 0U) ? &identity : &cal, &config, &work, q_d, q_c);
        if ((s == RCAL_E_NONFINITE) || (s == RCAL_E_ARG) || (s == RCAL_E_JOINT_LIMIT)) {
            return (int32_t)s;
        }
    }
    for (uint32_t i = 0U; i < n; ++i) {
        out[i] = q_c[i];
    }
    out[n] = work.tracking.max_change;
    out[n + 1U] = work.tracking.lag;
    out[n + 2U] = (rcal_real_t)work.tracking.calibration_changes;
    out[n + 3U] = (rcal_real_t)work.tracking.rate_limited;
    return (int32_t)RCAL_OK;
}

const m4_harness_entry_t m4_harness_entries[] = {
    {"fk", harness_fk, 12U, 12U},
    {"jacobian", harness_jacobian, 12U, 18U},
    {"pose_diff", harness_pose_diff, 6U, 0U},
    {"correction", harness_correction, 0U, 1U},
    {"axis_diff", harness_axis_diff, 6U, 0U},
    {"correct_paths", harness_correct_paths, 4U, 1U},
    {"correct_track", harness_correct_track, 4U, 1U},
    {NULL, NULL, 0U, 0U},
};
