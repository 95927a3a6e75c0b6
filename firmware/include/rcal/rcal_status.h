/// The one status enum every fallible rcal function returns.
#ifndef RCAL_STATUS_H
#define RCAL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/// Every status, once: X(name, value, text). The enum below and rcal_status_str are
/// generated from this list, so a code and its text cannot drift apart.
/// RCAL_OK is 0; failures are negative. -1 is skipped on purpose so that a stray -1
/// from foreign code cannot pass for one of ours; -9 and -10 are retired (they were
/// the message's own replay and robot codes, now RCAL_E_STALE and RCAL_E_MISMATCH:
/// one code per reason).
#define RCAL_STATUS_LIST(X)                                                                                            \
    X(RCAL_OK, 0, "ok")                                                                                                \
    /* argument outside its documented domain (count, type, option) */                                                 \
    X(RCAL_E_ARG, -2, "invalid argument")                                                                              \
    /* a NaN or Inf among the inputs */                                                                                \
    X(RCAL_E_NONFINITE, -3, "non-finite value")                                                                        \
    /* a value outside its tolerance (e.g. a rotation not orthonormal) */                                              \
    X(RCAL_E_RANGE, -4, "value out of range")                                                                          \
    /* a matrix too ill-conditioned to use */                                                                          \
    X(RCAL_E_SINGULAR, -5, "singular")                                                                                 \
    /* Calibration messages (rcal_params.h): rejected, nothing changed. */                                             \
    /* a message of wrong size or fingerprint */                                                                       \
    X(RCAL_E_MSG_FORMAT, -6, "bad message format")                                                                     \
    /* a message of an unsupported version */                                                                          \
    X(RCAL_E_MSG_VERSION, -7, "unsupported message version")                                                           \
    /* a message whose authentication tag does not match (forged, corrupted, wrong key) */                             \
    X(RCAL_E_MSG_AUTH, -8, "message authentication failed")                                                            \
    /* Calibration validation (rcal_calibration.h, rcal_params.h): rejected, nothing changed. */                       \
    /* made for another robot (model hash, joint count/types, nominal chain) */                                        \
    X(RCAL_E_MISMATCH, -11, "made for another robot")                                                                  \
    /* calibrated chain or correction bound beyond the configured limits */                                            \
    X(RCAL_E_BOUNDS, -12, "beyond the configured bounds")                                                              \
    /* Joint correction (rcal_correction.h): the command is still safe, but degraded. */                               \
    /* a joint correction hit its per-joint bound */                                                                   \
    X(RCAL_E_CLAMPED, -13, "correction clamped")                                                                       \
    /* an iteration used all its steps without reaching its tolerance */                                               \
    X(RCAL_E_NOT_CONVERGED, -14, "not converged")                                                                      \
    /* Calibration slot (rcal_slot.h) and messages: not installed, nothing changed. */                                 \
    /* sequence number not newer than the active calibration's (a replay) */                                           \
    X(RCAL_E_STALE, -15, "not newer than the active calibration (replay)")                                             \
    /* a reader still holds the buffer an install needs; retry later */                                                \
    X(RCAL_E_BUSY, -16, "busy (a reader holds the buffer)")                                                            \
    /* Joint correction (rcal_correction.h), continued. */                                                             \
    /* the tool point converged, its rotation did not (still a safe command) */                                        \
    X(RCAL_E_ORIENTATION_LIMITED, -17, "position converged, orientation limited")                                      \
    /* a joint target outside the robot's joint limits: refused */                                                     \
    X(RCAL_E_JOINT_LIMIT, -18, "target outside the joint limits")

#define RCAL_STATUS_ENUM_ENTRY(name, value, text) name = (value),
typedef enum { RCAL_STATUS_LIST(RCAL_STATUS_ENUM_ENTRY) } rcal_status_t;
#undef RCAL_STATUS_ENUM_ENTRY

/// Returns a static, human-readable name of status (never NULL; "unknown" for values
/// outside the enum). Cannot fail by contract. No allocation.
const char* rcal_status_str(rcal_status_t status);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_STATUS_H */
