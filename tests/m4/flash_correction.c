/* The flash a controller pays for the real-time correction path alone: one entry
 * that initialises a slot, installs a calibration and runs rcal_correct_joints_tracking
 * between acquire and release, linked bare-metal like the M4 harness (tests/m4/m4.ld,
 * --gc-sections, newlib's libm for sqrtf/atan2f). `make bench` prints its size; the
 * emulator never runs it. Not the decode/verify path (rcal_params, rcal_sha256). */
#include "rcal/rcal.h"

static rcal_slot_t slot;
static rcal_correction_data_t work;
static rcal_correction_config_t config;

int harness_flash_correction(const rcal_model_t* robot, uint64_t model_hash, const rcal_calibration_t* cal,
                             const rcal_real_t* q_d, rcal_real_t* q_c);

int harness_flash_correction(const rcal_model_t* robot, uint64_t model_hash, const rcal_calibration_t* cal,
                             const rcal_real_t* q_d, rcal_real_t* q_c)
{
    if (rcal_slot_init(&slot, robot, model_hash, NULL) != RCAL_OK || rcal_slot_install(&slot, cal) != RCAL_OK) {
        return -1;
    }
    rcal_correction_config_init(&config);
    rcal_correction_data_init(&work, robot);
    const rcal_calibration_t* active = rcal_slot_acquire(&slot);
    const rcal_status_t s = rcal_correct_joints_tracking(active, &config, &work, q_d, q_c);
    rcal_slot_release(&slot, active);
    return (int)s;
}
