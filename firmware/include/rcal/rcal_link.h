/// The controller's end of the calibration link: the raw bytes of one received LCM
/// rcalmsg.calibration_t go through verification (rcal_params_verify), conversion
/// (rcal_params_to_calibration) and installation into the calibration slot
/// (rcal_slot_install), and every outcome is counted by its reason, with the counters
/// of rcalmsg.controller_status_t.
///
/// A rejected message changes nothing but the counters: the slot keeps its active
/// record, and the real-time loop keeps reading it throughout.
///
/// Threads: rcal_link_receive is the slot's writer, so it runs on one thread at a time
/// (the one that receives messages), never in the hard real-time step: it costs one
/// HMAC over the message. The counters belong to that thread; copy them from there to
/// whoever reports them. Nothing here allocates or recurses; the only wait is the
/// caller's own wait function between install attempts (below).
#ifndef RCAL_LINK_H
#define RCAL_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "rcal_calibration.h"
#include "rcal_params.h"
#include "rcal_sha256.h"
#include "rcal_slot.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Install attempts rcal_link_init sets: how often rcal_link_receive tries an install
/// that finds the spare buffer held by a reader (RCAL_E_BUSY), with the wait function
/// called between attempts. A reader holds a record for one correction, so a short
/// wait (e.g. 50 us) clears it; 20 such waits span a 1 kHz control cycle.
#ifndef RCAL_LINK_INSTALL_ATTEMPTS
#define RCAL_LINK_INSTALL_ATTEMPTS 20U
#endif

/// Waits a little before the next install attempt (e.g. sleeps 50 us, or yields to
/// the control task on a single-core MCU). context is the one given to rcal_link_init.
typedef void (*rcal_link_wait_t)(void* context);

/// What the link counted since rcal_link_init. The library only increments (wrapping
/// at 2^32); the application reads and resets them from the link's thread.
typedef struct {
    uint32_t received; ///< calls of rcal_link_receive
    uint32_t accepted; ///< messages whose calibration became active
    /// Messages rejected, by reason: index rcal_params_reject_index(status), i.e.
    /// RCAL_PARAMS_REJECT_FORMAT .. RCAL_PARAMS_REJECT_OTHER.
    uint32_t rejected[RCAL_PARAMS_REJECT_COUNT];
    uint32_t busy;            ///< install attempts that returned RCAL_E_BUSY (then retried)
    rcal_status_t last_error; ///< status of the last rejection; RCAL_OK while there was none
} rcal_link_counters_t;

/// The link. Caller-owned (static storage is normal): it holds the decoded message and
/// its record as scratch, so a receive needs little stack. Touch the fields only
/// through the functions below, except counters (read) and install_attempts (may be
/// changed after init, >= 1).
typedef struct {
    rcal_slot_t* slot;          ///< where calibrations are installed (not owned)
    const rcal_hmac_key_t* key; ///< the pre-shared key (not owned; kept as secret as the key)
    rcal_link_wait_t wait;      ///< called between install attempts; NULL: no retry
    void* wait_context;
    uint32_t install_attempts;  ///< attempts per message while RCAL_E_BUSY, >= 1
    rcal_params_t params;       ///< scratch: the last verified message
    rcal_calibration_t record;  ///< scratch: its record
    rcal_link_counters_t counters;
} rcal_link_t;

/// Binds link to slot (initialised by rcal_slot_init, whose robot, model hash and
/// limits the messages are checked against) and key (rcal_hmac_key_init); wait (may be
/// NULL) and wait_context are kept for retries. Clears the counters and sets
/// install_attempts to RCAL_LINK_INSTALL_ATTEMPTS (1 when wait is NULL).
/// Writes every field of link. Cannot fail by contract. No allocation.
void rcal_link_init(rcal_link_t* link, rcal_slot_t* slot, const rcal_hmac_key_t* key, rcal_link_wait_t wait,
                    void* wait_context);

/// Takes one received message of size bytes (the raw LCM payload) into the slot:
///   1. rcal_params_verify against the slot's robot model hash and the active record's
///      sequence (read with rcal_slot_identity);
///   2. rcal_params_to_calibration with the slot's limits;
///   3. rcal_slot_install's checks and swap (the record's one validation, both chains
///      included) under the tighter of the message's link bounds and the slot's
///      limits, retried up to install_attempts times in all, calling wait in between,
///      while it returns RCAL_E_BUSY.
/// Returns RCAL_OK when the calibration became active (counters.accepted + 1), else the
/// first failure: any status of rcal_params_verify (RCAL_E_MSG_FORMAT, _VERSION,
/// _AUTH, RCAL_E_STALE, RCAL_E_MISMATCH, RCAL_E_ARG, RCAL_E_NONFINITE, RCAL_E_RANGE), of
/// rcal_params_to_calibration (RCAL_E_STALE), of rcal_slot_install
/// (RCAL_E_MISMATCH, RCAL_E_NONFINITE, RCAL_E_RANGE, RCAL_E_ARG, RCAL_E_BOUNDS,
/// RCAL_E_STALE), or RCAL_E_BUSY when every attempt found the spare buffer held. Each
/// failure adds one to counters.rejected[rcal_params_reject_index(status)] and sets
/// counters.last_error; the slot is unchanged.
/// Requires rcal_link_init; one thread at a time (the slot's writer).
/// Cost: one HMAC over the message (31 SHA-256 compressions), about 650 number
/// conversions and one link-bound check, plus the waits of a retry (firmware/README.md
/// has the measured figures). No allocation; stack: rcal_params_verify's plus
/// less than 100 bytes.
rcal_status_t rcal_link_receive(rcal_link_t* link, const uint8_t* msg, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_LINK_H */
