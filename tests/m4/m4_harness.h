/* Entry points that run the firmware on the emulated Cortex-M4F (tools/m4-estimate)
 * and, compiled for the host, produce the reference results (m4_vectors.c).
 *
 * Every entry has the same shape so the emulator needs no per-function knowledge: two
 * model pointers (a, b: the entry documents which it uses), a flat real input array
 * and a flat real output array; the return value is an rcal_status_t. The emulator
 * passes them in r0-r3 and finds the entry by its symbol name, harness_<name>.
 * On a failing status an entry writes nothing to out. */
#ifndef M4_HARNESS_H
#define M4_HARNESS_H

#include <stdint.h>

#include "rcal/rcal.h"

typedef int32_t m4_harness_fn(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                              rcal_real_t* out);

/* Largest input and output of any entry, in reals. */
#define M4_HARNESS_IN_MAX 64
#define M4_HARNESS_OUT_MAX (12 * (RCAL_MAX_JOINTS + 1) + 6 * RCAL_MAX_JOINTS)

/* FK of model a at q = in[0..n): out = tool pose (R row-major, then p: 12 reals), then
 * world_T_joint[0..n) (12 each). */
int32_t harness_fk(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in, rcal_real_t* out);

/* FK + Jacobian of model a at q = in[0..n): out as harness_fk, then world_J_tool
 * packed row-major 6 x n. */
int32_t harness_jacobian(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                         rcal_real_t* out);

/* rcal_pose_diff(target = in[0..12), current = in[12..24)): out = e[0..6). */
int32_t harness_pose_diff(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                          rcal_real_t* out);

/* rcal_axis_diff(target = in[0..12), current = in[12..24)): out = e[0..6). */
int32_t harness_axis_diff(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                          rcal_real_t* out);

/* rcal_correct_joints(nominal = a, calibrated = b, G = 6, exactly 2 steps): in = q_d,
 * out = q_c (joint count of a). */
int32_t harness_correction(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in, rcal_real_t* out);

/* rcal_correct_joints on its other paths (see m4_harness.c): nominal = a, calibrated =
 * b, in = q_d, G, a joint limit and the bound; out = q_c, status, errors, blend. */
int32_t harness_correct_paths(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                                 rcal_real_t* out);

/* rcal_correct_joints_tracking through a calibration swap mid-trajectory (see
 * m4_harness.c): nominal = a, calibrated = b, in = q_d, ticks, motion, rate; out = q_c,
 * then the tracking state's max_change, lag, calibration_changes, rate_limited. */
int32_t harness_correct_track(const rcal_model_t* a, const rcal_model_t* b, const rcal_real_t* in,
                                 rcal_real_t* out);

/* The entries by name, for the host generator; terminated by a NULL name. */
typedef struct {
    const char* name;        /* the entry is harness_<name> */
    m4_harness_fn* fn;
    uint32_t out_fixed;      /* it writes out_fixed + out_per_joint * (joints of model a) reals */
    uint32_t out_per_joint;
} m4_harness_entry_t;
extern const m4_harness_entry_t m4_harness_entries[];

/* sizeof(rcal_model_t), sizeof(rcal_transform_t), RCAL_MAX_JOINTS, sizeof(rcal_real_t):
 * the emulator compares the ARM build's values with the host's before it copies
 * model bytes from one to the other. */
extern const uint32_t harness_layout[4];

#endif /* M4_HARNESS_H */
