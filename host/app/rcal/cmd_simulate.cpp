// rcal simulate: a synthetic data set with known errors (INTERFACE §3): a true robot
// (random errors of an error model, or a calibration file), configurations uniform
// within the joint limits, encoder and measurement noise, deterministic per --seed.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "calibration/simulated_truth.hpp"
#include "command.hpp"
#include "data/dataset.hpp"
#include "data/simulate.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {
namespace {

const char* const kUsage =
    "rcal simulate ROBOT.yaml -n K [--approach edh|inc|modinc] [--error-length MM] [--error-angle DEG]\n"
    "              [--truth-in CALIB] [--noise-joint DEG] [--noise-joint-length MM] [--noise-position MM]\n"
    "              [--noise-angle DEG] [--seed S] -o DATA.csv [--truth-out CALIB.yaml]";

using D = SimulateDefaults;

// " (default X)" for the option list.
std::string deflt(const double v) { return " (default " + fmt("%g", v) + ")"; }

double option(const Args& args, const std::string& name, const double fallback, const double to_si)
{
    const double v = args.number(name).value_or(fallback);
    if (!(v >= 0.0)) {
        throw UsageError("--" + name + " must be >= 0, not " + std::to_string(v));
    }
    return v * to_si;
}

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"n", true, "number of poses K (required)"},
        {"approach", true, std::string("edh | inc | modinc: the error model of the true robot (default ") +
                               approach_name(D::approach) + ")"},
        {"error-length", true, "std of each translation error of the true robot, mm" + deflt(D::error_length_mm)},
        {"error-angle", true, "std of each rotation error of the true robot, deg" + deflt(D::error_angle_deg)},
        {"truth-in", true, "use this calibration file's calibrated chain as the true robot instead"},
        {"noise-joint", true, "std of the noise on each recorded revolute joint, deg" + deflt(D::noise_joint_deg)},
        {"noise-joint-length", true,
         "std of the noise on each recorded prismatic joint, mm" + deflt(D::noise_joint_length_mm)},
        {"noise-position", true, "std of the noise on each measured coordinate, mm" + deflt(D::noise_position_mm)},
        {"noise-angle", true,
         "std of the noise on the measured axis / orientation per axis, deg" + deflt(D::noise_angle_deg)},
        {"seed", true, "seed of every random draw" + deflt(D::seed)},
        {"o", true, "the data file to write (required)"},
        {"truth-out", true, "also write the true robot as a calibration file (std 0, solver simulate)"},
    };
    const Args args("simulate", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Writes K simulated measurements of a robot with known errors. The true robot is\n"
            "the chosen approach's error model with every parameter error drawn from\n"
            "N(0, --error-length) (translations) or N(0, --error-angle) (rotations), or the\n"
            "calibrated chain of --truth-in. Per pose: joint values uniform within the\n"
            "limits, the true pose by the firmware FK, recorded joints = true + N(0,\n"
            "--noise-joint), measured point = true + N(0, --noise-position) per coordinate,\n"
            "the measured axis (G = 5) or orientation (G = 6) turned by N(0, --noise-angle)\n"
            "about each axis perpendicular to it (each world axis). Dime-style pose\n"
            "matching data (known poses, noisy encoders): --noise-position 0 --noise-angle 0\n"
            "--noise-joint 0.018. The same seed gives the same file on every machine.\n"
            "DATA.csv has an id column (1..K) and no set column (fit --control splits it).",
            specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const auto n = args.integer("n");
    if (!n || *n < 1 || *n > 100000000) {
        throw UsageError("-n K (the number of poses, 1 or more) is required");
    }
    const auto out = args.value("o");
    if (!out) {
        throw UsageError("-o DATA.csv is required");
    }
    const long seed_in = args.integer("seed").value_or(D::seed);
    if (seed_in < 0) {
        throw UsageError("--seed must be >= 0");
    }
    const auto seed = static_cast<std::uint64_t>(seed_in);
    const Robot robot = load_robot(args.positional()[0]);
    const Approach approach = parse_approach(args.value_or("approach", approach_name(D::approach)));

    SimulationOptions so;
    so.poses = static_cast<int>(*n);
    so.seed = seed;
    so.noise_joint = option(args, "noise-joint", D::noise_joint_deg, kRadPerDeg);
    so.noise_joint_length = option(args, "noise-joint-length", D::noise_joint_length_mm, 1e-3);
    so.noise_position = option(args, "noise-position", D::noise_position_mm, 1e-3);
    so.noise_angle = option(args, "noise-angle", D::noise_angle_deg, kRadPerDeg);

    SimulatedTruth truth;
    if (const auto in = args.value("truth-in")) {
        if (args.value("error-length") || args.value("error-angle") || args.value("approach")) {
            throw UsageError("--truth-in fixes the true robot: --approach, --error-length and --error-angle do not apply");
        }
        truth = truth_from_file(robot, *in);
    } else {
        const double error_length = option(args, "error-length", D::error_length_mm, 1e-3);
        const double error_angle = option(args, "error-angle", D::error_angle_deg, kRadPerDeg);
        truth = draw_truth(robot, approach, error_length, error_angle, seed);
    }
    Dataset data = simulate_poses(robot, truth.chain, so);
    data.file = *out;
    char noise[200];
    std::snprintf(noise, sizeof(noise), "noise: joints %g deg / %g mm, position %g mm, angle %g deg (one sigma)",
                  so.noise_joint / kRadPerDeg, so.noise_joint_length * 1e3, so.noise_position * 1e3, so.noise_angle / kRadPerDeg);
    const std::vector<std::string> comments = {
        "rcal simulate " + robot.source + " -n " + std::to_string(*n) + " --seed " + std::to_string(seed),
        truth.what, noise};
    save_dataset(*out, data, robot, comments);
    if (const auto t = args.value("truth-out")) {
        save_calibration(*t, truth.calibration);
    }
    return 0;
}

const RegisterCommand reg("simulate", run);

}  // namespace
}  // namespace rcal
