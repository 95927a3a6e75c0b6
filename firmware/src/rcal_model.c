/* Rigid transforms and validation of the compiled chain. */
#include "rcal/rcal_model.h"

#include "rcal_internal.h"

void rcal_transform_identity(rcal_transform_t* const t)
{
    RCAL_ASSERT(t != NULL);
    for (int i = 0; i < 9; ++i) {
        t->R[i] = RCAL_REAL_C(0.0);
    }
    t->R[0] = RCAL_REAL_C(1.0);
    t->R[4] = RCAL_REAL_C(1.0);
    t->R[8] = RCAL_REAL_C(1.0);
    t->p[0] = RCAL_REAL_C(0.0);
    t->p[1] = RCAL_REAL_C(0.0);
    t->p[2] = RCAL_REAL_C(0.0);
}

void rcal_transform_mul(const rcal_transform_t* const a, const rcal_transform_t* const b,
                        rcal_transform_t* const out)
{
    RCAL_ASSERT((a != NULL) && (b != NULL) && (out != NULL));
    RCAL_ASSERT((out != a) && (out != b));
    transform_mul(a, b, out);
}

static rcal_status_t check_transform(const rcal_transform_t* const t)
{
    for (int i = 0; i < 9; ++i) {
        if (!real_is_finite(t->R[i])) {
            return RCAL_E_NONFINITE;
        }
    }
    for (int i = 0; i < 3; ++i) {
        if (!real_is_finite(t->p[i])) {
            return RCAL_E_NONFINITE;
        }
    }
    /* Columns orthonormal: every entry of R^T R within tolerance of the identity. */
    for (int c = 0; c < 3; ++c) {
        for (int k = c; k < 3; ++k) {
            const rcal_real_t dot = t->R[c] * t->R[k] + t->R[3 + c] * t->R[3 + k] + t->R[6 + c] * t->R[6 + k];
            const rcal_real_t want = (c == k) ? RCAL_REAL_C(1.0) : RCAL_REAL_C(0.0);
            if (RCAL_FABS(dot - want) > RCAL_ORTHONORMAL_TOL) {
                return RCAL_E_RANGE;
            }
        }
    }
    /* Orthonormal columns have det = +-1; a reflection is no rigid transform. */
    const rcal_real_t det = t->R[0] * (t->R[4] * t->R[8] - t->R[5] * t->R[7]) -
                            t->R[1] * (t->R[3] * t->R[8] - t->R[5] * t->R[6]) +
                            t->R[2] * (t->R[3] * t->R[7] - t->R[4] * t->R[6]);
    if (det < RCAL_REAL_C(0.0)) {
        return RCAL_E_RANGE;
    }
    return RCAL_OK;
}

rcal_status_t rcal_model_validate(const rcal_model_t* const model)
{
    RCAL_ASSERT(model != NULL);
    const uint32_t n = model->joint_count;
    if ((n == 0U) || (n > (uint32_t)RCAL_MAX_JOINTS)) {
        return RCAL_E_ARG;
    }
    for (uint32_t i = 0U; i < n; ++i) {
        if ((model->joint_type[i] != (uint8_t)RCAL_JOINT_REVOLUTE) &&
            (model->joint_type[i] != (uint8_t)RCAL_JOINT_PRISMATIC)) {
            return RCAL_E_ARG;
        }
    }
    rcal_status_t worst = RCAL_OK;
    for (uint32_t i = 0U; i <= n; ++i) {
        const rcal_status_t s = check_transform(&model->link[i]);
        /* Report NaN/Inf before a range failure whichever link comes first. */
        if ((s == RCAL_E_NONFINITE) || ((s != RCAL_OK) && (worst == RCAL_OK))) {
            worst = s;
        }
    }
    return worst;
}
