/// The one status enum every fallible rcal function returns.
#ifndef RCAL_STATUS_H
#define RCAL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/// RCAL_OK is 0; failures are negative. -1 is skipped on purpose so that a stray -1
/// from foreign code cannot pass for one of ours.
typedef enum {
    RCAL_OK = 0,
    RCAL_E_ARG = -2,         ///< argument outside its documented domain (count, type, option)
    RCAL_E_NONFINITE = -3,   ///< a NaN or Inf among the inputs
    RCAL_E_RANGE = -4,       ///< a value outside its tolerance (e.g. a rotation not orthonormal)
    RCAL_E_SINGULAR = -5,    ///< a matrix too ill-conditioned to use
    RCAL_E_MSG_FORMAT = -6,  ///< a message of wrong size or fingerprint
    RCAL_E_MSG_VERSION = -7, ///< a message of an unsupported version
    RCAL_E_MSG_AUTH = -8,    ///< a message whose authentication tag does not match (forged, corrupted, wrong key)
    RCAL_E_MSG_REPLAY = -9,  ///< a message whose sequence number is not newer than the one in use
    RCAL_E_MSG_ROBOT = -10,  ///< a message made for another robot (model hash differs)
    /* Calibration validation (rcal_calibration.h): rejected, nothing changed. */
    RCAL_E_MISMATCH = -11,  ///< made for another robot (joint count/types, nominal chain, model hash)
    RCAL_E_BOUNDS = -12,    ///< calibrated chain or correction bound beyond the configured limits
    /* Joint correction (rcal_correction.h): the command is still safe, but degraded. */
    RCAL_E_CLAMPED = -13,        ///< a joint correction hit its per-joint bound
    RCAL_E_NOT_CONVERGED = -14,  ///< an iteration used all its steps without reaching its tolerance
    /* Calibration slot (rcal_slot.h): not installed, nothing changed. */
    RCAL_E_STALE = -15,  ///< sequence number not newer than the active calibration's
    RCAL_E_BUSY = -16,   ///< a reader still holds the buffer an install needs; retry later
    /* Joint correction (rcal_correction.h), continued. */
    RCAL_E_ORIENTATION_LIMITED = -17,  ///< the tool point converged, its rotation did not (still a safe command)
    RCAL_E_JOINT_LIMIT = -18           ///< a joint target outside the robot's joint limits: refused
} rcal_status_t;

/// Returns a static, human-readable name of status (never NULL; "unknown" for values
/// outside the enum). Cannot fail by contract. No allocation.
const char* rcal_status_str(rcal_status_t status);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_STATUS_H */
