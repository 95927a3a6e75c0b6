// rcal eval: the errors of a calibration (or of the nominal chain) on a data set,
// predicted by the firmware FK of the compiled chain, as the statistics of INTERFACE §4.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "command.hpp"
#include "data/dataset.hpp"
#include "data/registration.hpp"
#include "data/split.hpp"
#include "fit/statistics.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal eval ROBOT.yaml CALIB.yaml|nominal DATA.csv [--json]";

// The nominal chain; with `base: auto` its measurement frame registered first on the
// data's tool points (the cal rows when the data has a set column), and said so.
rcal_model_t nominal_model(const Robot& robot, const Dataset& data)
{
    rcal_model_t model = nominal_chain(robot).compile();
    if (!robot.base_auto) {
        return model;
    }
    std::vector<size_t> on;
    if (data.has_set) {
        on = split_by_set_column(data).calibration;
    }
    RigidRegistration reg;
    model = register_base(model, data, on, &reg);
    const Eigen::Isometry3d base = from_firmware(model.link[0]);
    const Eigen::Vector3d p = base.translation() / robot.units.length_to_si;
    const Eigen::Vector3d rpy = matrix_to_rpy(base.linear()) / robot.units.angle_to_si;
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "rcal: note: %s has base: auto; registered it on %zu tool points (Horn/Kabsch): "
                  "xyz [%.3f, %.3f, %.3f] %s, rpy [%.4f, %.4f, %.4f] %s, rms %.3f mm\n",
                  robot.source.c_str(), on.empty() ? data.poses.size() : on.size(), p.x(), p.y(), p.z(),
                  robot.units.length.c_str(), rpy.x(), rpy.y(), rpy.z(), robot.units.angle.c_str(), reg.rms * 1e3);
    std::cerr << buf;
    return model;
}

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {{"json", false, "print one JSON statistics block instead of the table"}};
    const Args args("eval", specs, argv);
    if (args.help()) {
        std::cout << format_help(kUsage,
                                 "Prints the errors of a calibration (or of the nominal chain, 'nominal') on a\n"
                                 "data set: tool position, and tool axis / orientation where measured;\n"
                                 "mean, sample s.dev., max and rms, in mm and deg. Predictions come from the\n"
                                 "compiled chain and the firmware's FK. With base: auto, 'nominal' first\n"
                                 "registers the base on the data (Horn/Kabsch on the tool points).",
                                 specs);
        return 0;
    }
    args.expect_positional(3, 3, kUsage);
    const Robot robot = load_robot(args.positional()[0]);
    const std::string& which = args.positional()[1];
    const Dataset data = load_dataset(args.positional()[2], robot);
    rcal_model_t model{};
    std::string label;
    if (which == "nominal") {
        model = nominal_model(robot, data);
        label = "nominal";
    } else {
        const Calibration cal = load_calibration(which);
        check_calibration_matches(cal, robot, which);
        model = measurement_chain(cal);
        label = "calibrated";
    }
    const PoseErrors errors = compute_pose_errors(model, data);
    const Statistics all = summarize(errors);
    if (args.flag("json")) {
        std::cout << statistics_json(all).dump(2) << "\n";
        return 0;
    }
    std::cout << robot.name << " (" << robot.joint_string() << ", G = " << robot.G() << "): " << label
              << " chain on " << data.file << "\n"
              << format_statistics(all);
    if (data.has_set) {
        const Split split = split_by_set_column(data);
        TableRow row;
        row.label = label;
        row.calibration = summarize(errors, split.calibration);
        row.control = summarize(errors, split.control);
        row.complete = all;
        std::cout << "\nby the data's set column:\n" << format_tables({row});
    }
    return 0;
}

const RegisterCommand reg("eval", run);

}  // namespace
}  // namespace rcal
