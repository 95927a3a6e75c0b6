// rcal status: prints the controller_status_t messages of the controllers (INTERFACE §3,
// §6), one line each or one JSON object per line.
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <string>

#include "command.hpp"
#include "controller/rt_loop.hpp"
#include "controller/status_report.hpp"
#include "link/lcm_io.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal status [--lcm-url URL] [--channel RCAL_STATUS] [--count N] [--timeout S] [--json]";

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
        std::cout << (json ? status_json(s, chan) : status_line(s)) << "\n" << std::flush;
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
