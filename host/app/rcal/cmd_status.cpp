// rcal status: prints the controller_status_t messages of the controllers (INTERFACE §3,
// §6), one line each or one JSON object per line.
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "controller/controller.hpp"
#include "controller/rt_loop.hpp"
#include "link/lcm_io.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal status [--lcm-url URL] [--channel RCAL_STATUS] [--count N] [--timeout S] [--json]";

std::string error_text(const std::int32_t status)
{
    return status == 0 ? "none" : rcal_status_str(static_cast<rcal_status_t>(status));
}

nlohmann::json to_json(const ControllerStatus& s, const std::string& channel)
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
    };
    if (s.tool_error_mean_mm >= 0.0) {
        j["tool_error_mm"] = {{"mean", s.tool_error_mean_mm}, {"max", s.tool_error_max_mm}};
    } else {
        j["tool_error_mm"] = nullptr;
    }
    return j;
}

std::string to_line(const ControllerStatus& s)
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

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"lcm-url", true, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default udpm://239.255.76.67:7667?ttl=0)"},
        {"channel", true, "channel of the status messages (default RCAL_STATUS)"},
        {"count", true, "exit 0 after N messages (default: run until interrupted)"},
        {"timeout", true, "exit 1 when no message came for S seconds (default 2)"},
        {"json", false, "one JSON object per message and line"},
    };
    const Args args("status", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Prints the rcalmsg.controller_status_t messages a controller (rcal-controller) sends\n"
            "at 10 Hz: the active calibration's sequence, calibrations accepted and rejected by\n"
            "reason (format, version, auth, replay, robot, invalid, other), the last rejection,\n"
            "loop ticks, missed deadlines, period, jitter and correction times, and with a\n"
            "simulated truth the tool-tip error. One line per message, or with --json one JSON\n"
            "object per line (keys: channel, utime, active_sequence, active_since_utime,\n"
            "model_hash, accepted, rejected{reason: n}, rejected_total, last_error,\n"
            "last_error_text, ticks, period_mean_us, jitter_p99_us, jitter_max_us,\n"
            "missed_deadlines, correction_mean_us, correction_max_us, tool_error_mm{mean, max}\n"
            "or null). Exit 0 after --count messages or on SIGINT, 1 on timeout or when LCM\n"
            "fails, 2 for bad usage.",
            specs);
        return 0;
    }
    args.expect_positional(0, 0, kUsage);
    const std::string channel = args.value_or("channel", kStatusChannel);
    if (channel.empty() || channel.size() > 63) {
        throw UsageError("--channel must have 1 to 63 characters");
    }
    const long count = args.integer("count").value_or(0);
    if (count < 0) {
        throw UsageError("--count must be positive (or 0: no limit)");
    }
    const double timeout = args.number("timeout").value_or(2.0);
    if (!(timeout > 0.0)) {
        throw UsageError("--timeout must be positive");
    }
    const bool json = args.flag("json");

    // SIGINT ends the listening with exit 0 (checked between LCM waits).
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    LcmBus bus(args.value_or("lcm-url", ""));
    long seen = 0;
    long bad = 0;
    bus.subscribe(channel, [&](const std::string& chan, const std::uint8_t* data, std::size_t size) {
        ControllerStatus s;
        if (!decode_status(data, size, &s)) {
            if (bad++ == 0) {
                std::cerr << "rcal: warning: a message on " << chan << " is not an rcalmsg.controller_status_t ("
                          << size << " bytes); skipped\n";
            }
            return;
        }
        if (count != 0 && seen >= count) {
            return;
        }
        ++seen;
        std::cout << (json ? to_json(s, chan).dump() : to_line(s)) << "\n" << std::flush;
    });
    std::int64_t last = monotonic_ns();
    const auto timeout_ns = static_cast<std::int64_t>(timeout * 1e9);
    for (;;) {
        const long before = seen;
        (void)bus.handle(50);
        if (count != 0 && seen >= count) {
            return 0;
        }
        const std::int64_t now = monotonic_ns();
        if (seen != before) {
            last = now;
        } else if (now - last >= timeout_ns) {
            char secs[32];
            std::snprintf(secs, sizeof(secs), "%g", timeout);
            throw ComputeError("no controller status on " + channel + " for " + secs +
                               " s (is rcal-controller running on this LCM URL?)");
        }
        const timespec none{0, 0};
        if (sigtimedwait(&signals, nullptr, &none) > 0) {
            return 0;
        }
    }
}

const RegisterCommand reg("status", run);

}  // namespace
}  // namespace rcal
