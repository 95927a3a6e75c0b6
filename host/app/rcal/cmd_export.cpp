// rcal export: a calibration as a URDF for the robot's other tools (INTERFACE §3).
#include <iostream>

#include "calibration/calibration_file.hpp"
#include "calibration/export.hpp"
#include "command.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal export ROBOT.yaml CALIB.yaml (--urdf OUT.urdf [--with-registration] | --dh OUT.yaml)";

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"urdf", true, "write the calibrated URDF here"},
        {"dh", true, "write the calibrated chain as a D&H robot YAML here"},
        {"with-registration", false, "add the fit's measurement frame as a link 'world' with a fixed joint"}};
    const Args args("export", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Writes the robot's URDF with the calibrated kinematics: each movable joint's <origin>\n"
            "on the chain base_link -> tip_link and the fixed joint into tip_link rewritten so that\n"
            "the URDF's forward kinematics equals the calibrated chain for the same joint readings\n"
            "(joint offsets folded in), everything else of the file kept. For a D&H description, a\n"
            "URDF generated from the calibrated chain (base_link, link1..n, flange, tool0).\n"
            "--dh writes the calibrated chain as an rcal robot YAML in D&H instead, with Hayati's beta\n"
            "on each link whose axes are parallel (the ED&H parameters); base and tool carry the rest.",
            specs);
        return 0;
    }
    args.expect_positional(2, 2, kUsage);
    const auto urdf_path = args.value("urdf");
    const auto dh_path = args.value("dh");
    if (static_cast<bool>(urdf_path) == static_cast<bool>(dh_path) || (urdf_path && urdf_path->empty()) ||
        (dh_path && dh_path->empty()) || (dh_path && args.flag("with-registration"))) {
        throw UsageError("rcal export needs one of --urdf OUT.urdf or --dh OUT.yaml; usage: " + std::string(kUsage));
    }
    const Robot robot = load_robot(args.positional()[0]);
    const std::string& cal_file = args.positional()[1];
    const Calibration cal = load_calibration(cal_file);
    check_calibration_matches(cal, robot, cal_file);
    const std::string& out_path = dh_path ? *dh_path : *urdf_path;
    const ExportedFile out = dh_path ? export_dh(robot, cal, cal_file)
                                     : export_urdf(robot, cal, args.flag("with-registration"), cal_file);
    write_file_atomic(out_path, out.text);
    std::cout << "wrote " << out_path << ": " << robot.name << " (" << robot.joint_string() << ")"
              << (dh_path ? " as a D&H table" : "") << " with calibration " << cal_file << "\n";
    for (const std::string& note : out.notes) {
        std::cout << "  " << note << "\n";
    }
    return 0;
}

const RegisterCommand reg("export", run);

}  // namespace
}  // namespace rcal
