// rcal-controller: a Linux controller process for one robot (INTERFACE §3, §6). Takes
// authenticated calibrations over LCM into the running fixed-rate loop, corrects every
// joint target with them, publishes the corrected commands and, at 10 Hz, its status;
// a summary on stdout when it stops (SIGINT, SIGTERM, --duration).
#include <signal.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "controller/controller.hpp"
#include "controller/controller_runtime.hpp"
#include "controller/rt_loop.hpp"
#include "link/key_file.hpp"
#include "link/lcm_io.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {
namespace {

const char* const kUsage =
    "rcal-controller ROBOT.yaml [--lcm-url URL] [--key KEYFILE] [--rate HZ] [--max-correction-rate RAD_PER_S]\n"
    "       [--duration S]\n"
    "       [--channel RCAL_CALIBRATION] [--status-channel RCAL_STATUS] [--command-channel RCAL_COMMAND]\n"
    "       [--target-channel NAME] [--truth CALIB.yaml] [--priority N] [...]";

const char* const kSummary =
    "Runs a controller for the robot of ROBOT.yaml: a fixed-rate loop (absolute deadlines on\n"
    "CLOCK_MONOTONIC, SCHED_FIFO and locked memory where permitted) that every tick takes the\n"
    "joint target - the built-in trajectory (every joint a slow sine, within its limits,\n"
    "about a home away from singularities) or the latest rcalmsg.joint_target_t of\n"
    "--target-channel - corrects it with the active calibration (rcal_correct_joints, the\n"
    "firmware library) and publishes the command as a joint_command_t. Calibrations\n"
    "arrive as rcalmsg.calibration_t on --channel, as `rcal publish` sends them; one is\n"
    "taken into the running loop only if it is whole, tagged with the pre-shared key,\n"
    "newer than the active one, made for this robot (model hash) and within the limits\n"
    "below; anything else is counted by reason and changes nothing.\n"
    "At 10 Hz it publishes rcalmsg.controller_status_t on --status-channel (read it with\n"
    "`rcal status`). With --truth CALIB.yaml the calibrated chain of that file is taken as\n"
    "the simulated TRUE robot, and the status carries its tool-tip error |p_true(q_c) -\n"
    "p_nom(q_d)|: watch it drop when a calibration takes over.\n"
    "Stops on SIGINT or SIGTERM, or after --duration, and prints a summary on stdout.\n"
    "Exit 0 after a clean stop, 2 for bad usage or input files, 1 when LCM fails.\n"
    "UDP multicast LCM leaves the machine unless kept local: use ttl=0 (and a private\n"
    "network namespace for tests), or memq:// within one process.";

double positive(const Args& args, const std::string& name, const double fallback)
{
    const auto v = args.number(name);
    if (v && !(*v > 0.0)) {
        throw UsageError("--" + name + " must be positive");
    }
    return v.value_or(fallback);
}

std::string channel_option(const Args& args, const std::string& name, const std::string& fallback)
{
    const std::string c = args.value_or(name, fallback);
    if (c.size() > 63 || (c.empty() && !fallback.empty())) {
        throw UsageError("--" + name + " must have 1 to 63 characters");
    }
    return c;
}

rcal_calibration_limits_t limits_option(const Args& args, const Robot& robot)
{
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    const double length = robot.units.length_to_si;
    const double angle = robot.units.angle_to_si;
    if (const auto v = args.number("max-link-translation")) {
        limits.max_link_translation_m = *v * length;
    }
    if (const auto v = args.number("max-link-rotation")) {
        limits.max_link_rotation_rad = *v * angle;
    }
    if (const auto v = args.number("max-correction")) {
        limits.max_correction_revolute = *v * angle;
        limits.max_correction_prismatic = *v * length;
    }
    if (rcal_calibration_limits_validate(&limits) != RCAL_OK) {
        throw UsageError("--max-link-translation, --max-link-rotation and --max-correction must be positive, "
                         "the rotation below 180 deg");
    }
    return limits;
}

int run(const std::vector<std::string>& argv)
{
    rcal_calibration_limits_t d;  // the firmware's defaults, printed from their one home
    rcal_calibration_limits_init(&d);
    const std::vector<OptionSpec> specs = {
        {"lcm-url", true, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default udpm://239.255.76.67:7667?ttl=0)"},
        {"key", true, "pre-shared key file, hex digits as for rcal publish (default: $RCAL_KEY_FILE)"},
        {"rate", true, "loop rate [Hz] (default 1000)"},
        {"max-correction-rate", true,
         std::string("the fastest a joint's correction may change [rad/s; m/s for a "
                     "prismatic joint] (default ") +
             fmt("%g", default_max_correction_rate()) + ", the firmware's)"},
        {"duration", true, "stop after S seconds (default: run until SIGINT or SIGTERM)"},
        {"channel", true, "channel of the calibrations (default RCAL_CALIBRATION)"},
        {"status-channel", true, "channel of the 10 Hz controller_status_t (default RCAL_STATUS)"},
        {"status-rate", true, "status messages per second (default 10)"},
        {"command-channel", true, "channel of the joint_command_t of every tick (default RCAL_COMMAND)"},
        {"no-commands", false, "publish no joint commands"},
        {"target-channel", true, "follow the joint_target_t of this channel (default: the built-in trajectory)"},
        {"truth", true, "calibration file whose calibrated chain is the simulated TRUE robot (tool error in the status)"},
        {"priority", true, "SCHED_FIFO priority of the loop, 1-99, 0 for normal scheduling (default 80)"},
        {"no-mlock", false, "do not lock the process's memory (mlockall)"},
        {"max-link-translation", true, "largest |p_cal - p_nom| per link it accepts, robot length units (default " +
                                           fmt("%g", static_cast<double>(d.max_link_translation_m) * 1e3) + " mm)"},
        {"max-link-rotation", true, "largest rotation of a calibrated link it accepts, robot angle units (default " +
                                        fmt("%g", static_cast<double>(d.max_link_rotation_rad) * kDegPerRad) + " deg)"},
        {"max-correction", true, "largest correction per joint, robot units: angle for R, length for P (default " +
                                     fmt("%g", static_cast<double>(d.max_correction_revolute) * kDegPerRad) +
                                     " deg / " + fmt("%g", static_cast<double>(d.max_correction_prismatic) * 1e3) +
                                     " mm); a message's smaller bounds win"},
        {"max-joint-step", true, "deprecated spelling of --max-correction", {}, "max-correction"},
        {"quiet", false, "no line on stderr per received calibration"},
    };
    const Args args("rcal-controller", specs, argv);
    if (args.help()) {
        std::cout << format_help(kUsage, kSummary, specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const Robot robot = load_robot(args.positional()[0]);
    const LinkKey key = find_link_key(args.value_or("key", ""));
    if (key.exposed) {
        std::cerr << "rcal-controller: warning: key file " << key.file << " is readable by others (chmod 600 it)\n";
    }
    RuntimeOptions options;
    options.rate_hz = positive(args, "rate", kDefaultLoopRateHz);
    options.status_hz = positive(args, "status-rate", 10.0);
    options.calibration_channel = channel_option(args, "channel", kCalibrationChannel);
    options.status_channel = channel_option(args, "status-channel", kStatusChannel);
    options.command_channel = args.flag("no-commands") ? "" : channel_option(args, "command-channel", "RCAL_COMMAND");
    options.target_channel = channel_option(args, "target-channel", "");
    options.verbose = !args.flag("quiet");
    options.lock_memory = !args.flag("no-mlock");
    const long priority = args.integer("priority").value_or(80);
    if (priority < 0 || priority > 99) {
        throw UsageError("--priority must be 0 (normal scheduling) to 99");
    }
    options.priority = static_cast<int>(priority);
    const double duration = args.number("duration").value_or(0.0);
    if (duration < 0.0) {
        throw UsageError("--duration must be positive (or 0: until a signal)");
    }
    const rcal_calibration_limits_t limits = limits_option(args, robot);
    const std::optional<double> max_rate = args.number("max-correction-rate");
    if (max_rate && !(*max_rate > 0.0)) {
        throw UsageError("--max-correction-rate must be a positive number of rad/s (m/s for a prismatic joint)");
    }

    // A rate limit too small to represent per tick: InputError, exit 2.
    Controller controller(robot, key.bytes, limits, !options.target_channel.empty(), options.rate_hz, max_rate);
    std::unique_ptr<ToolError> truth;
    if (const auto truth_file = args.value("truth")) {
        const Calibration cal = load_calibration(*truth_file);
        check_calibration_matches(cal, robot, *truth_file);
        // The record's chains are in the robot's frame, where the loop's targets are.
        truth = std::make_unique<ToolError>(controller.nominal(), cal.calibrated);
    }

    // SIGINT and SIGTERM are taken by sigtimedwait below, on this thread only: every
    // thread started from here inherits the blocked mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    const std::string url = args.value_or("lcm-url", "");
    LcmBus bus(url);
    ControllerRuntime runtime(controller, bus, options, std::move(truth), stderr);
    runtime.start();
    const std::int64_t started = monotonic_ns();
    while (!runtime.running() && !runtime.failed() && monotonic_ns() - started < 2'000'000'000) {
        const timespec ms{0, 1'000'000};
        nanosleep(&ms, nullptr);
    }
    const RealtimeSetup rt = runtime.realtime();
    std::fprintf(stderr,
                 "rcal-controller: %s (model hash %s), %d joints, %.0f Hz on LCM %s: calibrations on %s, status on %s, "
                 "commands %s%s; %s\n",
                 robot.name.c_str(), model_hash_text(controller.model_hash()).c_str(), controller.joint_count(),
                 options.rate_hz, url.empty() ? (std::getenv("LCM_DEFAULT_URL") != nullptr ? std::getenv("LCM_DEFAULT_URL")
                                                                        : "(LCM's default URL)")
                                 : url.c_str(), options.calibration_channel.c_str(),
                 options.status_channel.c_str(),
                 options.command_channel.empty() ? "not published" : ("on " + options.command_channel).c_str(),
                 options.target_channel.empty() ? ", built-in trajectory"
                                                : (", targets from " + options.target_channel).c_str(),
                 rt.describe().c_str());

    int code = 0;
    for (;;) {
        const timespec tick{0, 50'000'000};
        const int sig = sigtimedwait(&signals, nullptr, &tick);
        if (sig == SIGINT || sig == SIGTERM) {
            std::fprintf(stderr, "rcal-controller: %s, stopping\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
            break;
        }
        if (runtime.failed()) {
            std::fprintf(stderr, "rcal-controller: error: %s\n", runtime.error().c_str());
            code = 1;
            break;
        }
        if (duration > 0.0 && static_cast<double>(monotonic_ns() - started) * 1e-9 >= duration) {
            break;
        }
    }
    runtime.stop();
    SummaryInfo info;
    info.robot = robot.name;
    info.model_hash = controller.model_hash();
    info.rate_hz = options.rate_hz;
    info.change_limit = controller.correction_change_limit();
    info.realtime = rt.describe();
    info.command_channel = options.command_channel;
    info.commands = runtime.commands_published();
    info.dropped = runtime.dropped();
    info.truth = args.value("truth").has_value();
    std::cout << format_summary(info, runtime.totals(), controller.link_counters()) << std::flush;
    return code;
}

}  // namespace
}  // namespace rcal

int main(int argc, char** argv)
{
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (!args.empty() && args[0] == "--version") {
        std::cout << "rcal-controller " << RCAL_VERSION_STRING << "\n";
        return 0;
    }
    try {
        return rcal::run(args);
    } catch (const rcal::InputError& e) {
        std::cerr << "rcal-controller: error: " << e.what() << "\n";
        return 2;
    } catch (const rcal::UsageError& e) {
        std::cerr << "rcal-controller: error: " << e.what() << "\n";
        return 2;
    } catch (const rcal::ComputeError& e) {
        std::cerr << "rcal-controller: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "rcal-controller: error: internal: " << e.what() << "\n";
        return 1;
    }
}
