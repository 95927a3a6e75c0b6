/* The calibration record: defaults and validation against the controller's robot. */
#include "rcal/rcal_calibration.h"

#include "rcal_internal.h"

#define PI_REAL RCAL_REAL_C(3.14159265358979323846)

void rcal_calibration_limits_init(rcal_calibration_limits_t* const limits)
{
    RCAL_ASSERT(limits != NULL);
    limits->max_link_translation_m = RCAL_DEFAULT_MAX_LINK_TRANSLATION;
    limits->max_link_rotation_rad = RCAL_DEFAULT_MAX_LINK_ROTATION;
    limits->max_correction_revolute = RCAL_DEFAULT_MAX_CORRECTION_REVOLUTE;
    limits->max_correction_prismatic = RCAL_DEFAULT_MAX_CORRECTION_PRISMATIC;
}

static int positive_finite(const rcal_real_t x)
{
    return real_is_finite(x) && (x > RCAL_REAL_C(0.0));
}

rcal_status_t rcal_calibration_limits_validate(const rcal_calibration_limits_t* const limits)
{
    RCAL_ASSERT(limits != NULL);
    if (!positive_finite(limits->max_link_translation_m) || !positive_finite(limits->max_link_rotation_rad) ||
        !(limits->max_link_rotation_rad < PI_REAL) || !positive_finite(limits->max_correction_revolute) ||
        !positive_finite(limits->max_correction_prismatic)) {
        return RCAL_E_ARG;
    }
    return RCAL_OK;
}

static rcal_real_t default_bound(const uint8_t type)
{
    return (type == (uint8_t)RCAL_JOINT_REVOLUTE) ? RCAL_DEFAULT_MAX_CORRECTION_REVOLUTE
                                                  : RCAL_DEFAULT_MAX_CORRECTION_PRISMATIC;
}

void rcal_calibration_init(rcal_calibration_t* const cal, const rcal_model_t* const robot,
                           const uint64_t model_hash)
{
    RCAL_ASSERT((cal != NULL) && (robot != NULL));
    RCAL_ASSERT((robot->joint_count >= 1U) && (robot->joint_count <= (uint32_t)RCAL_MAX_JOINTS));
    cal->nominal = *robot;
    cal->calibrated = *robot;
    cal->task_dim = 6U;
    cal->sequence = 0U;
    cal->model_hash = model_hash;
    for (uint32_t i = 0U; i < (uint32_t)RCAL_MAX_JOINTS; ++i) {
        const int used = i < robot->joint_count;
        cal->max_correction[i] = used ? default_bound(robot->joint_type[i]) : RCAL_REAL_C(0.0);
        cal->joint_min[i] = used ? -RCAL_JOINT_LIMIT_NONE : RCAL_REAL_C(0.0);
        cal->joint_max[i] = used ? RCAL_JOINT_LIMIT_NONE : RCAL_REAL_C(0.0);
    }
}

static int same_joints(const rcal_model_t* const a, const rcal_model_t* const b)
{
    if (a->joint_count != b->joint_count) {
        return 0;
    }
    for (uint32_t i = 0U; i < a->joint_count; ++i) {
        if (a->joint_type[i] != b->joint_type[i]) {
            return 0;
        }
    }
    return 1;
}

static int same_chain(const rcal_model_t* const a, const rcal_model_t* const b)
{
    for (uint32_t i = 0U; i <= a->joint_count; ++i) {
        for (int k = 0; k < 9; ++k) {
            if (RCAL_FABS(a->link[i].R[k] - b->link[i].R[k]) > RCAL_CHAIN_MATCH_TOL) {
                return 0;
            }
        }
        for (int k = 0; k < 3; ++k) {
            if (RCAL_FABS(a->link[i].p[k] - b->link[i].p[k]) > RCAL_CHAIN_MATCH_TOL) {
                return 0;
            }
        }
    }
    return 1;
}

rcal_status_t rcal_calibration_validate(const rcal_calibration_t* const cal, const rcal_model_t* const robot,
                                        const uint64_t model_hash, const rcal_calibration_limits_t* const limits)
{
    RCAL_ASSERT((cal != NULL) && (robot != NULL) && (limits != NULL));
    RCAL_ASSERT((robot->joint_count >= 1U) && (robot->joint_count <= (uint32_t)RCAL_MAX_JOINTS));
    if ((cal->model_hash != model_hash) ||
        !same_joints(&cal->nominal, robot) || !same_joints(&cal->calibrated, robot)) {
        return RCAL_E_MISMATCH;
    }
    const uint32_t n = robot->joint_count;
    for (uint32_t i = 0U; i < n; ++i) {
        if (!real_is_finite(cal->max_correction[i]) || !real_is_finite(cal->joint_min[i]) ||
            !real_is_finite(cal->joint_max[i])) {
            return RCAL_E_NONFINITE;
        }
    }
    const rcal_status_t s_nom = rcal_model_validate(&cal->nominal);
    const rcal_status_t s_cal = rcal_model_validate(&cal->calibrated);
    if ((s_nom == RCAL_E_NONFINITE) || (s_cal == RCAL_E_NONFINITE)) {
        return RCAL_E_NONFINITE;
    }
    if ((s_nom != RCAL_OK) || (s_cal != RCAL_OK)) {
        return RCAL_E_RANGE;
    }
    if ((cal->task_dim != 3U) && (cal->task_dim != 5U) && (cal->task_dim != 6U)) {
        return RCAL_E_ARG;
    }
    for (uint32_t i = 0U; i < n; ++i) {
        if (!(cal->max_correction[i] > RCAL_REAL_C(0.0)) || !(cal->joint_min[i] < cal->joint_max[i])) {
            return RCAL_E_ARG;
        }
    }
    if (!same_chain(&cal->nominal, robot)) {
        return RCAL_E_MISMATCH;
    }
    if (!chain_within(&cal->nominal, &cal->calibrated, limits->max_link_translation_m, limits->max_link_rotation_rad)) {
        return RCAL_E_BOUNDS;
    }
    for (uint32_t i = 0U; i < n; ++i) {
        const rcal_real_t ceiling = (robot->joint_type[i] == (uint8_t)RCAL_JOINT_REVOLUTE)
                                        ? limits->max_correction_revolute
                                        : limits->max_correction_prismatic;
        if (cal->max_correction[i] > ceiling) {
            return RCAL_E_BOUNDS;
        }
    }
    return RCAL_OK;
}
