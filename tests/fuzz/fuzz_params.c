/* libFuzzer harness for the calibration message decoder and verifier. Besides the
 * sanitizers' findings (out-of-bounds reads, undefined behaviour), it checks the
 * contract of rcal_params_verify: a documented status; on failure the output
 * untouched; on success a record that passes every check and decodes the same
 * again. `make fuzz` runs it under libFuzzer; `make test` replays tests/data/fuzz/
 * through this same entry point (test_fuzz_replay.c). */
#include "fuzz_params.h"

#include <stdlib.h>
#include <string.h>

#include "rcal/rcal.h"

static void check(const int ok)
{
    if (!ok) {
        abort();
    }
}

static int documented(const rcal_status_t s)
{
    return (s == RCAL_OK) || (s == RCAL_E_MSG_FORMAT) || (s == RCAL_E_MSG_VERSION) || (s == RCAL_E_MSG_AUTH) ||
           (s == RCAL_E_STALE) || (s == RCAL_E_MISMATCH) || (s == RCAL_E_ARG) || (s == RCAL_E_NONFINITE) ||
           (s == RCAL_E_RANGE);
}

static void verify_one(const rcal_hmac_key_t* key, const uint8_t* msg, const size_t size, const int signed_here)
{
    static rcal_params_t out;
    static rcal_params_t before;
    static rcal_params_t again;
    memset(&out, 0x5A, sizeof(out));
    memcpy(&before, &out, sizeof(out));
    const rcal_status_t s = rcal_params_verify(key, FUZZ_MODEL_HASH, FUZZ_ACTIVE_SEQUENCE, msg, size, &out);
    check(documented(s));
    if (s != RCAL_OK) {
        check(memcmp(&out, &before, sizeof(out)) == 0);
        check(!signed_here || (s != RCAL_E_MSG_AUTH));
        return;
    }
    check(size == RCAL_PARAMS_SIZE);
    const rcal_calibration_t* const cal = &out.calibration;
    const uint64_t sequence = cal->sequence;
    check((sequence > (uint64_t)FUZZ_ACTIVE_SEQUENCE) && (sequence <= (uint64_t)INT64_MAX));
    check(cal->model_hash == FUZZ_MODEL_HASH);
    check((cal->task_dim == 3U) || (cal->task_dim == 5U) || (cal->task_dim == 6U));
    check(cal->nominal.joint_count == cal->calibrated.joint_count);
    check(memcmp(cal->nominal.joint_type, cal->calibrated.joint_type, sizeof(cal->nominal.joint_type)) == 0);
    check((out.max_link_translation_m > 0) && (out.max_link_rotation_rad > 0));
    for (uint32_t i = 0; i < RCAL_MAX_JOINTS; ++i) {
        check((i < cal->nominal.joint_count) ? (cal->max_correction[i] > 0) : (cal->max_correction[i] == 0));
    }
    /* The chains are the record's to check, once, at install: a record that passes
     * the controller's validation (here against its own nominal chain, when that is
     * one) has two valid chains; any other is refused with a documented status. */
    if (rcal_model_validate(&cal->nominal) == RCAL_OK) {
        static rcal_calibration_t record;
        rcal_calibration_limits_t limits;
        rcal_calibration_limits_init(&limits);
        check(rcal_params_to_calibration(&out, &limits, &record) == RCAL_OK);
        const rcal_status_t v = rcal_calibration_validate(&record, &cal->nominal, cal->model_hash, &limits);
        check((v == RCAL_OK) || (v == RCAL_E_NONFINITE) || (v == RCAL_E_RANGE) || (v == RCAL_E_ARG) ||
              (v == RCAL_E_BOUNDS));
        check((v != RCAL_OK) || (rcal_model_validate(&cal->calibrated) == RCAL_OK));
    }
    memset(&again, 0, sizeof(again));
    check(rcal_params_verify(key, FUZZ_MODEL_HASH, FUZZ_ACTIVE_SEQUENCE, msg, size, &again) == RCAL_OK);
    check(memcmp(&out, &again, sizeof(out)) == 0);
    /* The same message is a replay for the controller that took it. */
    check(rcal_params_verify(key, FUZZ_MODEL_HASH, (int64_t)sequence, msg, size, &again) == RCAL_E_STALE);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static rcal_hmac_key_t key;
    static int ready = 0;
    if (!ready) {
        rcal_hmac_key_init(&key, (const uint8_t*)FUZZ_KEY, sizeof(FUZZ_KEY) - 1U);
        ready = 1;
    }
    verify_one(&key, data, size, 0);
    if (size == RCAL_PARAMS_SIZE) {
        static uint8_t copy[RCAL_PARAMS_SIZE];
        memcpy(copy, data, size);
        check(rcal_params_sign(&key, copy, size) == RCAL_OK);
        verify_one(&key, copy, size, 1);
    }
    return 0;
}
