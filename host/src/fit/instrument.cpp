#include "fit/instrument.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "util/cli.hpp"
#include "util/enum_names.hpp"
#include "util/errors.hpp"

namespace rcal {

namespace {

const EnumName<Instrument> kInstruments[] = {{Instrument::Isotropic, "isotropic"},
                                             {Instrument::LaserTracker, "laser-tracker"}};

// u u^T and the distance of point from the tracker; u = 0 at the tracker itself.
double beam(const TrackerNoise& t, const Eigen::Vector3d& point, Eigen::Matrix3d& uu)
{
    const Eigen::Vector3d v = point - t.at;
    const double d = v.norm();
    uu = d > 0.0 ? Eigen::Matrix3d(v * v.transpose() / (d * d)) : Eigen::Matrix3d::Zero();
    return d;
}

// count comma-separated finite numbers of --option.
std::vector<double> numbers(const std::string& text, const std::string& option, const size_t count,
                            const char* what)
{
    const std::vector<std::string> items = split_comma_list(text, "--" + option);
    std::vector<double> out;
    for (const std::string& item : items) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
            throw UsageError("--" + option + ": '" + item + "' is not a number (" + what + ")");
        }
        out.push_back(v);
    }
    if (out.size() != count) {
        throw UsageError("--" + option + " takes " + std::to_string(count) + " numbers (" + what + "), not '" + text +
                         "'");
    }
    return out;
}

}  // namespace

void parse_tracker_options(const Instrument instrument, TrackerNoise& t, const std::optional<std::string>& at,
                           const std::optional<std::string>& radial, const std::optional<std::string>& angular)
{
    if (instrument != Instrument::LaserTracker && (at || radial || angular)) {
        throw UsageError("--tracker-at, --sigma-radial and --sigma-angular describe a laser tracker: give "
                         "--instrument laser-tracker");
    }
    if (at) {
        const std::vector<double> v = numbers(*at, "tracker-at", 3, "X,Y,Z in mm");
        t.at = Eigen::Vector3d(v[0], v[1], v[2]) * 1e-3;
    }
    if (radial) {
        const std::vector<double> v = numbers(*radial, "sigma-radial", 2, "A,B: A mm + B mm per m");
        t.radial_a = v[0] * 1e-3;
        t.radial_b = v[1] * 1e-3;
    }
    if (angular) {
        const std::vector<double> v = numbers(*angular, "sigma-angular", 2, "A,B: A mm + B mm per m");
        t.angular_a = v[0] * 1e-3;
        t.angular_b = v[1] * 1e-3;
    }
    std::string why;
    if (!t.validate(&why)) {
        throw UsageError(why);
    }
}

Instrument parse_instrument(const std::string& text)
{
    if (const auto i = enum_value(kInstruments, text)) {
        return *i;
    }
    throw UsageError("unknown instrument '" + text + "' (" + enum_choices(kInstruments) + ")");
}

const char* instrument_name(const Instrument i) { return enum_name(kInstruments, i); }

Eigen::Matrix3d TrackerNoise::covariance(const Eigen::Vector3d& point) const
{
    Eigen::Matrix3d uu;
    const double d = beam(*this, point, uu);
    const double sr = d > 0.0 ? radial(d) : std::max(radial(0.0), across(0.0));
    const double st = d > 0.0 ? across(d) : sr;
    return sr * sr * uu + st * st * (Eigen::Matrix3d::Identity() - uu);
}

Eigen::Matrix3d TrackerNoise::whitening(const Eigen::Vector3d& point) const
{
    Eigen::Matrix3d uu;
    const double d = beam(*this, point, uu);
    const double sr = d > 0.0 ? radial(d) : std::max(radial(0.0), across(0.0));
    const double st = d > 0.0 ? across(d) : sr;
    return uu / sr + (Eigen::Matrix3d::Identity() - uu) / st;
}

bool TrackerNoise::validate(std::string* why) const
{
    const auto fail = [why](const std::string& w) {
        if (why != nullptr) {
            *why = w;
        }
        return false;
    };
    if (!at.allFinite()) {
        return fail("the tracker's position is not finite");
    }
    if (!(radial_a > 0.0) || !(angular_a > 0.0) || !std::isfinite(radial_a + angular_a)) {
        return fail("the tracker's constant sigmas (--sigma-radial A, --sigma-angular A) must be > 0");
    }
    if (!(radial_b >= 0.0) || !(angular_b >= 0.0) || !std::isfinite(radial_b + angular_b)) {
        return fail("the tracker's sigmas per metre (--sigma-radial B, --sigma-angular B) must be >= 0");
    }
    return true;
}

}  // namespace rcal
