#include "calibration/firmware_record.hpp"

namespace rcal {

rcal_calibration_t firmware_record(const Calibration& cal)
{
    rcal_calibration_t record;
    rcal_calibration_init(&record, &cal.nominal, cal.model_hash);
    record.calibrated = cal.calibrated;
    record.task_dim = static_cast<uint32_t>(cal.task_dim);
    for (size_t i = 0; i < cal.joint_min.size() && i < static_cast<size_t>(RCAL_MAX_JOINTS); ++i) {
        record.joint_min[i] = cal.joint_min[i];
        record.joint_max[i] = cal.joint_max[i];
    }
    return record;
}

}  // namespace rcal
