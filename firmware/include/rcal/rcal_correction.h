/// Error compensation (the reference chapter's Sec. 1, step 4): joint commands that put
/// the calibrated robot where the nominal model promised, and the calibrated forward
/// kinematics of a measuring arm.
///
/// The controller's own (nominal) inverse kinematics gives a joint target q_d for a
/// desired pose; the real robot, whose geometry is the calibrated chain, would reach
/// F_cal(q_d) instead of F_nom(q_d) (Eq. 3-4). rcal_correct_joints finds q_c with
/// F_cal(q_c) = F_nom(q_d) in the measured task coordinates G of the calibration, by
/// Newton steps with the calibrated geometric Jacobian, damped near singularities, that
/// never return a command worse than q_d (see rcal_correct_joints).
///
/// Model/workspace split: the rcal_calibration_t and rcal_correction_config_t are
/// const; an rcal_correction_data_t is caller-owned scratch plus diagnostics and
/// counters (one per thread). Nothing here allocates, recurses or blocks; every loop
/// is bounded by RCAL_MAX_JOINTS or RCAL_CORRECTION_MAX_ITERATIONS.
#ifndef RCAL_CORRECTION_H
#define RCAL_CORRECTION_H

#include <stdbool.h>
#include <stdint.h>

#include "rcal_calibration.h"
#include "rcal_config.h"
#include "rcal_kinematics.h"
#include "rcal_model.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Compile-time cap on rcal_correction_config_t.max_iterations, 1..16 (default 8): the
/// worst-case iteration bound of a correction whatever the configuration says.
#ifndef RCAL_CORRECTION_MAX_ITERATIONS
#define RCAL_CORRECTION_MAX_ITERATIONS 8
#endif
#if (RCAL_CORRECTION_MAX_ITERATIONS < 1) || (RCAL_CORRECTION_MAX_ITERATIONS > 16)
#error "RCAL_CORRECTION_MAX_ITERATIONS must be in 1..16"
#endif

/// Settings of the correction, set once by rcal_correction_config_init and then const.
///
/// Task coordinates: the residual e = target - current is the tool point difference
/// [m] and, for G = 6, the rotation vector of rcal_pose_diff, for G = 5 the two
/// components of rcal_axis_diff's vector about the current tool x and y axes [rad].
/// Rotation rows of the Jacobian and of e are scaled by rotation_weight, so the damped
/// least-squares problem is in one unit (m); singular values of the weighted task
/// Jacobian are in m/rad.
typedef struct {
    /// Trials (Newton, chord and halved steps) at most, 1..RCAL_CORRECTION_MAX_ITERATIONS
    /// (default 5: ordinary targets converge in 2-3, the rest is for targets near a
    /// singularity or the bound, which need more, shorter steps).
    uint32_t max_iterations;
    /// Converged when |e position| <= position_tolerance [m] ...
    rcal_real_t position_tolerance;
    /// ... and |e rotation| <= rotation_tolerance [rad] (not used for G = 3).
    /// Defaults 1e-10 (double) and 5e-6 (float, above its rounding noise).
    rcal_real_t rotation_tolerance;
    /// Under-actuated tasks only (G > joint_count, e.g. a 5-DOF arm and G = 6, where
    /// e cannot vanish): also converged, at the least-squares solution, when an
    /// undamped step moves no joint more than step_tolerance [rad or m]. Default 1e-9
    /// (double) / 1e-5 (float).
    rcal_real_t step_tolerance;
    /// Weight of rotation against position [m/rad], > 0 (default 1: 1 mrad of tool
    /// rotation counts like 1 mm of tool motion). Only changes the answer of
    /// under-actuated tasks and where damping starts.
    rcal_real_t rotation_weight;
    /// epsilon_0 [m/rad], >= 0: "near a singularity" means the estimate of the smallest
    /// singular value of the weighted task Jacobian (rcal_correction_data_t.
    /// sigma_estimate, in [sigma / sqrt(m), sigma]) is below it; such a step makes an
    /// unconverged result RCAL_E_SINGULAR. Also the floor of the damping threshold
    /// epsilon below (default 0.002: there 1 mm of error along the weakest direction
    /// needs at least 0.2 rad of joint motion, far beyond any calibration's bound).
    rcal_real_t singular_threshold;
    /// theta [rad], > 0: the step length beyond which damping starts (default 0.5).
    /// A step is damped when sigma_estimate < epsilon = max(epsilon_0, |e| / theta), for
    /// the weighted residual |e| [m]: lambda^2 = epsilon^2 - sigma_estimate^2 (0 above
    /// epsilon), which grows smoothly from 0 to epsilon at a singularity and keeps
    /// the step along the weakest direction below |e| / epsilon <= theta. A damped
    /// step is never longer than |e| / (2 lambda) [rad]. The threshold shrinks with
    /// |e|, so near a singular but reachable target the last steps are Newton's.
    rcal_real_t max_step;
    /// true: a step that follows a Newton step which was neither damped nor clamped
    /// is a chord (simplified Newton) step, for G <= joint_count: it solves that
    /// step's system again, same Jacobian and factorisation, with the new residual,
    /// at a fraction of the cost (no Jacobian, no factorisation). So at most every
    /// other step is a chord step and each factorisation serves two (the
    /// Newton-Shamanskii scheme). A chord step converges linearly, by about the
    /// relative change of the Jacobian over the step before (1e-3 to 1e-2 after a
    /// first step of 1-3 mm), where a Newton step squares the error: in float both
    /// end at its rounding (about 1e-7 m) from where a first step leaves, but a
    /// double build's 1e-10 m tolerance needs the Newton step. Default true in float
    /// builds, false in double builds.
    bool chord_steps;
} rcal_correction_config_t;

/// Failures a control loop survives, counted by rcal_correct_joints. The library only
/// increments them (wrapping at 2^32); the application reads and resets them.
typedef struct {
    uint32_t corrections;    ///< calls
    uint32_t converged;      ///< returned RCAL_OK
    uint32_t clamped;        ///< returned RCAL_E_CLAMPED
    uint32_t singular;       ///< returned RCAL_E_SINGULAR
    uint32_t not_converged;  ///< returned RCAL_E_NOT_CONVERGED
    uint32_t invalid;        ///< returned RCAL_E_NONFINITE or RCAL_E_ARG
} rcal_correction_counters_t;

/// Workspace of the correction: scratch, the diagnostics of the last call, counters.
typedef struct {
    /// Joint count of the robot this data was initialised for.
    uint32_t joint_count;
    /// Solver scratch, meaningless between calls: the 6 x 6 normal matrix and its
    /// factor, and a zero-padded task matrix. Here rather than on the stack, so that a
    /// correction needs little stack (firmware/README.md); first, where Thumb-2
    /// reaches it with short offsets.
    rcal_real_t scratch_normal[36];
    rcal_real_t scratch_padded[36];
    /// Forward kinematics / Jacobian scratch, used for both chains of the calibration.
    rcal_data_t kinematics;
    /// F_nom(q_d) of the last call, the pose the correction matched.
    rcal_transform_t world_T_target;
    /// Trials (Newton, chord and halved steps) the last call took, 0..max_iterations.
    uint32_t iterations;
    /// |p_target - p_cal(q_c)| [m] at the q_c the last call returned.
    rcal_real_t position_error;
    /// The rotation left at that q_c [rad]: tool axis angle (G = 5), rotation angle
    /// (G = 6), 0 for G = 3.
    rcal_real_t rotation_error;
    /// Estimate of the smallest singular value sigma of the weighted task Jacobian of
    /// the last step's system (a chord step's is the Newton step's before it)
    /// [m/rad], from the normal matrix A: 1 / sqrt(trace(A^-1)), which
    /// always lies in [sigma / sqrt(m), sigma] (m = min(G, n)); 0 when singular or no
    /// step was taken. So every step with sigma < epsilon (see max_step) is damped, and
    /// none with sigma >= sqrt(m) * epsilon is.
    rcal_real_t sigma_estimate;
    /// lambda of the last step [m/rad], 0 when undamped.
    rcal_real_t damping;
    /// max_i |q_c[i] - q_d[i]| of the last call [rad or m, mixed for mixed chains].
    rcal_real_t max_correction;
    rcal_correction_counters_t counters;
} rcal_correction_data_t;

/// Sets config to the defaults documented on each field. Cannot fail by contract.
void rcal_correction_config_init(rcal_correction_config_t* config);

/// Checks config: max_iterations in 1..RCAL_CORRECTION_MAX_ITERATIONS, tolerances
/// finite and >= 0, rotation_weight finite and > 0, singular_threshold finite and >= 0,
/// max_step finite and > 0. Returns RCAL_OK or RCAL_E_ARG; changes nothing. Reentrant.
rcal_status_t rcal_correction_config_validate(const rcal_correction_config_t* config);

/// Binds data to robot's joint count, clears diagnostics and counters.
/// Requires robot to pass rcal_model_validate. Cannot fail by contract.
void rcal_correction_data_init(rcal_correction_data_t* data, const rcal_model_t* robot);

/// Computes the corrected joint command q_c for the nominal joint target q_d, such
/// that the calibrated chain reaches the nominal chain's pose,
/// F_cal(q_c) = F_nom(q_d), in cal's task coordinates G (cal->task_dim):
///   G = 3  tool point (3 equations);
///   G = 5  tool point and tool z axis (5 equations);
///   G = 6  full tool pose (6 equations).
/// q_d and q_c have joint_count entries [rad revolute, m prismatic]; q_c may be q_d
/// (corrected in place). Starting at q = q_d, each Newton step solves the damped
/// least-squares system with a fixed-size LDL^T factorisation: of J J^T + lambda^2 I
/// (G x G) when G <= joint_count, which gives the minimum-norm step of a redundant arm
/// (e.g. 7-DOF and G = 6), or of J^T J + lambda^2 I (n x n) when G > joint_count, the
/// least-squares step of an under-actuated one (e.g. 5-DOF and G = 6); lambda as
/// config->max_step says. With config->chord_steps (the default in float builds) and
/// G <= joint_count, a step after a full-length undamped Newton step is a chord step
/// instead: that step's Jacobian and factorisation again, with the new residual. A step
/// that would take a joint beyond |q_c[i] - q_d[i]| <= cal->max_correction[i] is
/// shortened as a whole (same direction) until it does not. A trial whose weighted
/// residual is larger than the current one's is rejected, and half of it is tried next.
///
/// Guarantee: q_c is the best iterate by the weighted residual norm
/// |e|^2 = |p_target - p|^2 + rotation_weight^2 |v|^2 (v the rotation part the
/// correction uses: sin(angle) * axis for G = 6, the tool axis cross product for G = 5),
/// and q_d is iterate 0; so F_cal(q_c) is never further from F_nom(q_d) in that norm
/// than F_cal(q_d) is, whatever the status. q_c is always finite and within
/// cal->max_correction of q_d. (Position or rotation alone may trade against the other
/// by a little for G = 5, 6 when the residual cannot be cancelled.)
///
/// Returns, with q_c written in every case but the last two:
///   RCAL_OK               converged: the residual at q_c is within the tolerances (or,
///                         G > n, the least-squares step fell below step_tolerance);
///   RCAL_E_SINGULAR       not converged, and some step met a Jacobian near a
///                         singularity (sigma_estimate < singular_threshold);
///   RCAL_E_CLAMPED        not converged, not near a singularity, and some step was
///                         shortened by the bound: the target needs more correction
///                         than cal->max_correction allows (as far as the steps saw);
///   RCAL_E_NOT_CONVERGED  none of these: max_iterations trials did not reach the
///                         tolerance (q_c normally far closer than q_d);
///   RCAL_E_NONFINITE      a NaN/Inf in q_d, a value beyond +-1e5 (double) /
///                         +-4000 (float) (or an overflow from absurd prismatic
///                         values at q_d): q_c untouched;
///   RCAL_E_ARG            cal->task_dim is not 3, 5 or 6: q_c untouched.
/// In the three non-converged cases q_c is still the best iterate (see the guarantee),
/// a safe command: at worst q_d itself.
/// Writes data's scratch, diagnostics and one counter (the returned status's) plus
/// counters.corrections; nothing else.
/// Requires cal to pass rcal_calibration_validate (the slot guarantees it), config to
/// pass rcal_correction_config_validate and data bound to a robot with cal's joint
/// count (asserted).
/// Cost: 1 + (k + 1) forward kinematics (the first two share their sines and
/// cosines) and k pairs of triangular solves for k <= max_iterations <=
/// RCAL_CORRECTION_MAX_ITERATIONS trials, plus for each Newton step (all k at most; a
/// chord or halved step has none) one Jacobian and one 6 x 6 LDL^T factorisation (a
/// second one in damped steps). A 6-DOF arm, G = 6, 2 steps: about 10 000 instructions and 1.3 us on a current
/// x86-64 core (firmware/README.md has the measured figures, stack included; under
/// 1 KiB of stack on a Cortex-M4F). No allocation; reentrant for distinct data.
rcal_status_t rcal_correct_joints(const rcal_calibration_t* cal, const rcal_correction_config_t* config,
                                  rcal_correction_data_t* data, const rcal_real_t* q_d, rcal_real_t* q_c);

/// Corrected forward kinematics for measuring arms: the tool pose of the calibrated
/// chain for measured joint readings q (joint_count entries [rad, m]), i.e.
/// rcal_compute_fk(&cal->calibrated, data, q); read it with rcal_get_tool_pose(data).
/// The pose is in the measurement frame G of the calibration.
/// Writes what rcal_compute_fk writes. Requires data bound (rcal_data_init) to a chain
/// with cal's joint count. Returns RCAL_OK, or RCAL_E_NONFINITE for a NaN/Inf in q
/// (data unchanged). Cost: one forward kinematics; no allocation; reentrant.
rcal_status_t rcal_compute_corrected_fk(const rcal_calibration_t* cal, rcal_data_t* data, const rcal_real_t* q);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_CORRECTION_H */
