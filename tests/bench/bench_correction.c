/* Benchmark of the joint correction on the host: ns per correction of a 6-DOF arm
 * (PUMA 560, G = 6) with exactly 1, 2 and 3 steps and with the defaults, in the
 * build's real type.
 *   bench_correction             timing: best of 7 trials
 *   bench_correction --count N   run N corrections of exactly 2 steps (for callgrind) */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_common.h"
#include "rcal/rcal_correction.h"
#include "rcal_test_models.h"

#define CONFIGS 1024
#define TRIALS 7
#define PI 3.14159265358979323846

static rcal_real_t configs[CONFIGS][6];
static volatile rcal_real_t sink;

static void build(rcal_calibration_t* cal)
{
    static rcal_test_chain_t nominal;
    static rcal_test_chain_t truth;
    rcal_test_chain_from_dh(&nominal, rcal_test_puma560, 6, NULL, NULL);
    uint64_t rng = 5;
    /* Link errors of 0.2 mm and 0.2 mrad per axis: about 1-2 mm at the tool. */
    rcal_test_chain_perturb(&nominal, &rng, 2e-4, 2e-4, &truth);
    rcal_model_t robot;
    rcal_test_model_from_chain(&robot, &nominal);
    const uint64_t hash = 0U;
    rcal_calibration_init(cal, &robot, hash);
    rcal_test_model_from_chain(&cal->calibrated, &truth);
    /* Non-singular configurations: those where the first step is not damped (a damped
     * whole task adds a second factorisation of both blocks). */
    static rcal_correction_data_t probe;
    rcal_correction_data_init(&probe, &robot);
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    int k = 0;
    while (k < CONFIGS) {
        rcal_real_t q[6];
        for (int i = 0; i < 6; ++i) {
            q[i] = (rcal_real_t)rcal_test_uniform(&rng, -PI, PI);
        }
        rcal_real_t qc[6];
        config.max_iterations = 1U;
        (void)rcal_correct_joints(cal, &config, &probe, q, qc);
        const int clear = (probe.damping == RCAL_REAL_C(0.0)) && (probe.rotation_damping == RCAL_REAL_C(0.0)) &&
                          (probe.task_damping == RCAL_REAL_C(0.0));
        config.max_iterations = 3U;
        if (!clear || (rcal_correct_joints(cal, &config, &probe, q, qc) != RCAL_OK)) {
            continue;
        }
        memcpy(configs[k], q, sizeof(q));
        ++k;
    }
}

static double time_calls(const rcal_calibration_t* cal, const rcal_correction_config_t* config,
                         rcal_correction_data_t* data, const long calls, double* mean_steps)
{
    double best = 1e300;
    long steps = 0;
    for (int t = 0; t < TRIALS; ++t) {
        steps = 0;
        const double start = bench_now_ns();
        for (long k = 0; k < calls; ++k) {
            rcal_real_t qc[6];
            (void)rcal_correct_joints(cal, config, data, configs[k % CONFIGS], qc);
            sink = qc[0];
            steps += data->iterations;
        }
        const double ns = (bench_now_ns() - start) / (double)calls;
        best = ns < best ? ns : best;
    }
    *mean_steps = (double)steps / (double)calls;
    return best;
}

int main(int argc, char** argv)
{
    static rcal_calibration_t cal;
    static rcal_correction_data_t data;
    build(&cal);
    rcal_correction_data_init(&data, &cal.nominal);
    rcal_correction_config_t fixed;
    rcal_correction_config_init(&fixed);
    fixed.position_tolerance = RCAL_REAL_C(0.0); /* never met: exactly max_iterations steps */
    fixed.rotation_tolerance = RCAL_REAL_C(0.0);
    if (argc == 3 && strcmp(argv[1], "--count") == 0) {
        const long n = atol(argv[2]);
        fixed.max_iterations = 2U;
        for (long k = 0; k < n; ++k) {
            rcal_real_t qc[6];
            (void)rcal_correct_joints(&cal, &fixed, &data, configs[k % CONFIGS], qc);
            sink = qc[0];
        }
        return 0;
    }
    const char* type = RCAL_SINGLE_PRECISION ? "float " : "double";
    const long calls = 400000;
    double steps = 0.0;
    printf("correction %s 6-DOF G=6:", type);
    for (uint32_t it = 1U; it <= 3U; ++it) {
        fixed.max_iterations = it;
        const double ns = time_calls(&cal, &fixed, &data, calls, &steps);
        printf(" %u step%s %6.1f ns%s", it, it == 1U ? "" : "s", ns, it < 3U ? "," : "");
    }
    printf("\n");
    rcal_correction_config_t defaults;
    rcal_correction_config_init(&defaults);
    const double ns = time_calls(&cal, &defaults, &data, calls, &steps);
    printf("correction %s 6-DOF G=6: defaults (max %u steps, tolerance %.0e m) %6.1f ns, %.2f steps on average;"
           " worst case %d steps (RCAL_CORRECTION_MAX_ITERATIONS)\n",
           type, defaults.max_iterations, (double)defaults.position_tolerance, ns, steps,
           RCAL_CORRECTION_MAX_ITERATIONS);
    return 0;
}
