/* Names of the status codes, for host logs and tests: generated from RCAL_STATUS_LIST. */
#include "rcal/rcal_status.h"

const char* rcal_status_str(const rcal_status_t status)
{
    switch (status) {
#define RCAL_STATUS_CASE(name, value, text) \
    case name:                              \
        return text;
        RCAL_STATUS_LIST(RCAL_STATUS_CASE)
#undef RCAL_STATUS_CASE
    default:
        return "unknown";
    }
}
