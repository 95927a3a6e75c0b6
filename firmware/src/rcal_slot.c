/* The calibration slot: a double buffer with wait-free readers (design and the
 * memory-order argument in rcal_slot.h). */
#include "rcal/rcal_slot.h"

#include <string.h>

#include "rcal/rcal_port.h"
#include "rcal_internal.h"

#define ACTIVE_BIT 1U
#define HOLD0 (1U << 1)
#define HOLD1 (1U << 16)
#define HOLD_MASK 0x7FFFU

/* Every operation on the state word must be lock-free instructions, never a
 * libatomic call (tools/check-symbols rejects one, too). uint32_t is an int or a long
 * of 32 bits on every target; gcc and clang predefine these. */
#if defined(__GCC_ATOMIC_INT_LOCK_FREE) && (__GCC_ATOMIC_INT_LOCK_FREE < 2)
#error "rcal_slot: 32-bit atomics are not lock-free on this target; define RCAL_PORT_HEADER"
#endif

static uint32_t hold_of(const uint32_t index)
{
    return (index == 0U) ? HOLD0 : HOLD1;
}

static uint32_t holders(const uint32_t state, const uint32_t index)
{
    return (index == 0U) ? ((state >> 1) & HOLD_MASK) : ((state >> 16) & HOLD_MASK);
}

rcal_status_t rcal_slot_init(rcal_slot_t* const slot, const rcal_model_t* const robot, const uint64_t model_hash,
                             const rcal_calibration_limits_t* const limits)
{
    RCAL_ASSERT((slot != NULL) && (robot != NULL));
    const rcal_status_t s = rcal_model_validate(robot);
    if (s != RCAL_OK) {
        return s;
    }
    rcal_calibration_limits_t chosen;
    if (limits != NULL) {
        chosen = *limits;
    } else {
        rcal_calibration_limits_init(&chosen);
    }
    if (rcal_calibration_limits_validate(&chosen) != RCAL_OK) {
        return RCAL_E_ARG;
    }
    (void)memset(slot, 0, sizeof(*slot));
    slot->robot = *robot;
    slot->model_hash = model_hash;
    slot->limits = chosen;
    rcal_calibration_init(&slot->buffer[0], robot, model_hash);
    slot->buffer[1] = slot->buffer[0];
    slot->counters.last = RCAL_OK;
    rcal_port_store_release(&slot->state, 0U);
    return RCAL_OK;
}

static rcal_status_t finish(rcal_slot_t* const slot, const rcal_status_t status)
{
    if (status == RCAL_OK) {
        slot->counters.installed++;
    } else if (status == RCAL_E_BUSY) {
        slot->counters.busy++;
    } else {
        slot->counters.rejected++;
    }
    slot->counters.last = status;
    return status;
}

rcal_status_t rcal_slot_install(rcal_slot_t* const slot, const rcal_calibration_t* const cal)
{
    RCAL_ASSERT(slot != NULL);
    return rcal_slot_install_within(slot, cal, &slot->limits);
}

rcal_status_t rcal_slot_install_within(rcal_slot_t* const slot, const rcal_calibration_t* const cal,
                                       const rcal_calibration_limits_t* const limits)
{
    RCAL_ASSERT((slot != NULL) && (cal != NULL) && (limits != NULL));
    const rcal_status_t valid = rcal_calibration_validate(cal, &slot->robot, slot->model_hash, limits);
    if (valid != RCAL_OK) {
        return finish(slot, valid);
    }
    const uint32_t state = rcal_port_load_acquire(&slot->state);
    const uint32_t active = state & ACTIVE_BIT;
    /* Only this (the single writer's) thread ever writes a buffer, and never the
     * active one, so reading the active record's 64-bit sequence here races with
     * nothing: a plain integer, no atomics. */
    if (cal->sequence <= slot->buffer[active].sequence) {
        return finish(slot, RCAL_E_STALE);
    }
    const uint32_t spare = active ^ 1U;
    if (holders(state, spare) != 0U) {
        return finish(slot, RCAL_E_BUSY);
    }
    (void)memcpy(&slot->buffer[spare], cal, sizeof(*cal));
    (void)rcal_port_fetch_xor_release(&slot->state, ACTIVE_BIT);
    return finish(slot, RCAL_OK);
}

const rcal_calibration_t* rcal_slot_acquire(rcal_slot_t* const slot)
{
    RCAL_ASSERT(slot != NULL);
    const uint32_t old = rcal_port_fetch_add_acquire(&slot->state, HOLD0 | HOLD1);
    const uint32_t index = old & ACTIVE_BIT;
    RCAL_ASSERT((holders(old, 0U) < RCAL_SLOT_MAX_READERS) && (holders(old, 1U) < RCAL_SLOT_MAX_READERS));
    (void)rcal_port_fetch_sub_release(&slot->state, hold_of(index ^ 1U));
    return &slot->buffer[index];
}

void rcal_slot_release(rcal_slot_t* const slot, const rcal_calibration_t* const cal)
{
    RCAL_ASSERT((slot != NULL) && ((cal == &slot->buffer[0]) || (cal == &slot->buffer[1])));
    const uint32_t index = (cal == &slot->buffer[0]) ? 0U : 1U;
    (void)rcal_port_fetch_sub_release(&slot->state, hold_of(index));
}

void rcal_slot_identity(rcal_slot_t* const slot, uint64_t* const sequence, uint64_t* const model_hash)
{
    RCAL_ASSERT((sequence != NULL) && (model_hash != NULL));
    const rcal_calibration_t* const cal = rcal_slot_acquire(slot);
    /* Both come from the one held record, so they belong together. */
    *sequence = cal->sequence;
    *model_hash = cal->model_hash;
    rcal_slot_release(slot, cal);
}

const rcal_calibration_limits_t* rcal_slot_limits(const rcal_slot_t* const slot)
{
    RCAL_ASSERT(slot != NULL);
    return &slot->limits;
}
