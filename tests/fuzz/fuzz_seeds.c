/* Writes the fuzzer's seed corpus into DIR: valid calibration messages for the
 * harness's controller (tests/fuzz/fuzz_params.h), encoded by LCM's generated C
 * encoder, and one mutation of each rejection class.
 *   fuzz_seeds DIR */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_params.h"
#include "rcal/rcal.h"
#include "rcal_test_messages.h"
#include "rcal_test_models.h"

static const char* dir;
static int written;

static int put(const char* name, const uint8_t* data, const size_t size)
{
    char path[512];
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    FILE* const f = fopen(path, "wb");
    if (f == NULL || fwrite(data, 1, size, f) != size || fclose(f) != 0) {
        fprintf(stderr, "fuzz_seeds: cannot write %s\n", path);
        return 1;
    }
    ++written;
    return 0;
}

/* Encodes and signs msg as seed name. */
static int put_msg(const char* name, const rcalmsg_calibration_t* msg, const rcal_hmac_key_t* key)
{
    uint8_t buf[RCAL_PARAMS_SIZE];
    if (rcal_test_message_encode(msg, key, buf) != (int)RCAL_PARAMS_SIZE) {
        fprintf(stderr, "fuzz_seeds: LCM's encoder failed for %s\n", name);
        return 1;
    }
    return put(name, buf, sizeof(buf));
}

int main(int argc, char** argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fuzz_seeds DIR\n");
        return 2;
    }
    dir = argv[1];
    rcal_hmac_key_t key;
    rcal_hmac_key_init(&key, (const uint8_t*)FUZZ_KEY, sizeof(FUZZ_KEY) - 1U);
    static rcal_model_t nominal;
    static rcal_model_t calibrated;
    static rcalmsg_calibration_t msg;
    uint64_t rng = 2026;
    int bad = 0;
    const struct {
        const char* name;
        const rcal_test_dh_t* rows;
        uint32_t n;
        int8_t g;
    } robots[] = {{"valid-puma560", rcal_test_puma560, 6, 6},  {"valid-stanford", rcal_test_stanford, 6, 5},
                  {"valid-mixed8", rcal_test_mixed8, 8, 6},    {"valid-planar2r", rcal_test_planar2r, 2, 3},
                  {"valid-prismatic1", rcal_test_stanford + 2, 1, 3}};
    for (size_t r = 0; r < sizeof(robots) / sizeof(robots[0]); ++r) {
        rcal_test_model_from_dh(&nominal, robots[r].rows, robots[r].n, NULL, NULL);
        rcal_test_perturb_model(&calibrated, &nominal, &rng, 0.01, 0.002);
        rcal_test_message_fill(&msg, &nominal, &calibrated, FUZZ_ACTIVE_SEQUENCE + 1 + (int64_t)r, FUZZ_MODEL_HASH);
        msg.task_dim = robots[r].g;
        bad |= put_msg(robots[r].name, &msg, &key);
    }
    /* The puma560 message once more, broken one way at a time. */
    rcal_test_model_from_dh(&nominal, rcal_test_puma560, 6, NULL, NULL);
    rcal_test_perturb_model(&calibrated, &nominal, &rng, 0.01, 0.002);
    rcal_test_message_fill(&msg, &nominal, &calibrated, FUZZ_ACTIVE_SEQUENCE + 7, FUZZ_MODEL_HASH);
    const rcalmsg_calibration_t good = msg;
    uint8_t buf[RCAL_PARAMS_SIZE + 1];
    (void)rcal_test_message_encode(&good, &key, buf);
    buf[RCAL_PARAMS_SIZE] = 0;
    bad |= put("truncated", buf, RCAL_PARAMS_SIZE - 1);
    bad |= put("extended", buf, RCAL_PARAMS_SIZE + 1);
    bad |= put("fingerprint-only", buf, 8);
    buf[500] ^= 0x10;
    bad |= put("bit-flipped", buf, RCAL_PARAMS_SIZE);
    rcal_hmac_key_t other;
    rcal_hmac_key_init(&other, (const uint8_t*)"another key", 11);
    bad |= put_msg("wrong-key", &good, &other);
    msg = good;
    msg.version = 1;
    bad |= put_msg("wrong-version", &msg, &key);
    msg = good;
    msg.sequence = FUZZ_ACTIVE_SEQUENCE;
    bad |= put_msg("replayed", &msg, &key);
    msg = good;
    msg.model_hash ^= 1;
    bad |= put_msg("wrong-robot", &msg, &key);
    msg = good;
    msg.joint_count = 9;
    bad |= put_msg("joint-count-9", &msg, &key);
    msg = good;
    msg.calibrated_link[2][3] = NAN;
    bad |= put_msg("nan-chain", &msg, &key);
    msg = good;
    msg.nominal_link[1][0] *= 1.01;
    bad |= put_msg("not-orthonormal", &msg, &key);
    msg = good;
    msg.max_link_rotation_rad = 0.0;
    bad |= put_msg("zero-bound", &msg, &key);
    printf("fuzz_seeds: %d seeds in %s\n", written, dir);
    return bad;
}
