/// Calibration messages from the host: decoding and verifying the raw bytes of an
/// LCM rcalmsg.calibration_t (shared/lcm/rcalmsg/calibration_t.lcm) into a record ready
/// for installation.
///
/// The decoder is rcal's own, for the fixed big-endian LCM layout of that one type
/// (the 8-byte fingerprint, then the fields in order); tests check it byte for byte
/// against LCM's generated encoder. It needs no liblcm and no generated code on the
/// robot. Nothing here allocates, recurses or blocks; all functions are reentrant.
///
/// Run rcal_params_verify outside the hard real-time step (or in a bounded step of
/// its own): it costs one HMAC over the message, about 31 SHA-256 compressions.
#ifndef RCAL_PARAMS_H
#define RCAL_PARAMS_H

#include <stddef.h>
#include <stdint.h>

#include "rcal_calibration.h"
#include "rcal_config.h"
#include "rcal_model.h"
#include "rcal_sha256.h"
#include "rcal_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// The calibration_t protocol version this library decodes (the message's `version`).
#define RCAL_PARAMS_VERSION 2
/// LCM fingerprint of rcalmsg.calibration_t: the first 8 bytes of every encoding,
/// big-endian. Pinned here and checked against lcm-gen's getHash() by the tests.
#define RCAL_PARAMS_FINGERPRINT UINT64_C(0xd6057012c01f5154)
/// Bytes of every encoded calibration_t (it has no variable-length fields).
#define RCAL_PARAMS_SIZE 2014U
/// Joints the message has room for.
#define RCAL_PARAMS_MESSAGE_JOINTS 8U
/// Offset of auth_tag, the message's last RCAL_SHA256_SIZE bytes.
#define RCAL_PARAMS_TAG_OFFSET (RCAL_PARAMS_SIZE - RCAL_SHA256_SIZE)

/// A decoded, authenticated calibration message: the calibration record it carries
/// (rcal_calibration_t, the controller's one record, with the same field names) and the
/// message's own fields. Converted to the library's real type (round to nearest in float
/// builds). The record is not validated here: rcal_slot_install does that, once, with
/// rcal_calibration_validate (rcal_link_receive runs it under the tighter of the
/// message's link bounds and the controller's).
typedef struct {
    /// The record as the message carries it: both chains (joint count and types from
    /// the message), task_dim, sequence and model_hash (the message's int64 bit
    /// patterns as uint64_t), max_correction as the message asks
    /// (rcal_params_to_calibration applies the controller's ceiling), joint_min and
    /// joint_max; every entry beyond joint_count zero.
    rcal_calibration_t calibration;
    int64_t utime;                    ///< time of the fit [us since the Unix epoch, UTC]
    rcal_real_t max_link_translation_m; ///< the message's bound on |p_cal - p_nom| per link [m], > 0
    rcal_real_t max_link_rotation_rad;  ///< the message's bound on the angle of R_nom^T R_cal per link [rad], > 0
} rcal_params_t;

/// Decodes and verifies one received calibration message of size bytes, for a
/// controller whose robot has model_hash and whose active calibration has sequence
/// active_sequence (0 when none is active). key is the pre-shared key.
/// The checks run in this order, and the first failure is returned:
///   RCAL_E_MSG_FORMAT   size is not RCAL_PARAMS_SIZE, or the fingerprint is not
///                       RCAL_PARAMS_FINGERPRINT (truncated, extended, another type);
///   RCAL_E_MSG_VERSION  version is not RCAL_PARAMS_VERSION;
///   RCAL_E_MSG_AUTH     auth_tag is not HMAC-SHA256(key, message with auth_tag zeroed)
///                       (compared in constant time);
///   RCAL_E_STALE        sequence <= active_sequence (a replay; the slot's code for
///                       the same reason);
///   RCAL_E_MISMATCH     model_hash differs from this robot's (made for another robot;
///                       the slot's code for the same reason);
///   RCAL_E_ARG          joint_count outside 1..min(8, RCAL_MAX_JOINTS), a joint type
///                       other than 0/1, task_dim not 3/5/6, or a nonzero byte where
///                       the layout demands zeros (unused joints and links);
///   RCAL_E_NONFINITE, RCAL_E_RANGE
///                       a bound that is NaN/Inf or <= 0 (translation, rotation, then
///                       each max_correction).
/// The chains, joint limits and the record as a whole are checked once, where every
/// record is, by rcal_calibration_validate at install (rcal_slot_install): a NaN, a
/// rotation not orthonormal, another nominal chain are rejected there.
/// In float builds the doubles are rounded to nearest first, so a double beyond the
/// float range becomes +-Inf (a bound: RCAL_E_NONFINITE here; a chain entry or a joint
/// limit: RCAL_E_NONFINITE at install).
/// On RCAL_OK writes all of *out; on any failure *out is untouched. Nothing is kept.
/// Cost: one HMAC over RCAL_PARAMS_SIZE bytes (31 compressions) plus about 650 number
/// conversions (firmware/README.md has the measured figures and the stack).
/// No allocation; reentrant.
rcal_status_t rcal_params_verify(const rcal_hmac_key_t* key, uint64_t model_hash, int64_t active_sequence,
                                 const uint8_t* msg, size_t size, rcal_params_t* out);

/// The record a controller installs (rcal_slot_install) from a verified message
/// (rcal_params_verify), under the controller's limits (normally the ones given to
/// rcal_slot_init): params->calibration, except
///   max_correction[i]   min(the message's max_correction[i], the limits'
///                       max_correction_revolute or _prismatic for joint i's type), 0
///                       for i >= joint_count.
/// Returns RCAL_E_STALE, writing nothing, when the sequence is not in 1..INT64_MAX (not
/// newer than the identity record a slot starts with, sequence 0, and not a message's
/// int64 sequence); else RCAL_OK and all of *cal.
/// Nothing else is checked here: rcal_slot_install validates the record, once
/// (rcal_calibration_validate), and rcal_link_receive has it do so under the tighter of
/// the message's link bounds (max_link_translation_m, max_link_rotation_rad) and the limits'.
/// Requires params to have passed rcal_params_verify and limits
/// rcal_calibration_limits_validate. Cost: one copy of the record; no allocation,
/// reentrant.
rcal_status_t rcal_params_to_calibration(const rcal_params_t* params, const rcal_calibration_limits_t* limits,
                                         rcal_calibration_t* cal);

/// Writes auth_tag into an encoded calibration_t of size bytes: the HMAC-SHA256 with
/// key over msg with auth_tag zeroed (what rcal_params_verify checks). For the host.
/// Returns RCAL_OK, or RCAL_E_MSG_FORMAT if size is not RCAL_PARAMS_SIZE (msg unchanged).
/// Cost: one HMAC over the message; no allocation.
rcal_status_t rcal_params_sign(const rcal_hmac_key_t* key, uint8_t* msg, size_t size);

/// Index of the rejected[] counter of rcalmsg.controller_status_t for each reason.
enum {
    RCAL_PARAMS_REJECT_FORMAT = 0,  ///< RCAL_E_MSG_FORMAT
    RCAL_PARAMS_REJECT_VERSION = 1, ///< RCAL_E_MSG_VERSION
    RCAL_PARAMS_REJECT_AUTH = 2,    ///< RCAL_E_MSG_AUTH
    RCAL_PARAMS_REJECT_REPLAY = 3,  ///< RCAL_E_STALE (from the message or the slot)
    RCAL_PARAMS_REJECT_ROBOT = 4,   ///< RCAL_E_MISMATCH (from the message or the slot)
    RCAL_PARAMS_REJECT_INVALID = 5, ///< RCAL_E_ARG, RCAL_E_NONFINITE, RCAL_E_RANGE, RCAL_E_BOUNDS
    RCAL_PARAMS_REJECT_OTHER = 7,   ///< any other failure (6 is reserved)
    RCAL_PARAMS_REJECT_COUNT = 8    ///< length of the rejected[] array
};

/// The RCAL_PARAMS_REJECT_* counter index for a failure status of rcal_params_verify
/// (or of the install step after it). Requires status != RCAL_OK. Cannot fail by
/// contract.
uint32_t rcal_params_reject_index(rcal_status_t status);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_PARAMS_H */
