/* What every benchmark needs: a monotonic clock in ns and a comparison for qsort. */
#ifndef RCAL_BENCH_COMMON_H
#define RCAL_BENCH_COMMON_H

#include <time.h>

static inline double bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static inline int bench_cmp_double(const void* a, const void* b)
{
    const double x = *(const double*)a;
    const double y = *(const double*)b;
    return (x > y) - (x < y);
}

#endif /* RCAL_BENCH_COMMON_H */
