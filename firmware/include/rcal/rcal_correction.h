/// Error compensation (the reference chapter's Sec. 1, step 4): joint commands that put
/// the calibrated robot where the nominal model promised, and the calibrated forward
/// kinematics of a measuring arm.
///
/// The controller's own (nominal) inverse kinematics gives a joint target q_d for a
/// desired pose; the real robot, whose geometry is the calibrated chain, would reach
/// F_cal(q_d) instead of F_nom(q_d) (Eq. 3-4). rcal_correct_joints finds q_c with
/// F_cal(q_c) = F_nom(q_d) in the measured task coordinates G of the calibration, tool
/// point first, by a fixed number of task-priority damped least-squares steps with the
/// calibrated geometric Jacobian: continuous in q_d, within the joint limits, never
/// worse than q_d (see rcal_correct_joints).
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
/// [m] (the primary task) and the rotation rows (the secondary task, see
/// rcal_correct_joints): sin(angle) * axis of the rotation left (G = 6, and G = 3 on
/// n >= 6), or the components of z_current x z_target about the current tool x and y
/// axes (G = 5). Rotation rows of the Jacobian and of e are scaled by rotation_weight,
/// so both tasks are in one unit (m); singular values of the task Jacobians are in
/// m/rad.
typedef struct {
    /// Steps at most, 1..RCAL_CORRECTION_MAX_ITERATIONS (default 5). Every call takes
    /// this many unless both tasks are within their tolerances earlier (ordinary
    /// targets after 2-3 steps).
    uint32_t max_iterations;
    /// The position task is converged when |e position| <= position_tolerance [m] ...
    rcal_real_t position_tolerance;
    /// ... the rotation task when its angle's sine <= rotation_tolerance [rad].
    /// Defaults 1e-10 (double) and 5e-6 (float, above its rounding noise).
    rcal_real_t rotation_tolerance;
    /// Under-actuated rotation tasks only (3 + rotation rows > joint_count, e.g. a 5-DOF
    /// arm and G = 6, where the rotation cannot vanish): also converged, at its
    /// least-squares optimum in what the position task leaves free, when the rotation
    /// task's part of a step moves no joint more than step_tolerance [rad or m]. Default
    /// 1e-9 (double) / 1e-5 (float).
    rcal_real_t step_tolerance;
    /// Weight of rotation against position [m/rad], > 0 (default 1: 1 mrad of tool
    /// rotation counts like 1 mm of tool motion). Scales the rotation task's
    /// conditioning, hence where its damping starts, and the never-worse norm.
    rcal_real_t rotation_weight;
    /// eps [m/rad], >= 0 (default 0.06): each task block (position; rotation after it,
    /// with its own pair below) is damped where the estimate s of its squared smallest singular value is below
    /// eps^2, by lambda^2 = max_damping^2 (1 - s / eps^2)^2: a smooth function of the
    /// conditioning, applied at every step, 0 with a zero slope at eps and max_damping^2
    /// at a singularity. The estimate (rcal_correction_data_t.sigma_estimate), from the
    /// trace of the block's inverse, lies in [sigma / sqrt(k), sigma] for a k-row block,
    /// so every block with sigma < eps is damped and none with sigma >= sqrt(k) eps (1.7
    /// eps for k = 3). Scale it with the robot: singular values grow with its link
    /// lengths.
    rcal_real_t damping_threshold;
    /// lambda_max [m/rad], >= 0 (default 0.06): the damping at a singularity, which bounds
    /// the slope of the correction there: a step's component along a direction of
    /// singular value sigma is e_s sigma / (sigma^2 + lambda^2) <= e_s / (2 lambda).
    /// 0 turns damping off (a singular block then takes no step).
    rcal_real_t max_damping;
    /// The same two for the rotation task (defaults 0.1 and 0.06 m/rad): the rotation is
    /// damped more, because near a wrist singularity the rotation that cannot be had is
    /// large in these units and the slope of the correction is e_s / lambda^2 there.
    rcal_real_t rotation_damping_threshold;
    rcal_real_t rotation_max_damping;
    /// The same two for the whole task, both blocks together (defaults 0.02 and 0.03
    /// m/rad): where the two blocks are each well enough conditioned but strongly
    /// coupled, the whole Jacobian can still be near singular (the algorithmic
    /// singularity of task priority); its estimate, after the blocks' own damping, lies
    /// in [sigma^2 / m, sigma^2] for m = 3 + rotation rows, and its damping is added to
    /// both blocks, as in plain damped least squares.
    rcal_real_t task_damping_threshold;
    rcal_real_t task_max_damping;
    /// Fraction of each joint's bound max_correction[i], 0..0.5 (default 0.2), over which
    /// its correction saturates smoothly before the bound or a joint limit (see
    /// rcal_correct_joints); 0 is a plain clip.
    rcal_real_t saturation_margin;
    /// theta [rad or m], > 0 (default 0.05): a smooth trust region, each step dx is taken
    /// as dx / sqrt(1 + |dx|^2 / theta^2): unchanged to second order when short, never
    /// longer than theta, where the linearisation of a long step says little.
    rcal_real_t max_step;
    /// r [rad or m], >= 0 (default 0.02): the position step's trust radius, chosen from
    /// the step rather than from the conditioning (Levenberg-Marquardt; More & Sorensen
    /// 1983): where the undamped position step J1^T A11^-1 e1 (after damping_threshold's
    /// damping, if any) is longer than r, the position block's damping mu is raised by
    /// one Newton step on 1 / |dx(mu)| = 1 / r, so that the step is about r long; mu is
    /// 0 wherever the undamped step fits, and grows from 0 continuously with the step it
    /// would take. It acts near a singularity only, where the block's conditioning
    /// estimate s is below (4 damping_threshold)^2, and grows as r / (1 - s / (4
    /// damping_threshold)^2), infinite at that band's edge: a large correction away
    /// from singularities is not held back. 0 turns it off (so does a damping_threshold
    /// of 0).
    rcal_real_t trust_radius;
    /// Tracking mode (rcal_correct_joints_tracking) only: the fastest any joint's
    /// correction q_c[i] - q_d[i] may change [rad/s revolute, m/s prismatic], finite and
    /// > 0 (default 0.5 rad/s: 0.029 deg per tick at 1 kHz, a 1 deg swap blended in
    /// within 35 ms) ...
    rcal_real_t max_correction_rate;
    /// ... and the loop period [s], finite and > 0 (default 0.001: 1 kHz). Between two
    /// tracking calls no joint's correction changes by more than
    /// max_correction_rate * period.
    rcal_real_t period;
} rcal_correction_config_t;

/// Outcomes of rcal_correct_joints, counted. The library only increments them
/// (wrapping at 2^32); the application reads and resets them.
typedef struct {
    uint32_t corrections;          ///< calls
    uint32_t converged;            ///< returned RCAL_OK
    uint32_t orientation_limited;  ///< returned RCAL_E_ORIENTATION_LIMITED
    uint32_t clamped;              ///< returned RCAL_E_CLAMPED
    uint32_t singular;             ///< returned RCAL_E_SINGULAR
    uint32_t not_converged;        ///< returned RCAL_E_NOT_CONVERGED
    uint32_t joint_limit;          ///< returned RCAL_E_JOINT_LIMIT
    uint32_t invalid;              ///< returned RCAL_E_NONFINITE or RCAL_E_ARG
    /// Not a status, a subset of the written outcomes: the never-worse safeguard's
    /// blend was still worse than q_d, so q_c is q_d itself (the one branch with a
    /// jump, see rcal_correct_joints; blend is then 0, as where the last iterate is
    /// no better than q_d at all).
    uint32_t fallbacks;
} rcal_correction_counters_t;

/// Tracking state (rcal_correct_joints_tracking): the correction of the previous tick,
/// so that the next one moves from it at a bounded rate. Part of rcal_correction_data_t.
typedef struct {
    /// False after rcal_correction_data_init / rcal_correction_tracking_reset: the next
    /// tracking call starts from a zero correction (the command was q_d itself).
    bool active;
    /// The sequence of the calibration the last call ran with.
    uint64_t sequence;
    /// The correction q_c - q_d the last call returned, per joint [rad or m].
    rcal_real_t delta[RCAL_MAX_JOINTS];
    /// max_i |delta[i] - its previous value| of the last call: the per-tick change of the
    /// correction [rad or m]; <= max_correction_rate * period unless forced.
    rcal_real_t max_change;
    /// max_i |stateless correction - delta[i]| after the last call: how far the output
    /// still lags behind rcal_correct_joints' answer [rad or m]; 0 once caught up.
    rcal_real_t lag;
    /// The last call had to move a joint's correction by more than the rate allows to
    /// keep q_c within the joint limits and the bound (q_d moving towards a limit while
    /// its correction points beyond it): q_c sits on that limit or bound.
    bool forced;
    /// Calibration changes (a new sequence in the slot) seen while active: each is
    /// blended in under the rate limit, not stepped to.
    uint32_t calibration_changes;
    /// Calls whose output was held back by the rate limit (lag > 0 afterwards).
    uint32_t rate_limited;
    /// Calls that were forced (see forced).
    uint32_t forced_count;
} rcal_correction_tracking_t;

/// Workspace of the correction: scratch, the diagnostics of the last call, counters.
typedef struct {
    /// Joint count of the robot this data was initialised for.
    uint32_t joint_count;
    /// Solver scratch, meaningless between calls: the task rows of a step. Here rather
    /// than on the stack, so that a correction needs little stack (firmware/README.md).
    rcal_real_t scratch_rows[6][RCAL_MAX_JOINTS];
    /// ... and the lower triangle of their normal matrix J J^T (also here for the stack).
    rcal_real_t scratch_normal[6][6];
    /// Forward kinematics / Jacobian scratch, used for both chains of the calibration.
    rcal_data_t kinematics;
    /// F_nom(q_d) of the last call, the pose the correction matched.
    rcal_transform_t world_T_target;
    /// Steps the last call took, 0..max_iterations.
    uint32_t iterations;
    /// |p_target - p_cal(q_c)| [m] at the q_c the last call returned.
    rcal_real_t position_error;
    /// The rotation angle left at that q_c [rad], in [0, pi]: between the tool axes
    /// (G = 5), the tool rotations (G = 6), the tool rotations with the calibrated
    /// tool's own rotation taken as nominal (G = 3, n >= 6); 0 for G = 3 on n < 6.
    rcal_real_t rotation_error;
    /// Estimate of the smallest singular value of the position task's Jacobian at the
    /// last step [m/rad] (see damping_threshold); 0 when no step was taken.
    rcal_real_t sigma_estimate;
    /// lambda of the position task at the last step [m/rad], 0 when undamped.
    rcal_real_t damping;
    /// The same two for the rotation task (its Jacobian in what the position task
    /// leaves free); 0 without rotation rows.
    rcal_real_t rotation_sigma_estimate;
    rcal_real_t rotation_damping;
    /// The same two for the whole task (see task_damping_threshold).
    rcal_real_t task_sigma_estimate;
    rcal_real_t task_damping;
    /// The never-worse safeguard's share of the last iterate in q_c, 0..1 (1: q_c is the
    /// last iterate; see rcal_correct_joints).
    rcal_real_t blend;
    /// max_i |q_c[i] - q_d[i]| of the last call [rad or m, mixed for mixed chains].
    rcal_real_t max_correction;
    rcal_correction_counters_t counters;
    /// Tracking mode's state (rcal_correct_joints_tracking); unused by
    /// rcal_correct_joints.
    rcal_correction_tracking_t tracking;
} rcal_correction_data_t;

/// Sets config to the defaults documented on each field. Cannot fail by contract.
void rcal_correction_config_init(rcal_correction_config_t* config);

/// Checks config: max_iterations in 1..RCAL_CORRECTION_MAX_ITERATIONS, tolerances
/// finite and >= 0, rotation_weight finite and > 0, the damping thresholds and maxima
/// finite and >= 0, saturation_margin in [0, 0.5], max_step, max_correction_rate and
/// period finite and > 0, and their product > 0. Returns RCAL_OK or RCAL_E_ARG;
/// changes nothing. Reentrant.
rcal_status_t rcal_correction_config_validate(const rcal_correction_config_t* config);

/// Binds data to robot's joint count, clears diagnostics and counters.
/// Requires robot to pass rcal_model_validate. Cannot fail by contract.
void rcal_correction_data_init(rcal_correction_data_t* data, const rcal_model_t* robot);

/// Computes the corrected joint command q_c for the nominal joint target q_d, such
/// that the calibrated chain reaches the nominal chain's pose, F_cal(q_c) = F_nom(q_d),
/// position first. What is matched, per cal->task_dim G and joint count n:
///   G = 6       tool point (primary), tool rotation (secondary);
///   G = 5       tool point (primary), tool z axis (secondary); the rotation about the
///               tool axis, which such data does not see, is left to the chain;
///   G = 3, n >= 6  tool point (primary), tool rotation with the calibrated tool's own
///               rotation taken as nominal (secondary): position data identifies every
///               rotation of the chain but the tool's, so the tool orientation stays
///               where the nominal model puts it up to that unidentified rotation;
///   G = 3, n < 6   tool point alone (minimum-norm steps; the tool orientation moves
///               with the correction).
/// Secondary tasks with fewer free joints than rows (3 + rows > n, e.g. a 5-DOF arm and
/// G = 6) are met in the least-squares sense within what the position task leaves free.
/// q_d and q_c have joint_count entries [rad revolute, m prismatic]; q_c may be q_d
/// (corrected in place).
///
/// Each step is the task-priority damped least-squares step (Chiaverini 1997): the
/// damped minimum-norm position step, plus the damped least-squares rotation step in
/// the null space of the position task, each damped by a smooth function of its own
/// conditioning (config->damping_threshold, max_damping), the position step near a
/// singularity also by the length it would have (config->trust_radius, 0 where it
/// fits). Joint i's correction is a smooth saturation of an unbounded variable into
/// its room, the intersection of |q_c[i] - q_d[i]| <= cal->max_correction[i] and
/// cal->joint_min[i] <= q_c[i] <= cal->joint_max[i] (config->saturation_margin); the
/// step is taken in those variables, so a joint that nears its edge does less and the
/// others take over. Every call takes
/// config->max_iterations steps, fewer only once both tasks are within their
/// tolerances; there is no accept/reject test, no step scaling and no switch between
/// step kinds. So q_c is a continuous function of q_d, including at and near
/// singularities, at the bound and across status changes, and its slope is bounded by
/// the damping.
///
/// Guarantee: F_cal(q_c) is never further from F_nom(q_d) than F_cal(q_d) is in the
/// weighted residual norm |e|^2 = |p_target - p|^2 + rotation_weight^2 sin^2(angle)
/// (the angle of the secondary task; 0 for G = 3 on n < 6): where the last iterate's
/// squared norm is above 0.81 times q_d's, q_c is blended back towards q_d, linearly,
/// all the way at 1 (rcal_correction_data_t.blend); a blend that is still worse than
/// q_d gives q_d itself (the one branch with a jump, counted in counters.fallbacks;
/// met where the last iterate's residual is close to q_d's, so the blend and the jump
/// there are small: firmware/README.md). q_c is
/// always finite, within cal->max_correction of q_d and within the joint limits.
///
/// Returns, with q_c written in the first five cases:
///   RCAL_OK                     both tasks converged (or, under-actuated, the rotation
///                               task reached its least-squares optimum);
///   RCAL_E_ORIENTATION_LIMITED  the position converged, the rotation did not (a
///                               singularity of the rotation task, or its joints at
///                               their bound or limit): rotation_error says how far;
///   RCAL_E_CLAMPED              the position did not converge, and some joint ends in
///                               its saturation margin: the target needs more than the
///                               bound or the joint limits allow;
///   RCAL_E_SINGULAR             the position did not converge, no joint is in its
///                               margin, and some step damped the position task or
///                               the whole task (near a singularity);
///   RCAL_E_NOT_CONVERGED        none of these: max_iterations steps did not reach the
///                               tolerance (q_c normally far closer than q_d);
///   RCAL_E_JOINT_LIMIT          some q_d[i] outside [joint_min[i], joint_max[i]]:
///                               refused, q_c untouched;
///   RCAL_E_NONFINITE            a NaN/Inf in q_d, a value beyond +-1e5 (double) /
///                               +-4000 (float) (or an overflow from absurd prismatic
///                               values): q_c untouched;
///   RCAL_E_ARG                  cal->task_dim is not 3, 5 or 6: q_c untouched.
/// Writes data's scratch, diagnostics and one counter (the returned status's) plus
/// counters.corrections; nothing else.
/// Requires cal to pass rcal_calibration_validate (the slot guarantees it), config to
/// pass rcal_correction_config_validate and data bound to a robot with cal's joint
/// count (asserted).
/// Cost: 1 + k forward kinematics (the first pair shares its sines and cosines) and,
/// per step, one Jacobian and four factorisations of at most 3 x 3, for k <=
/// max_iterations <= RCAL_CORRECTION_MAX_ITERATIONS steps, plus one tool pose when the
/// safeguard blends (README.md has the measured figures). No allocation; reentrant for
/// distinct data.
rcal_status_t rcal_correct_joints(const rcal_calibration_t* cal, const rcal_correction_config_t* config,
                                  rcal_correction_data_t* data, const rcal_real_t* q_d, rcal_real_t* q_c);

/// Tracking mode, for a servo loop that calls it once per period with the current
/// target: rcal_correct_joints' correction, rate limited. With D*[i] the stateless
/// correction of this call (what rcal_correct_joints returns, minus q_d) and D[i] the
/// previous call's (data->tracking.delta; 0 after init or reset), the output is
///   q_c[i] = q_d[i] + D[i] + clamp(D*[i] - D[i], -r, r),  r = max_correction_rate * period,
/// then kept within the bound max_correction[i] of q_d[i] and the joint limits (the
/// one case where the change may exceed r: data->tracking.forced). Where
/// |D*[i] - D[i]| <= r, q_c[i] is the stateless answer exactly. So the correction
/// changes by at most r per call, and a new calibration taking over in the slot
/// (detected by its sequence, rcal_calibration_t.sequence, counted in
/// tracking.calibration_changes) blends in from the old correction at that rate
/// instead of stepping; the first call after init or reset blends in from zero. The
/// status and diagnostics (position_error, ...) are those of the stateless answer the
/// output converges to, not of the rate-limited q_c (which, while it lags, does not
/// carry the never-worse guarantee); tracking.lag says how far behind it is.
/// On RCAL_E_JOINT_LIMIT, RCAL_E_NONFINITE and RCAL_E_ARG, q_c and the tracking state
/// are untouched (the loop decides what to command; the next call continues from the
/// last correction). q_c may be q_d. Requirements and cost as rcal_correct_joints,
/// plus O(joint_count). No allocation; reentrant for distinct data.
rcal_status_t rcal_correct_joints_tracking(const rcal_calibration_t* cal, const rcal_correction_config_t* config,
                                           rcal_correction_data_t* data, const rcal_real_t* q_d,
                                           rcal_real_t* q_c);

/// Forgets the tracking state's last correction: the next rcal_correct_joints_tracking
/// call blends in from a zero correction. Call it when the loop (re)starts after the
/// robot was commanded without correction. Keeps the tracking counters
/// (calibration_changes, rate_limited, forced_count). Cannot fail by contract.
void rcal_correction_tracking_reset(rcal_correction_data_t* data);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_CORRECTION_H */
