/// The calibration slot: where a controller keeps the calibration its real-time loop
/// runs with, and where the non-real-time side (the LCM link, a parameter store)
/// installs a new one while the loop keeps running.
///
/// Threads: ONE writer (rcal_slot_init, rcal_slot_install; calls from several threads
/// must be serialised by the caller) and any number of readers, up to
/// RCAL_SLOT_MAX_READERS holding at the same time (rcal_slot_acquire, rcal_slot_release,
/// rcal_slot_identity), e.g. the servo loop and a telemetry task, or an ISR.
///
/// Guarantees:
///  - Readers are wait-free: acquire is two atomic read-modify-writes, release one; no
///    loop, no lock, nothing that waits for the writer, whatever the writer is doing.
///  - A reader only ever sees a complete, validated record: records are validated on
///    the caller's copy, copied into the buffer no reader can be using, and published
///    by a single atomic flip.
///  - Installation is all or nothing: a rejected record (any status but RCAL_OK)
///    changes neither buffer nor the active record, only the writer's counters.
///  - The writer never blocks either: if a reader still holds the buffer it needs, the
///    install returns RCAL_E_BUSY at once and the caller retries later (a reader that
///    holds for at most one control cycle frees it within that cycle).
///
/// Design: a double buffer and one 32-bit atomic word, state = bit 0: the active index
/// a; bits 1-15: the number of readers holding buffer 0; bits 16-30: holding buffer 1.
///   acquire: old = fetch_add(state, HOLD0 + HOLD1) [acquire]; i = old & 1;
///            fetch_sub(state, HOLD of 1 - i) [release]; return buffer[i].
///            (Announcing both and dropping the other makes "read the index and
///            announce that buffer" one atomic step without a compare-and-swap loop.)
///   release: fetch_sub(state, HOLD of i) [release].
///   install: validate; s = load(state) [acquire]; j = 1 - (s & 1); if holders of j in
///            s: RCAL_E_BUSY; copy the record into buffer[j]; fetch_xor(state, 1) [release].
/// Why no reader ever reads a buffer while the writer copies into it: every operation
/// on state is an atomic read-modify-write or load of the same word, so they all sit
/// in one modification order. A reader reads buffer[j] only after an acquire that
/// returned a = j, i.e. one ordered before the flip that made j inactive; its hold
/// count stays in state until its release. The writer's check loads state after that
/// flip (its own earlier write: coherence), so it either sees the hold (BUSY) or the
/// release came first, and then release/acquire on state orders the reader's last read
/// of buffer[j] before the writer's first write. No acquire returns a = j again until
/// the next flip, which comes after the copy. Why a reader sees the whole copy: the
/// copy is sequenced before the release flip, and the reader's acquire reads the flip
/// or a later read-modify-write of state (which continues the flip's release
/// sequence), so it synchronises with the flip.
#ifndef RCAL_SLOT_H
#define RCAL_SLOT_H

#include <stdint.h>

#include "rcal_calibration.h"
#include "rcal_config.h"
#include "rcal_model.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Readers that may hold the slot at the same time (15-bit hold counts).
#define RCAL_SLOT_MAX_READERS 32767U

/// Counters of the writer: incremented by rcal_slot_install only, read (and reset) by
/// the application from the writer's thread.
typedef struct {
    uint32_t installed;  ///< records that became active
    uint32_t rejected;   ///< records refused for what they contain (not RCAL_E_BUSY)
    uint32_t busy;       ///< installs that returned RCAL_E_BUSY (retry later)
    rcal_status_t last;  ///< status of the last install
} rcal_slot_counters_t;

/// The slot. Caller-owned (static storage is normal); every field is the library's:
/// touch it only through the functions below.
typedef struct {
    /// The double buffer; buffer[state & 1] is active.
    rcal_calibration_t buffer[2];
    /// The atomic state word (see the file comment); only through rcal_port.h.
    uint32_t state;
    /// The controller's own robot: its nominal chain and the model hash of its
    /// description; every record is validated against them.
    rcal_model_t robot;
    uint64_t model_hash;
    /// What the controller accepts (rcal_calibration_validate).
    rcal_calibration_limits_t limits;
    /// The writer's counters.
    rcal_slot_counters_t counters;
} rcal_slot_t;

/// Puts slot in service for the controller's robot (nominal chain and model hash) with
/// the given limits (NULL: rcal_calibration_limits_init defaults). The active record
/// becomes the identity calibration of robot (rcal_calibration_init, sequence 0), so
/// readers always find a valid record and a correction with it returns q_d.
/// Writes every field of slot. Must complete before any reader or install uses slot
/// (e.g. before the threads start); it is not itself thread-safe.
/// Returns RCAL_OK; the status of rcal_model_validate(robot) if that fails; RCAL_E_ARG
/// for limits failing rcal_calibration_limits_validate. On failure slot is unusable.
/// O(joint_count), no allocation.
rcal_status_t rcal_slot_init(rcal_slot_t* slot, const rcal_model_t* robot, uint64_t model_hash,
                             const rcal_calibration_limits_t* limits);

/// Validates cal against the slot's robot and limits and, if it passes, makes it the
/// active record (writer side: one thread at a time). Checks in this order and
/// returns the first failure:
///   RCAL_OK               cal is active; readers acquiring from now on get it;
///   any status of rcal_calibration_validate (RCAL_E_MISMATCH, RCAL_E_NONFINITE,
///                         RCAL_E_RANGE, RCAL_E_ARG, RCAL_E_BOUNDS): rejected;
///   RCAL_E_STALE          cal's sequence is not larger than the active record's:
///                         rejected;
///   RCAL_E_BUSY           a reader still holds the inactive buffer (it acquired before
///                         the previous install and has not released): nothing done,
///                         retry later.
/// On every status but RCAL_OK the slot's buffers and active record are unchanged;
/// counters (installed / rejected / busy, last) are updated in every case.
/// Never blocks or waits. Cost: rcal_calibration_validate plus one copy of
/// sizeof(rcal_calibration_t) bytes; no allocation.
rcal_status_t rcal_slot_install(rcal_slot_t* slot, const rcal_calibration_t* cal);

/// Reader side: returns the active record and holds it, so that no install overwrites
/// it until rcal_slot_release. Never NULL, never blocks: wait-free, ISR-safe.
/// The record is complete and validated; it stays unchanged while held. Hold it for a
/// bounded time (e.g. one control cycle): while any reader holds a record that is no
/// longer active, installs return RCAL_E_BUSY. A reader may hold several records
/// (each acquire needs its own release). Requires rcal_slot_init.
/// Cost: two atomic read-modify-writes of one 32-bit word.
const rcal_calibration_t* rcal_slot_acquire(rcal_slot_t* slot);

/// Reader side: ends a hold of cal, which must come from rcal_slot_acquire on this slot
/// (asserted). cal must not be used afterwards. Wait-free: one atomic
/// read-modify-write. Cannot fail by contract.
void rcal_slot_release(rcal_slot_t* slot, const rcal_calibration_t* cal);

/// The identity of the active record: its sequence number and model hash, read
/// consistently from one record: no 64-bit atomics, both are copied while the record
/// is held. Wait-free: acquire, copy two 64-bit numbers, release; callable from any
/// thread. Cannot fail by contract.
void rcal_slot_identity(rcal_slot_t* slot, uint64_t* sequence, uint64_t* model_hash);

/// The limits the slot validates every record with (set by rcal_slot_init, never
/// changed after it): what a link applies when it turns a message into a record.
/// Callable from any thread once rcal_slot_init has completed. Cannot fail by contract.
const rcal_calibration_limits_t* rcal_slot_limits(const rcal_slot_t* slot);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_SLOT_H */
