/// The compiled chain: the constant description every calibration compiles to.
///
/// A serial chain of n = joint_count joints (1..RCAL_MAX_JOINTS). Joint i moves its
/// own frame J_i about (revolute, q in rad) or along (prismatic, q in m) its local z
/// axis. Between the joints sit n+1 constant rigid transforms:
///
///   world_T_tool(q) = link[0] * M_1(q_1) * link[1] * M_2(q_2) * ... * M_n(q_n) * link[n]
///
/// with M_i = Rz(q_i) (revolute) or Tz(q_i) (prismatic); link[0] is the measurement
/// frame (world) to joint 1's frame, link[n] joint n's moved frame to the tool frame.
/// A model is built by the host (or decoded from a message), checked once with
/// rcal_model_validate, and then only ever passed as const.
#ifndef RCAL_MODEL_H
#define RCAL_MODEL_H

#include <stdint.h>

#include "rcal_config.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// A rigid transform a_T_b: R is a_R_b in row-major order (R[3*r + c]), p is b's
/// origin in frame a [m]. A point maps as p_a = R * p_b + p.
typedef struct {
    rcal_real_t R[9];
    rcal_real_t p[3];
} rcal_transform_t;

/// Joint types, the values of rcal_model_t.joint_type[].
enum {
    RCAL_JOINT_REVOLUTE = 0,  ///< rotation q [rad] about the joint frame's z axis
    RCAL_JOINT_PRISMATIC = 1  ///< translation q [m] along the joint frame's z axis
};

/// The compiled chain (see the file comment). Only the first joint_count entries of
/// joint_type and the first joint_count + 1 entries of link are meaningful.
typedef struct {
    uint32_t joint_count;
    uint8_t joint_type[RCAL_MAX_JOINTS];
    rcal_transform_t link[RCAL_MAX_JOINTS + 1];
} rcal_model_t;

/// Largest deviation of R^T R from the identity (any entry) that validation accepts.
#if RCAL_SINGLE_PRECISION
#define RCAL_ORTHONORMAL_TOL RCAL_REAL_C(1e-5)
#else
#define RCAL_ORTHONORMAL_TOL RCAL_REAL_C(1e-9)
#endif

/// Checks that model is a usable compiled chain; changes nothing.
/// Returns RCAL_OK; RCAL_E_ARG if joint_count is 0 or above RCAL_MAX_JOINTS or a
/// joint type is unknown; RCAL_E_NONFINITE if any used number is NaN/Inf;
/// RCAL_E_RANGE if a rotation is not orthonormal within RCAL_ORTHONORMAL_TOL or has
/// determinant -1. The first failure found (in that order) is returned.
/// O(joint_count), no allocation, reentrant.
rcal_status_t rcal_model_validate(const rcal_model_t* model);

/// Sets t to the identity transform. Cannot fail by contract.
void rcal_transform_identity(rcal_transform_t* t);

/// out = a * b (out may alias neither a nor b). Cannot fail by contract. 36 mul + 27 add.
void rcal_transform_mul(const rcal_transform_t* a, const rcal_transform_t* b, rcal_transform_t* out);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_MODEL_H */
