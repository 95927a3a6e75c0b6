/* Benchmark of the firmware kinematics core on the host: ns per FK and per FK +
 * Jacobian for a 6-DOF arm (PUMA 560), in the build's real type, and the flop count.
 *   bench_kinematics             timing: best and median of 7 trials
 *   bench_kinematics --count N   run N FK+Jacobian calls only (for callgrind) */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_common.h"
#include "rcal/rcal.h"
#include "rcal_test_models.h"

#define CONFIGS 1024
#define TRIALS 7

static rcal_real_t configs[CONFIGS][6];
static volatile rcal_real_t sink;

/* Flops of this implementation (see rcal_kinematics.c): one 63-flop transform product
 * per joint after the first plus the tool, 18 per revolute joint motion, 3 per
 * prismatic one; the Jacobian adds 12 per revolute column. */
static void flops(const rcal_model_t* m, long* fk, long* jac)
{
    long f = 63L * (long)m->joint_count;
    long j = 0;
    for (uint32_t i = 0; i < m->joint_count; ++i) {
        const int rev = m->joint_type[i] == RCAL_JOINT_REVOLUTE;
        f += rev ? 18 : 3;
        j += rev ? 12 : 0;
    }
    *fk = f;
    *jac = f + j;
}

static double time_calls(const rcal_model_t* model, rcal_data_t* data, const int jacobian, const long calls)
{
    double best[TRIALS];
    for (int t = 0; t < TRIALS; ++t) {
        const double start = bench_now_ns();
        for (long k = 0; k < calls; ++k) {
            const rcal_real_t* q = configs[k % CONFIGS];
            if (jacobian) {
                (void)rcal_compute_jacobian(model, data, q);
                sink = data->world_J_tool[0];
            } else {
                (void)rcal_compute_fk(model, data, q);
            }
            sink = data->world_T_tool.p[0];
        }
        best[t] = (bench_now_ns() - start) / (double)calls;
    }
    qsort(best, TRIALS, sizeof(best[0]), bench_cmp_double);
    return best[0];
}

int main(int argc, char** argv)
{
    static rcal_model_t model;
    static rcal_data_t data;
    rcal_test_model_from_dh(&model, rcal_test_puma560, 6, NULL, NULL);
    rcal_data_init(&data, &model);
    uint64_t rng = 7;
    for (int k = 0; k < CONFIGS; ++k) {
        for (int i = 0; i < 6; ++i) {
            configs[k][i] = (rcal_real_t)rcal_test_uniform(&rng, -3.0, 3.0);
        }
    }
    if (argc == 3 && strcmp(argv[1], "--count") == 0) {
        const long n = atol(argv[2]);
        for (long k = 0; k < n; ++k) {
            (void)rcal_compute_jacobian(&model, &data, configs[k % CONFIGS]);
            sink = data.world_J_tool[0];
        }
        return 0;
    }
    const char* type = RCAL_SINGLE_PRECISION ? "float " : "double";
    long f_fk = 0;
    long f_jac = 0;
    flops(&model, &f_fk, &f_jac);
    const double fk = time_calls(&model, &data, 0, 2000000);
    const double jac = time_calls(&model, &data, 1, 2000000);
    printf("kinematics %s 6-DOF: FK %6.1f ns (%ld flops + 6 sincos), FK+Jacobian %6.1f ns (%ld flops + 6 sincos)\n",
           type, fk, f_fk, jac, f_jac);
    return 0;
}
