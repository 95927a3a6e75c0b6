/* The link probe (STYLE C8.4): a program that verifies a calibration with the
 * firmware and also decodes one with lcm-gen's C _decode, linked with --gc-sections.
 * tools/check-symbols --no-allocator must find no allocator in it: neither path on a
 * robot allocates. Built with -DPROBE_COPY=1 it also calls lcm-gen's _copy, which
 * does allocate, and the check must fail (its negative control). */
#include <stdio.h>

#include "rcal/rcal_params.h"
#include "rcalmsg_calibration_t.h"

int main(int argc, char** argv)
{
    static uint8_t buf[RCAL_PARAMS_SIZE];
    static rcal_params_t out;
    static rcalmsg_calibration_t msg;
    rcal_hmac_key_t key;
    rcal_hmac_key_init(&key, (const uint8_t*)argv[0], (size_t)argc);
    const size_t size = fread(buf, 1, sizeof(buf), stdin);
    const rcal_status_t s = rcal_params_verify(&key, 1U, 0, buf, size, &out);
    const int decoded = rcalmsg_calibration_t_decode(buf, 0, (int)size, &msg);
#if defined(PROBE_COPY) && PROBE_COPY
    rcalmsg_calibration_t_destroy(rcalmsg_calibration_t_copy(&msg));
#endif
    return (s == RCAL_OK) + (decoded > 0);
}
