/* The controller's end of the calibration link: verify, convert, install, count. */
#include "rcal/rcal_link.h"

#include <string.h>

#include "rcal_internal.h"

void rcal_link_init(rcal_link_t* const link, rcal_slot_t* const slot, const rcal_hmac_key_t* const key,
                    const rcal_link_wait_t wait, void* const wait_context)
{
    RCAL_ASSERT((link != NULL) && (slot != NULL) && (key != NULL));
    (void)memset(link, 0, sizeof(*link));
    link->slot = slot;
    link->key = key;
    link->wait = wait;
    link->wait_context = wait_context;
    link->install_attempts = (wait != NULL) ? RCAL_LINK_INSTALL_ATTEMPTS : 1U;
    link->counters.last_error = RCAL_OK;
}

static rcal_status_t install(rcal_link_t* const link, const rcal_calibration_limits_t* const within)
{
    rcal_status_t s = RCAL_E_BUSY;
    for (uint32_t attempt = 0U; attempt < link->install_attempts; ++attempt) {
        if (attempt > 0U) {
            link->wait(link->wait_context);
        }
        s = rcal_slot_install_within(link->slot, &link->record, within);
        if (s != RCAL_E_BUSY) {
            break;
        }
        link->counters.busy++;
    }
    return s;
}

rcal_status_t rcal_link_receive(rcal_link_t* const link, const uint8_t* const msg, const size_t size)
{
    RCAL_ASSERT((link != NULL) && (link->slot != NULL) && (link->install_attempts >= 1U));
    RCAL_ASSERT((link->install_attempts == 1U) || (link->wait != NULL));
    link->counters.received++;
    uint64_t active = 0U;
    uint64_t robot = 0U;
    rcal_slot_identity(link->slot, &active, &robot);
    /* A record installed with a sequence beyond the message's int64 range (only
     * possible by rcal_slot_install directly) makes every message a replay. */
    const int64_t active_sequence = (active > (uint64_t)INT64_MAX) ? INT64_MAX : (int64_t)active;
    /* The active record's model hash is the slot's robot's: every record passed
     * rcal_calibration_validate against it, the identity record of rcal_slot_init too. */
    rcal_status_t s = rcal_params_verify(link->key, robot, active_sequence, msg, size, &link->params);
    const rcal_calibration_limits_t* const limits = rcal_slot_limits(link->slot);
    if (s == RCAL_OK) {
        s = rcal_params_to_calibration(&link->params, limits, &link->record);
    }
    if (s == RCAL_OK) {
        /* The record is validated once, at install, under the tighter of the
         * message's link bounds and the controller's. */
        rcal_calibration_limits_t within = *limits;
        if (link->params.max_link_translation_m < within.max_link_translation_m) {
            within.max_link_translation_m = link->params.max_link_translation_m;
        }
        if (link->params.max_link_rotation_rad < within.max_link_rotation_rad) {
            within.max_link_rotation_rad = link->params.max_link_rotation_rad;
        }
        s = install(link, &within);
    }
    if (s == RCAL_OK) {
        link->counters.accepted++;
    } else {
        link->counters.rejected[rcal_params_reject_index(s)]++;
        link->counters.last_error = s;
    }
    return s;
}
