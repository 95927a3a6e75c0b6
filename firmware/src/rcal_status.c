/* Names of the status codes, for host logs and tests. */
#include "rcal/rcal_status.h"

const char* rcal_status_str(const rcal_status_t status)
{
    switch (status) {
    case RCAL_OK:
        return "ok";
    case RCAL_E_ARG:
        return "invalid argument";
    case RCAL_E_NONFINITE:
        return "non-finite value";
    case RCAL_E_RANGE:
        return "value out of range";
    case RCAL_E_SINGULAR:
        return "singular";
    case RCAL_E_MSG_FORMAT:
        return "bad message format";
    case RCAL_E_MSG_VERSION:
        return "unsupported message version";
    case RCAL_E_MSG_AUTH:
        return "message authentication failed";
    case RCAL_E_MSG_REPLAY:
        return "message sequence not newer (replay)";
    case RCAL_E_MSG_ROBOT:
        return "message made for another robot";
    case RCAL_E_MISMATCH:
        return "made for another robot";
    case RCAL_E_BOUNDS:
        return "beyond the configured bounds";
    case RCAL_E_CLAMPED:
        return "correction clamped";
    case RCAL_E_NOT_CONVERGED:
        return "not converged";
    case RCAL_E_STALE:
        return "not newer than the active calibration";
    case RCAL_E_BUSY:
        return "busy (a reader holds the buffer)";
    case RCAL_E_ORIENTATION_LIMITED:
        return "position converged, orientation limited";
    case RCAL_E_JOINT_LIMIT:
        return "target outside the joint limits";
    default:
        return "unknown";
    }
}
