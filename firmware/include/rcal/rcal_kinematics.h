/// Forward kinematics, the geometric Jacobian and pose differences of a compiled chain.
///
/// Model/workspace split: the rcal_model_t is const; an rcal_data_t is caller-owned
/// scratch bound to one model by rcal_data_init. Several data objects per model are
/// normal (one per thread). Nothing here allocates, recurses or blocks; every loop is
/// bounded by RCAL_MAX_JOINTS; all functions are reentrant for distinct data.
#ifndef RCAL_KINEMATICS_H
#define RCAL_KINEMATICS_H

#include <stdbool.h>
#include <stdint.h>

#include "rcal_config.h"
#include "rcal_model.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Row stride of rcal_data_t.world_J_tool: element (row r, joint c) is
/// world_J_tool[r * RCAL_JACOBIAN_STRIDE + c].
#define RCAL_JACOBIAN_STRIDE RCAL_MAX_JOINTS

/// Workspace of the kinematics algorithms.
typedef struct {
    /// Joint count of the model this data was initialised for.
    uint32_t joint_count;
    /// world_T_joint[i]: frame of joint i+1 after its motion (its z axis is the joint
    /// axis); first joint_count entries valid after rcal_compute_fk.
    rcal_transform_t world_T_joint[RCAL_MAX_JOINTS];
    /// The tool frame in the world (measurement) frame.
    rcal_transform_t world_T_tool;
    /// Geometric Jacobian, 6 x joint_count, row-major with stride RCAL_JACOBIAN_STRIDE:
    /// rows 0-2 the tool point's linear velocity [m/s], rows 3-5 the tool's angular
    /// velocity [rad/s], both in the world frame, per unit joint rate.
    rcal_real_t world_J_tool[6 * RCAL_JACOBIAN_STRIDE];
    /// The joint values of the last forward kinematics and their sines and cosines
    /// (first joint_count entries; computed for every joint, prismatic ones too), the
    /// starting point of the correction's incremental forward kinematics.
    rcal_real_t q[RCAL_MAX_JOINTS];
    rcal_real_t sin_q[RCAL_MAX_JOINTS];
    rcal_real_t cos_q[RCAL_MAX_JOINTS];
    bool fk_valid;        ///< world_T_tool, q, sin_q, cos_q hold the last q
    bool frames_valid;    ///< world_T_joint holds it too (not after the correction's tool-only steps)
    bool jacobian_valid;  ///< world_J_tool holds the last q
} rcal_data_t;

/// Binds data to model: records its joint count and clears the stage flags.
/// Requires model to pass rcal_model_validate. Cannot fail by contract.
void rcal_data_init(rcal_data_t* data, const rcal_model_t* model);

/// Computes every joint frame and the tool pose for joint positions q.
/// q has model->joint_count entries [rad revolute, m prismatic].
/// Writes data->world_T_joint[0..joint_count), data->world_T_tool, q, sin_q, cos_q,
/// sets fk_valid and frames_valid and clears jacobian_valid; nothing else.
/// Requires rcal_data_init(data, model) with this same model.
/// Returns RCAL_OK, or RCAL_E_NONFINITE if any q[i] is NaN/Inf or
/// beyond +-1e5 (double) / +-4000 (float builds) (data unchanged).
/// Cost: one sin/cos pair per revolute joint and 63 flops per link transform, about
/// 500 flops for 6 joints; no allocation.
rcal_status_t rcal_compute_fk(const rcal_model_t* model, rcal_data_t* data, const rcal_real_t* q);

/// Computes forward kinematics (as rcal_compute_fk) and the geometric Jacobian at
/// the tool point, world frame, for joint positions q (model->joint_count entries).
/// Writes everything rcal_compute_fk writes plus columns 0..joint_count-1 of
/// data->world_J_tool; sets fk_valid, frames_valid and jacobian_valid.
/// Returns RCAL_OK, or RCAL_E_NONFINITE if any q[i] is NaN/Inf or
/// beyond +-1e5 (double) / +-4000 (float builds) (data unchanged).
/// Cost: rcal_compute_fk plus 9 flops per joint; no allocation.
rcal_status_t rcal_compute_jacobian(const rcal_model_t* model, rcal_data_t* data, const rcal_real_t* q);

/// The tool pose of the last rcal_compute_fk / rcal_compute_jacobian (asserts fk_valid).
const rcal_transform_t* rcal_get_tool_pose(const rcal_data_t* data);

/// Pose difference target - current, both in the world frame, for G = 6:
/// e[0..2] = p_target - p_current [m]; e[3..5] = rotation vector w [rad] with
/// R_target = exp([w]x) R_current (world frame; |w| <= pi, exact, not linearised).
/// Cannot fail by contract (rotations assumed orthonormal). About 60 flops, atan2 + sqrt.
void rcal_pose_diff(const rcal_transform_t* target, const rcal_transform_t* current, rcal_real_t e[6]);

/// Tool-axis difference target - current for G = 5 (a point and the tool z axis):
/// e[0..2] = p_target - p_current [m]; e[3..5] = the smallest rotation vector [rad]
/// taking current's z axis onto target's (perpendicular to both; its component about
/// the tool axis, which G = 5 does not see, is zero). Antiparallel axes give a turn of
/// pi about current's x axis. Cannot fail by contract.
void rcal_axis_diff(const rcal_transform_t* target, const rcal_transform_t* current, rcal_real_t e[6]);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_KINEMATICS_H */
