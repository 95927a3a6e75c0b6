#include "link/publish.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

#include "rcal/rcal_params.h"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

void put_chain(std::array<std::array<double, 12>, 9>& out, const rcal_model_t& m)
{
    for (uint32_t i = 0; i <= m.joint_count; ++i) {
        for (size_t k = 0; k < 9; ++k) {
            out[i][k] = m.link[i].R[k];
        }
        for (size_t k = 0; k < 3; ++k) {
            out[i][9 + k] = m.link[i].p[k];
        }
    }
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

CalibrationMessage calibration_message(const Calibration& cal, const std::int64_t sequence,
                                       const CorrectionBounds& bounds, const std::string& cal_file)
{
    const double all[] = {bounds.max_link_translation_m, bounds.max_link_rotation_rad, bounds.max_correction_rad,
                          bounds.max_correction_m};
    for (const double b : all) {
        if (!(b > 0.0) || !std::isfinite(b)) {
            throw InputError("correction bounds must be positive and finite");
        }
    }
    const LinkDeviation dev = link_deviation(cal.nominal, cal.calibrated);
    if (dev.translation_m > bounds.max_link_translation_m) {
        throw InputError(cal_file + ": the calibration moves link " + std::to_string(dev.translation_link) + " by " +
                         fmt("%.6g", dev.translation_m * 1e3) + " mm, more than the bound of " +
                         fmt("%.6g", bounds.max_link_translation_m * 1e3) +
                         " mm (--max-link-translation); the controller would reject it");
    }
    if (dev.rotation_rad > bounds.max_link_rotation_rad) {
        throw InputError(cal_file + ": the calibration turns link " + std::to_string(dev.rotation_link) + " by " +
                         fmt("%.6g", dev.rotation_rad * 180.0 / M_PI) + " deg, more than the bound of " +
                         fmt("%.6g", bounds.max_link_rotation_rad * 180.0 / M_PI) +
                         " deg (--max-link-rotation); the controller would reject it");
    }
    CalibrationMessage m;
    m.version = RCAL_PARAMS_VERSION;
    if (!parse_utc_time(cal.created, &m.utime)) {
        throw InputError(cal_file + ": created '" + cal.created + "' is not an ISO 8601 UTC time");
    }
    m.sequence = sequence;
    m.model_hash = cal.model_hash;
    m.joint_count = static_cast<int>(cal.nominal.joint_count);
    for (uint32_t i = 0; i < cal.nominal.joint_count; ++i) {
        m.joint_type[i] = cal.nominal.joint_type[i];
        m.max_correction[i] =
            cal.nominal.joint_type[i] == RCAL_JOINT_PRISMATIC ? bounds.max_correction_m : bounds.max_correction_rad;
        m.joint_min[i] = cal.joint_min[i];
        m.joint_max[i] = cal.joint_max[i];
    }
    m.task_dim = cal.task_dim;
    put_chain(m.nominal_link, cal.nominal);
    put_chain(m.calibrated_link, cal.calibrated);
    m.max_link_translation_m = bounds.max_link_translation_m;
    m.max_link_rotation_rad = bounds.max_link_rotation_rad;
    return m;
}

std::vector<std::uint8_t> signed_calibration(const CalibrationMessage& msg, const std::vector<std::uint8_t>& key)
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

}  // namespace rcal
