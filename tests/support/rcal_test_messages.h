/* Calibration messages for the tests, benchmarks and fuzz seeds, encoded by LCM's own
 * generated C encoder (build/gen/c, lcm-gen --c-no-pubsub): the reference the
 * firmware decoder is checked against. No cmocka here, so benchmarks can link it. */
#ifndef RCAL_TEST_MESSAGES_H
#define RCAL_TEST_MESSAGES_H

#include <stdint.h>

#include "rcal/rcal_model.h"
#include "rcal/rcal_params.h"
#include "rcalmsg_calibration_t.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The pre-shared key of the tests, and another one (a "wrong key"). */
void rcal_test_key(rcal_hmac_key_t* key);
void rcal_test_other_key(rcal_hmac_key_t* key);

/* A valid message for nominal/calibrated (same joint count and types): version 1,
 * the given sequence and model hash, fit time 1.8e15 us, G = 6, bounds 0.05 m,
 * 0.1 rad and 0.1 per joint, unused entries zero, auth_tag zero. */
void rcal_test_message_fill(rcalmsg_calibration_t* msg, const rcal_model_t* nominal,
                            const rcal_model_t* calibrated, int64_t sequence, uint64_t model_hash);

/* Encodes msg with lcm-gen's encoder into buf (RCAL_PARAMS_SIZE bytes) and, when key
 * is not NULL, writes the tag with rcal_params_sign. Returns the encoded size, or a
 * negative number if LCM's encoder failed. */
int rcal_test_message_encode(const rcalmsg_calibration_t* msg, const rcal_hmac_key_t* key, uint8_t* buf);

/* A random chain of n joints: random joint types, rotations from random unit
 * quaternions, translations in [-1, 1) m. */
void rcal_test_random_model(rcal_model_t* model, uint64_t* rng, uint32_t n);

/* out = in with every link perturbed by a random rotation of up to max_angle [rad]
 * and a translation of up to max_offset [m] per axis. */
void rcal_test_perturb_model(rcal_model_t* out, const rcal_model_t* in, uint64_t* rng, double max_angle,
                             double max_offset);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_TEST_MESSAGES_H */
