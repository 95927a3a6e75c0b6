#include "controller/status_report.hpp"

#include <cstdint>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "controller/controller.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"

namespace rcal {

namespace {

std::string error_text(const std::int32_t status)
{
    return status == 0 ? "none" : rcal_status_str(static_cast<rcal_status_t>(status));
}

}  // namespace

std::string status_json(const ControllerStatus& s, const std::string& channel)
{
    nlohmann::json rejected = nlohmann::json::object();
    std::int64_t total = 0;
    for (size_t i = 0; i < 8; ++i) {
        rejected[reject_reason_names()[i]] = s.rejected[i];
        total += s.rejected[i];
    }
    nlohmann::json j = {
        {"channel", channel},
        {"version", s.version},
        {"utime", s.utime},
        {"active_sequence", s.active_sequence},
        {"active_since_utime", s.active_since_utime},
        {"model_hash", model_hash_text(s.model_hash)},
        {"accepted", s.accepted},
        {"rejected", rejected},
        {"rejected_total", total},
        {"last_error", s.last_error},
        {"last_error_text", error_text(s.last_error)},
        {"ticks", s.ticks},
        {"period_mean_us", s.period_mean_us},
        {"jitter_p99_us", s.jitter_p99_us},
        {"jitter_max_us", s.jitter_max_us},
        {"missed_deadlines", s.missed_deadlines},
        {"correction_mean_us", s.correction_mean_us},
        {"correction_max_us", s.correction_max_us},
        {"correction_change_max", s.correction_change_max},
        {"correction_change_limit", s.correction_change_limit},
    };
    if (s.tool_error_mean_mm >= 0.0) {
        j["tool_error_mm"] = {{"mean", s.tool_error_mean_mm}, {"max", s.tool_error_max_mm}};
    } else {
        j["tool_error_mm"] = nullptr;
    }
    return j.dump();
}

std::string status_line(const ControllerStatus& s)
{
    std::string rejected;
    std::int64_t total = 0;
    for (size_t i = 0; i < 8; ++i) {
        total += s.rejected[i];
        if (s.rejected[i] != 0) {
            rejected += std::string(rejected.empty() ? "" : " ") + reject_reason_names()[i] + " " +
                        std::to_string(s.rejected[i]);
        }
    }
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "%s seq %lld accepted %lld rejected %lld%s%s%s last_error %s ticks %lld missed %lld period %.2f us "
                  "jitter p99 %.1f max %.1f us correction %.2f max %.2f us",
                  model_hash_text(s.model_hash).c_str(), static_cast<long long>(s.active_sequence),
                  static_cast<long long>(s.accepted), static_cast<long long>(total), rejected.empty() ? "" : " (",
                  rejected.c_str(), rejected.empty() ? "" : ")", error_text(s.last_error).c_str(),
                  static_cast<long long>(s.ticks), static_cast<long long>(s.missed_deadlines), s.period_mean_us,
                  s.jitter_p99_us, s.jitter_max_us, s.correction_mean_us, s.correction_max_us);
    std::string line = buf;
    std::snprintf(buf, sizeof(buf), " change %.3g mrad/tick (limit %.3g)", 1e3 * s.correction_change_max,
                  1e3 * s.correction_change_limit);
    line += buf;
    if (s.active_sequence != 0 && s.active_since_utime != 0) {
        line += " active since " + utc_text(s.active_since_utime);
        // rcal publish's default sequence is its time of sending [us]: then the
        // difference is the take-over time.
        const std::int64_t after = s.active_since_utime - s.active_sequence;
        if (after >= 0 && after < 3'600'000'000) {
            std::snprintf(buf, sizeof(buf), " (%.1f ms after the publish)", static_cast<double>(after) * 1e-3);
            line += buf;
        }
    }
    if (s.tool_error_mean_mm >= 0.0) {
        std::snprintf(buf, sizeof(buf), " tool error %.3g max %.3g mm", s.tool_error_mean_mm, s.tool_error_max_mm);
        line += buf;
    }
    return line;
}

}  // namespace rcal
