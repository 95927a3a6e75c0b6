/* Benchmark of calibration message handling on the host: us per decode + verify of a
 * 6-DOF (PUMA 560) calibration message, per HMAC alone, per rejected forgery, and per
 * accepted message through the controller's whole receive path (rcal_link_receive:
 * decode + verify + convert + install into the slot), in the build's real type. Best
 * of 7 trials.
 *   bench_params             timing
 *   bench_params --count N   run N decode + verify calls only (for callgrind) */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rcal/rcal.h"
#include "rcal_test_messages.h"
#include "rcal_test_models.h"

#define TRIALS 7
#define CALLS 2000

static uint8_t msg[RCAL_PARAMS_SIZE];
static uint8_t forged[RCAL_PARAMS_SIZE];
/* Messages of sequence 1..CALLS, alternating two calibrations, for the receive path. */
static uint8_t batch[CALLS][RCAL_PARAMS_SIZE];
static rcal_slot_t slot;
static rcal_link_t link;
static rcal_model_t robot;
static const uint64_t robot_hash = 42U;
static rcal_params_t out;
static volatile int64_t sink;

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

/* 0 decode + verify, 1 sign (one HMAC over the message), 2 verify of a forgery,
 * 3 receive (verify, convert, install) of a new calibration. */
static double best_us(const rcal_hmac_key_t* key, const int what)
{
    double best = 1e30;
    for (int t = 0; t < TRIALS; ++t) {
        if (what == 3) {
            (void)rcal_slot_init(&slot, &robot, robot_hash, NULL);
            rcal_link_init(&link, &slot, key, NULL, NULL);
        }
        const double start = now_us();
        for (int k = 0; k < CALLS; ++k) {
            rcal_status_t s;
            if (what == 0) {
                s = rcal_params_verify(key, UINT64_C(42), 0, msg, sizeof(msg), &out);
                sink = (int64_t)out.calibration.sequence;
            } else if (what == 3) {
                s = rcal_link_receive(&link, batch[k], RCAL_PARAMS_SIZE);
            } else if (what == 1) {
                s = rcal_params_sign(key, forged, sizeof(forged));
            } else {
                s = rcal_params_verify(key, UINT64_C(42), 0, forged, sizeof(forged), &out);
            }
            sink += s;
        }
        const double us = (now_us() - start) / CALLS;
        if ((what == 3) && (link.counters.accepted != CALLS)) {
            fprintf(stderr, "bench_params: the receive path accepted %u of %d messages\n", link.counters.accepted,
                    CALLS);
            exit(1);
        }
        best = us < best ? us : best;
    }
    return best;
}

int main(int argc, char** argv)
{
    static rcal_model_t nominal;
    static rcal_model_t calibrated;
    static rcalmsg_calibration_t m;
    rcal_hmac_key_t key;
    rcal_test_key(&key);
    rcal_test_model_from_dh(&nominal, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = 1;
    rcal_test_perturb_model(&calibrated, &nominal, &rng, 0.01, 0.002);
    rcal_test_message_fill(&m, &nominal, &calibrated, 1, UINT64_C(42));
    if (rcal_test_message_encode(&m, &key, msg) != (int)RCAL_PARAMS_SIZE ||
        rcal_params_verify(&key, UINT64_C(42), 0, msg, sizeof(msg), &out) != RCAL_OK) {
        fprintf(stderr, "bench_params: the sample message does not verify\n");
        return 1;
    }
    if (argc == 3 && strcmp(argv[1], "--count") == 0) {
        const long n = atol(argv[2]);
        for (long k = 0; k < n; ++k) {
            sink += rcal_params_verify(&key, UINT64_C(42), 0, msg, sizeof(msg), &out);
        }
        return 0;
    }
    for (size_t i = 0; i < sizeof(msg); ++i) {
        forged[i] = msg[i];
    }
    const double sign = best_us(&key, 1);
    forged[RCAL_PARAMS_TAG_OFFSET + 5] ^= 1U; /* after signing: a forged tag */
    const double verify = best_us(&key, 0);
    const double reject = best_us(&key, 2);
    static rcal_model_t other;
    rcal_test_perturb_model(&other, &nominal, &rng, 0.01, 0.002);
    robot = nominal;
    for (int k = 0; k < CALLS; ++k) {
        rcal_test_message_fill(&m, &nominal, (k & 1) ? &other : &calibrated, k + 1, UINT64_C(42));
        (void)rcal_test_message_encode(&m, &key, batch[k]);
    }
    const double receive = best_us(&key, 3);
    printf("params %s 6-DOF: decode+verify %6.2f us, HMAC of %u bytes %6.2f us, forgery rejected in %6.2f us\n",
           RCAL_SINGLE_PRECISION ? "float " : "double", verify, RCAL_PARAMS_SIZE, sign, reject);
    printf("params %s 6-DOF: decode+verify+convert+install (rcal_link_receive) %6.2f us (target <= 20)\n",
           RCAL_SINGLE_PRECISION ? "float " : "double", receive);
    return 0;
}
