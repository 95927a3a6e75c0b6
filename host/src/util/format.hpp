// Small helpers every stage and command shares: the degree/radian factors, a number
// through a printf format, and the seconds since a point of the steady clock.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace rcal {

constexpr double kRadPerDeg = 0.017453292519943295;               ///< pi / 180
constexpr double kDegPerRad = 57.295779513082320876798154814105;  ///< 180 / pi

/// One number through a printf format ("%.3f"); at most 63 characters.
inline std::string fmt(const char* printf_format, const double v)
{
    char buf[64];
    std::snprintf(buf, sizeof(buf), printf_format, v);
    return buf;
}

using Clock = std::chrono::steady_clock;

/// Seconds from t to now.
inline double since(const Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace rcal
