// The calibration message `rcal publish` sends (INTERFACE §3, §6): built from a
// calibration file through the firmware's record (firmware_record), checked by the
// firmware's own rcal_calibration_validate under the correction bounds it carries,
// tagged with the pre-shared key by the firmware's rcal_params_sign (so publisher and
// controller share one definition of what is accepted and what is authenticated).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "link/lcm_io.hpp"
#include "util/format.hpp"

namespace rcal {

/// Correction bounds written into the message (SI). A controller applies the smaller
/// of these and its own configured bounds. The names are the firmware's
/// (rcal_calibration_limits_t, field for field) and the message's (calibration_t's
/// max_link_translation_m, max_link_rotation_rad; max_correction[i] per joint type).
struct CorrectionBounds {
    static constexpr double kFiveDegrees = 5.0 * kRadPerDeg;
    double max_link_translation_m = 0.05;         ///< |p_cal - p_nom| per link
    double max_link_rotation_rad = kFiveDegrees;  ///< angle of R_nom^T R_cal per link
    double max_correction_revolute = kFiveDegrees;  ///< |q_c - q_d|, revolute joints [rad]
    double max_correction_prismatic = 0.05;         ///< |q_c - q_d|, prismatic joints [m]
};

/// The largest difference between the calibrated and the nominal chain, per link:
/// translation |p_cal - p_nom| [m] and rotation angle of R_nom^T R_cal [rad], with the
/// index of the link where each is largest (link 0 = world to joint 1). The figures a
/// refusal names; whether a calibration is refused is rcal_calibration_validate's call.
struct LinkDeviation {
    double translation_m = 0.0;
    int translation_link = 0;
    double rotation_rad = 0.0;
    int rotation_link = 0;
};
LinkDeviation link_deviation(const rcal_model_t& nominal, const rcal_model_t& calibrated);

/// The message for cal, as the record the controller's rcal_params_verify decodes
/// (rcal_params_t, the one shape of the message on both ends): the firmware record's
/// fields (firmware_record), chains in the robot's own frame, utime from cal.created,
/// max_correction and the link bounds from bounds. Throws InputError naming cal_file when a bound
/// is not positive and finite, when rcal_calibration_validate refuses the record under
/// bounds (further from its nominal chain than they allow: the message names the link
/// and the figure; any other reason: its status), or when cal.created is not an ISO
/// 8601 UTC time.
rcal_params_t calibration_message(const Calibration& cal, std::int64_t sequence, const CorrectionBounds& bounds,
                                       const std::string& cal_file);

/// Encodes msg with LCM's encoder and writes its tag with key: the bytes to publish.
std::vector<std::uint8_t> signed_calibration(const rcal_params_t& msg, const std::vector<std::uint8_t>& key);

/// The default sequence number: now [us since the Unix epoch, CLOCK_REALTIME], so a
/// later publish wins as long as the publishing clocks do not step back.
std::int64_t default_sequence();

/// "2026-12-13T09:00:00Z" (fractional seconds allowed) as us since the Unix epoch;
/// false if text is not such a time.
bool parse_utc_time(const std::string& text, std::int64_t* utime_us);

/// The bounds `rcal publish` sends: CorrectionBounds' defaults, each one given in its
/// place, in cal's file units (length: link translation and prismatic joints; angle:
/// link rotation and revolute joints; max_correction sets both joint bounds). Throws
/// InputError for a calibration file whose length or angle unit is unknown.
CorrectionBounds correction_bounds(const Calibration& cal, std::optional<double> max_link_translation,
                                   std::optional<double> max_link_rotation, std::optional<double> max_correction);

/// `rcal publish`'s line after sending: the file, robot, model hash, sequence, channel
/// and size.
std::string format_published(const std::string& cal_file, const Calibration& cal, std::int64_t sequence,
                             const std::string& channel, std::size_t bytes);

}  // namespace rcal
