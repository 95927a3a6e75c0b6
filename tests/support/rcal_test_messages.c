#include "rcal_test_messages.h"

#include <math.h>
#include <string.h>

#include "rcal_test_models.h"

static const uint8_t kTestKey[] = "rcal test key: 32 bytes or more!";
static const uint8_t kOtherKey[] = "rcal test key: 32 bytes or more?";

void rcal_test_key(rcal_hmac_key_t* const key)
{
    rcal_hmac_key_init(key, kTestKey, sizeof(kTestKey) - 1U);
}

void rcal_test_other_key(rcal_hmac_key_t* const key)
{
    rcal_hmac_key_init(key, kOtherKey, sizeof(kOtherKey) - 1U);
}

static void put_chain(double link[9][12], const rcal_model_t* const m)
{
    for (uint32_t i = 0U; i <= m->joint_count; ++i) {
        for (int k = 0; k < 9; ++k) {
            link[i][k] = (double)m->link[i].R[k];
        }
        for (int k = 0; k < 3; ++k) {
            link[i][9 + k] = (double)m->link[i].p[k];
        }
    }
}

void rcal_test_message_fill(rcalmsg_calibration_t* const msg, const rcal_model_t* const nominal,
                            const rcal_model_t* const calibrated, const int64_t sequence, const uint64_t model_hash)
{
    memset(msg, 0, sizeof(*msg));
    msg->version = RCAL_PARAMS_VERSION;
    msg->utime = INT64_C(1800000000000000);
    msg->sequence = sequence;
    memcpy(&msg->model_hash, &model_hash, sizeof(model_hash));
    msg->joint_count = (int8_t)nominal->joint_count;
    for (uint32_t i = 0U; i < nominal->joint_count; ++i) {
        msg->joint_type[i] = (int8_t)nominal->joint_type[i];
        msg->max_correction[i] = 0.1;
        msg->joint_min[i] = -3.0;
        msg->joint_max[i] = 2.5;
    }
    msg->task_dim = 6;
    put_chain(msg->nominal_link, nominal);
    put_chain(msg->calibrated_link, calibrated);
    msg->max_link_translation_m = 0.05;
    msg->max_link_rotation_rad = 0.1;
}

int rcal_test_message_encode(const rcalmsg_calibration_t* const msg, const rcal_hmac_key_t* const key,
                             uint8_t* const buf)
{
    const int size = rcalmsg_calibration_t_encode(buf, 0, (int)RCAL_PARAMS_SIZE, msg);
    if ((size == (int)RCAL_PARAMS_SIZE) && (key != NULL) &&
        (rcal_params_sign(key, buf, RCAL_PARAMS_SIZE) != RCAL_OK)) {
        return -1;
    }
    return size;
}

/* R of the unit quaternion (w, x, y, z), row-major. */
static void quat_to_rot(const double q[4], rcal_real_t R[9])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                         2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                         2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    for (int k = 0; k < 9; ++k) {
        R[k] = (rcal_real_t)r[k];
    }
}

static void random_unit_quat(uint64_t* const rng, double q[4], const double max_angle)
{
    double axis[3];
    double norm = 0.0;
    do {
        for (int k = 0; k < 3; ++k) {
            axis[k] = rcal_test_uniform(rng, -1.0, 1.0);
        }
        norm = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    } while (norm < 1e-3 || norm > 1.0);
    const double angle = rcal_test_uniform(rng, -max_angle, max_angle);
    q[0] = cos(angle / 2);
    for (int k = 0; k < 3; ++k) {
        q[k + 1] = sin(angle / 2) * axis[k] / norm;
    }
}

void rcal_test_random_model(rcal_model_t* const model, uint64_t* const rng, const uint32_t n)
{
    memset(model, 0, sizeof(*model));
    model->joint_count = n;
    for (uint32_t i = 0U; i < n; ++i) {
        model->joint_type[i] = rcal_test_uniform(rng, 0.0, 1.0) < 0.7 ? RCAL_JOINT_REVOLUTE : RCAL_JOINT_PRISMATIC;
    }
    for (uint32_t i = 0U; i <= n; ++i) {
        double q[4];
        random_unit_quat(rng, q, 3.14159265358979323846);
        quat_to_rot(q, model->link[i].R);
        for (int k = 0; k < 3; ++k) {
            model->link[i].p[k] = (rcal_real_t)rcal_test_uniform(rng, -1.0, 1.0);
        }
    }
}

void rcal_test_perturb_model(rcal_model_t* const out, const rcal_model_t* const in, uint64_t* const rng,
                             const double max_angle, const double max_offset)
{
    *out = *in;
    for (uint32_t i = 0U; i <= in->joint_count; ++i) {
        double q[4];
        random_unit_quat(rng, q, max_angle);
        rcal_transform_t d;
        quat_to_rot(q, d.R);
        for (int k = 0; k < 3; ++k) {
            d.p[k] = (rcal_real_t)rcal_test_uniform(rng, -max_offset, max_offset);
        }
        rcal_transform_mul(&in->link[i], &d, &out->link[i]);
    }
}
