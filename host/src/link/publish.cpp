#include "link/publish.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "calibration/firmware_record.hpp"
#include "rcal/rcal_params.h"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Which link breaks which bound, and by how much, for the message (the verdict is
// rcal_calibration_validate's): the translation when it is over its bound, else the
// rotation when it is; at the bound (the two formulas round differently) the one
// nearer to its bound.
std::string bound_broken(const Calibration& cal, const CorrectionBounds& bounds)
{
    const LinkDeviation dev = link_deviation(cal.nominal, cal.calibrated);
    const double t = dev.translation_m / bounds.max_link_translation_m;
    const double r = dev.rotation_rad / bounds.max_link_rotation_rad;
    if (t > 1.0 || (!(r > 1.0) && t >= r)) {
        return "the calibration moves link " + std::to_string(dev.translation_link) + " by " +
               fmt("%.6g", dev.translation_m * 1e3) + " mm, more than the bound of " +
               fmt("%.6g", bounds.max_link_translation_m * 1e3) + " mm (--max-link-translation)";
    }
    return "the calibration turns link " + std::to_string(dev.rotation_link) + " by " +
           fmt("%.6g", dev.rotation_rad * kDegPerRad) + " deg, more than the bound of " +
           fmt("%.6g", bounds.max_link_rotation_rad * kDegPerRad) + " deg (--max-link-rotation)";
}

}  // namespace

LinkDeviation link_deviation(const rcal_model_t& nominal, const rcal_model_t& calibrated)
{
    LinkDeviation d;
    for (uint32_t i = 0; i <= nominal.joint_count && i <= calibrated.joint_count; ++i) {
        const rcal_transform_t& a = nominal.link[i];
        const rcal_transform_t& b = calibrated.link[i];
        const double t = std::hypot(b.p[0] - a.p[0], b.p[1] - a.p[1], b.p[2] - a.p[2]);
        // D = R_nom^T R_cal; its angle from trace and skew part (atan2 stays exact
        // for small angles, where acos of the trace alone loses half the digits).
        double D[9];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                D[3 * r + c] = a.R[r] * b.R[c] + a.R[3 + r] * b.R[3 + c] + a.R[6 + r] * b.R[6 + c];
            }
        }
        const double s = 0.5 * std::hypot(D[7] - D[5], D[2] - D[6], D[3] - D[1]);
        const double c = 0.5 * (D[0] + D[4] + D[8] - 1.0);
        const double angle = std::atan2(s, c);
        if (t > d.translation_m) {
            d.translation_m = t;
            d.translation_link = static_cast<int>(i);
        }
        if (angle > d.rotation_rad) {
            d.rotation_rad = angle;
            d.rotation_link = static_cast<int>(i);
        }
    }
    return d;
}

bool parse_utc_time(const std::string& text, std::int64_t* const utime_us)
{
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double s = 0.0;
    char z = 0;
    int used = 0;
    if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%c%n", &y, &mo, &d, &h, &mi, &s, &z, &used) != 7 ||
        z != 'Z' || static_cast<size_t>(used) != text.size() || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 ||
        mi > 59 || !(s >= 0.0 && s < 61.0)) {
        return false;
    }
    std::tm tm{};
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = h;
    tm.tm_min = mi;
    const std::time_t t = timegm(&tm);
    *utime_us = static_cast<std::int64_t>(t) * 1000000 + static_cast<std::int64_t>(std::llround(s * 1e6));
    return true;
}

rcal_params_t calibration_message(const Calibration& cal, const std::int64_t sequence,
                                       const CorrectionBounds& bounds, const std::string& cal_file)
{
    const double all[] = {bounds.max_link_translation_m, bounds.max_link_rotation_rad,
                          bounds.max_correction_revolute, bounds.max_correction_prismatic};
    for (const double b : all) {
        if (!(b > 0.0) || !std::isfinite(b)) {
            throw InputError("correction bounds must be positive and finite");
        }
    }
    // The record a controller would install, checked by the controller's own test
    // (rcal_calibration_validate, what rcal_slot_install runs) under the message's
    // bounds: what every controller with these bounds would refuse is not sent.
    rcal_calibration_t record = firmware_record(cal);
    const uint32_t n = record.nominal.joint_count;
    for (uint32_t i = 0; i < n; ++i) {
        record.max_correction[i] =
            record.nominal.joint_type[i] == RCAL_JOINT_PRISMATIC ? bounds.max_correction_prismatic
                                                                 : bounds.max_correction_revolute;
    }
    rcal_calibration_limits_t limits;
    limits.max_link_translation_m = bounds.max_link_translation_m;
    // A bound of half a turn or more limits nothing; the firmware's limits stay below it.
    limits.max_link_rotation_rad = std::min(bounds.max_link_rotation_rad, std::nextafter(kPi, 0.0));
    limits.max_correction_revolute = bounds.max_correction_revolute;
    limits.max_correction_prismatic = bounds.max_correction_prismatic;
    const rcal_status_t s = rcal_calibration_validate(&record, &record.nominal, record.model_hash, &limits);
    if (s == RCAL_E_BOUNDS) {
        throw InputError(cal_file + ": " + bound_broken(cal, bounds) + "; the controller would reject it");
    }
    if (s != RCAL_OK) {
        throw InputError(cal_file + ": the controller would reject this calibration (rcal_calibration_validate: " +
                         rcal_status_str(s) + ")");
    }
    // The message is the record as verified on the robot (rcal_params_t), with the
    // message's own bounds; the controller takes the tighter of them and its own.
    rcal_params_t m;
    std::memset(&m, 0, sizeof(m));
    if (!parse_utc_time(cal.created, &m.utime)) {
        throw InputError(cal_file + ": created '" + cal.created + "' is not an ISO 8601 UTC time");
    }
    m.calibration = record;
    std::memcpy(&m.calibration.sequence, &sequence, sizeof(m.calibration.sequence));
    m.max_link_translation_m = bounds.max_link_translation_m;
    m.max_link_rotation_rad = bounds.max_link_rotation_rad;
    return m;
}

std::vector<std::uint8_t> signed_calibration(const rcal_params_t& msg, const std::vector<std::uint8_t>& key)
{
    std::vector<std::uint8_t> bytes = encode_calibration(msg);
    rcal_hmac_key_t k;
    rcal_hmac_key_init(&k, key.data(), key.size());
    if (rcal_params_sign(&k, bytes.data(), bytes.size()) != RCAL_OK) {
        throw ComputeError("the encoded calibration has " + std::to_string(bytes.size()) + " bytes, not " +
                           std::to_string(RCAL_PARAMS_SIZE));
    }
    return bytes;
}

std::int64_t default_sequence()
{
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

CorrectionBounds correction_bounds(const Calibration& cal, const std::optional<double> max_link_translation,
                                   const std::optional<double> max_link_rotation,
                                   const std::optional<double> max_correction)
{
    const double length = length_unit_to_si(cal.length_unit);
    if (length == 0.0) {
        throw InputError("unknown length unit '" + cal.length_unit + "' in the calibration file");
    }
    const double angle = angle_unit_to_si(cal.angle_unit);
    if (angle == 0.0) {
        throw InputError("unknown angle unit '" + cal.angle_unit + "' in the calibration file");
    }
    CorrectionBounds bounds;
    if (max_link_translation) {
        bounds.max_link_translation_m = *max_link_translation * length;
    }
    if (max_link_rotation) {
        bounds.max_link_rotation_rad = *max_link_rotation * angle;
    }
    if (max_correction) {
        bounds.max_correction_revolute = *max_correction * angle;
        bounds.max_correction_prismatic = *max_correction * length;
    }
    return bounds;
}

std::string format_published(const std::string& cal_file, const Calibration& cal, const std::int64_t sequence,
                             const std::string& channel, const std::size_t bytes)
{
    return "published " + cal_file + " (" + cal.robot + ", model hash " + model_hash_text(cal.model_hash) +
           ") as sequence " + std::to_string(sequence) + " on " + channel + ": " + std::to_string(bytes) +
           " bytes, HMAC-SHA256 tagged\n";
}

}  // namespace rcal
