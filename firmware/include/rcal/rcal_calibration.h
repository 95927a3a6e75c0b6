/// The calibration record a controller runs with, and its validation against the
/// controller's own robot.
///
/// A record carries both compiled chains (the nominal one the controller's inverse
/// kinematics uses, and the identified one), the measured task coordinates G, the
/// record's identity (sequence number and the model hash of the robot description it
/// was made for) and the per-joint bound on a correction. The host builds records from
/// calibration files (`rcal compensate`), the LCM link decodes them from messages; both
/// check them with rcal_calibration_validate, the same function rcal_slot_install runs.
/// Nothing here allocates or blocks; everything is reentrant.
#ifndef RCAL_CALIBRATION_H
#define RCAL_CALIBRATION_H

#include <stdint.h>

#include "rcal_config.h"
#include "rcal_model.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Default rcal_calibration_limits_t.max_link_translation_m [m] (25 mm).
#define RCAL_DEFAULT_MAX_LINK_TRANSLATION RCAL_REAL_C(0.025)
/// Default rcal_calibration_limits_t.max_link_rotation_rad [rad] (3 deg).
#define RCAL_DEFAULT_MAX_LINK_ROTATION RCAL_REAL_C(0.05235987755982988)
/// Default per-joint correction bound of revolute joints [rad] (5 deg): the record's
/// max_correction from rcal_calibration_init and the limits' ceiling.
#define RCAL_DEFAULT_MAX_CORRECTION_REVOLUTE RCAL_REAL_C(0.08726646259971647)
/// Default per-joint correction bound of prismatic joints [m] (25 mm).
#define RCAL_DEFAULT_MAX_CORRECTION_PRISMATIC RCAL_REAL_C(0.025)

/// Joint limit rcal_calibration_init gives every joint, +-[rad or m]: the range of joint
/// values the kinematics accepts (1e5 in double builds, 4000 in float builds), i.e. no
/// limit of the robot's own.
#if RCAL_SINGLE_PRECISION
#define RCAL_JOINT_LIMIT_NONE RCAL_REAL_C(4000.0)
#else
#define RCAL_JOINT_LIMIT_NONE RCAL_REAL_C(1e5)
#endif

/// Largest difference of any rotation entry or translation [m] between a record's
/// nominal chain and the controller's that still counts as the same robot: float
/// rounding of the same chain, no more.
#if RCAL_SINGLE_PRECISION
#define RCAL_CHAIN_MATCH_TOL RCAL_REAL_C(1e-5)
#else
#define RCAL_CHAIN_MATCH_TOL RCAL_REAL_C(1e-9)
#endif

/// One calibration. Only the first joint_count entries of max_correction are used.
typedef struct {
    /// The nominal chain: the model the controller's own inverse kinematics is based
    /// on; the pose a nominal joint target q_d promises is F_nominal(q_d).
    rcal_model_t nominal;
    /// The identified (true) chain, same joint count and types as nominal.
    rcal_model_t calibrated;
    /// G, the measured task coordinates the correction matches: 3 (tool point),
    /// 5 (tool point and tool z axis) or 6 (full pose).
    uint32_t task_dim;
    /// Install order: a slot accepts only a record with a larger sequence than the
    /// active one's; 0 is the identity record of rcal_slot_init. 64 bits because
    /// `rcal publish` numbers calibrations by the publish time in us since 1970. No
    /// 64-bit atomics are needed: the slot reads it only inside an acquired record.
    uint64_t sequence;
    /// Model hash of the robot description (host rcal::model_hash, the message's
    /// model_hash bit for bit). Read, like sequence, only inside an acquired record.
    uint64_t model_hash;
    /// Per-joint bound on a correction, |q_c[i] - q_d[i]| <= max_correction[i]
    /// [rad revolute, m prismatic]; finite and > 0.
    rcal_real_t max_correction[RCAL_MAX_JOINTS];
    /// The robot's joint limits [rad revolute, m prismatic]: a corrected command stays
    /// within joint_min[i] <= q_c[i] <= joint_max[i]. Finite, joint_min[i] < joint_max[i].
    rcal_real_t joint_min[RCAL_MAX_JOINTS];
    rcal_real_t joint_max[RCAL_MAX_JOINTS];
} rcal_calibration_t;

/// What a controller accepts: bounds on how far a calibration may move its robot.
typedef struct {
    /// Largest |p| of nominal.link[i]^-1 * calibrated.link[i], any link [m].
    rcal_real_t max_link_translation_m;
    /// Largest rotation angle of nominal.link[i]^-1 * calibrated.link[i] [rad], < pi.
    rcal_real_t max_link_rotation_rad;
    /// Largest max_correction a record may ask for: revolute joints [rad] ...
    rcal_real_t max_correction_revolute;
    /// ... and prismatic joints [m].
    rcal_real_t max_correction_prismatic;
} rcal_calibration_limits_t;

/// Sets limits to the defaults: 25 mm and 3 deg per link, corrections up to 5 deg and
/// 25 mm per joint (the RCAL_DEFAULT_* macros). Cannot fail by contract.
void rcal_calibration_limits_init(rcal_calibration_limits_t* limits);

/// Checks that limits are usable: every field finite and > 0, max_link_rotation_rad < pi.
/// Returns RCAL_OK, or RCAL_E_ARG (changes nothing). No allocation, reentrant.
rcal_status_t rcal_calibration_limits_validate(const rcal_calibration_limits_t* limits);

/// Makes cal the identity calibration of robot: nominal = calibrated = *robot, G = 6,
/// sequence 0, the given model hash, the default correction bound per joint type
/// (RCAL_DEFAULT_MAX_CORRECTION_*) and joint limits +-RCAL_JOINT_LIMIT_NONE. A correction with it returns q_d unchanged.
/// Writes every field of cal. Requires robot to pass rcal_model_validate.
/// Cannot fail by contract. No allocation, reentrant.
void rcal_calibration_init(rcal_calibration_t* cal, const rcal_model_t* robot, uint64_t model_hash);

/// Checks that cal is a calibration the controller of robot (its nominal chain and the
/// model hash of its description) may run under limits; changes nothing. The checks and
/// their status, in this order (the first failure is returned):
///   RCAL_E_MISMATCH   model_hash differs, or either chain's joint count or any joint
///                     type differs from robot's;
///   RCAL_E_NONFINITE  a NaN/Inf in either chain, in max_correction[0..n), joint_min[0..n)
///                     or joint_max[0..n);
///   RCAL_E_RANGE      a rotation of either chain not orthonormal within
///                     RCAL_ORTHONORMAL_TOL, or a reflection;
///   RCAL_E_ARG        task_dim not 3, 5 or 6, a max_correction[i] <= 0, or a
///                     joint_min[i] >= joint_max[i];
///   RCAL_E_MISMATCH   cal->nominal differs from *robot by more than
///                     RCAL_CHAIN_MATCH_TOL in any entry (another nominal model);
///   RCAL_E_BOUNDS     for some link i, D = nominal.link[i]^-1 * calibrated.link[i] moves
///                     more than max_link_translation_m or turns more than
///                     max_link_rotation_rad; or a max_correction[i] above the limit of its
///                     joint type.
/// Returns RCAL_OK when every check passes. The sequence number is not checked here
/// (rcal_slot_install compares it with the active record's).
/// Requires robot to pass rcal_model_validate and limits rcal_calibration_limits_validate.
/// Cost: O(joint_count), about 90 flops per link and one cos; no allocation, reentrant.
rcal_status_t rcal_calibration_validate(const rcal_calibration_t* cal, const rcal_model_t* robot,
                                        uint64_t model_hash, const rcal_calibration_limits_t* limits);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_CALIBRATION_H */
