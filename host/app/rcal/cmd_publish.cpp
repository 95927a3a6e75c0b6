// rcal publish: sends a calibration over LCM to the controllers (INTERFACE §3, §6).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "calibration/calibration_file.hpp"
#include "command.hpp"
#include "link/key_file.hpp"
#include "link/lcm_io.hpp"
#include "link/publish.hpp"
#include "rcal/rcal_params.h"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage =
    "rcal publish CALIB.yaml [--lcm-url URL] [--channel RCAL_CALIBRATION] [--key KEYFILE] [--sequence N]";

std::int64_t sequence_option(const Args& args)
{
    const auto v = args.value("sequence");
    if (!v) {
        return default_sequence();
    }
    errno = 0;
    char* end = nullptr;
    const long long n = std::strtoll(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || errno == ERANGE || n < 1) {
        throw UsageError("--sequence wants an integer from 1 to 9223372036854775807, not '" + *v + "'");
    }
    return static_cast<std::int64_t>(n);
}

int run(const std::vector<std::string>& argv)
{
    const CorrectionBounds d;
    const std::vector<OptionSpec> specs = {
        {"lcm-url", true, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default udpm://239.255.76.67:7667?ttl=0)"},
        {"channel", true, "channel to publish on (default RCAL_CALIBRATION)"},
        {"key", true, "pre-shared key file, hex digits (default: $RCAL_KEY_FILE)"},
        {"sequence", true, "sequence number, > the controller's (default: now in us since 1970)"},
        {"max-link-translation", true, "bound on |p_cal - p_nom| per link, file length units (default " +
                                           fmt("%g", d.max_link_translation_m * 1e3) + " mm)"},
        {"max-link-rotation", true, "bound on the rotation between calibrated and nominal link, file angle units "
                                    "(default " + fmt("%g", d.max_link_rotation_rad / kRadPerDeg) + " deg)"},
        {"max-correction", true, "bound on |q_corrected - q_target| per joint, file units: angle for R, length "
                                 "for P (default " + fmt("%g", d.max_correction_revolute / kRadPerDeg) + " deg / " +
                                 fmt("%g", d.max_correction_prismatic * 1e3) + " mm)"},
        {"max-joint-step", true, "deprecated spelling of --max-correction", {}, "max-correction"},
    };
    const Args args("publish", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Sends the calibration in CALIB.yaml to the controllers over LCM, as one\n"
            "rcalmsg.calibration_t tagged with HMAC-SHA256 under the pre-shared key. A\n"
            "controller takes it only if the tag is right, the sequence is newer than the\n"
            "one it uses and the model hash is its robot's. The default sequence is the\n"
            "current time in us, so a later publish wins; give --sequence N to choose.\n"
            "Key file: 16 to 64 bytes as hex digits (blanks and '#' comment lines\n"
            "ignored), e.g. made with: od -An -tx1 -N32 /dev/urandom > rcal.key\n"
            "Exit 2 for a bad calibration or key file, 1 when LCM cannot be created.",
            specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const std::string cal_file = args.positional()[0];
    const std::string channel = args.value_or("channel", kCalibrationChannel);
    if (channel.empty() || channel.size() > 63) {
        throw UsageError("--channel must have 1 to 63 characters");
    }
    const std::int64_t sequence = sequence_option(args);
    const LinkKey key = find_link_key(args.value_or("key", ""));
    const Calibration cal = load_calibration(cal_file);
    if (key.exposed) {
        std::cerr << "rcal: warning: key file " << key.file << " is readable by others (chmod 600 it)\n";
    }
    const CorrectionBounds bounds = correction_bounds(cal, args.number("max-link-translation"),
                                                      args.number("max-link-rotation"), args.number("max-correction"));
    const rcal_params_t msg = calibration_message(cal, sequence, bounds, cal_file);
    const std::vector<std::uint8_t> bytes = signed_calibration(msg, key.bytes);

    LcmBus bus(args.value_or("lcm-url", ""));
    bus.publish(channel, bytes);
    std::cout << format_published(cal_file, cal, sequence, channel, bytes.size());
    return 0;
}

const RegisterCommand reg("publish", run);

}  // namespace
}  // namespace rcal
