/* A deliberately bad "firmware" object: it allocates, prints, exports an unprefixed
 * symbol and, built for the M4F, uses software double. `make test` checks that
 * tools/check-symbols rejects it, so the symbol rules are known to bite. */
#include <stdio.h>
#include <stdlib.h>

double probe_unprefixed(double x);

double probe_unprefixed(double x)
{
    double* p = malloc(sizeof(double));
    if (p == NULL) {
        return 0.0;
    }
    *p = x * 1.5;
    printf("%f\n", *p);
    const double r = *p;
    free(p);
    return r;
}
