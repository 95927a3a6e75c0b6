// rcal eval: the errors of a calibration (or of the nominal chain) on a data set,
// predicted by the firmware FK of the compiled chain, as the statistics of INTERFACE §4.
#include <iostream>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "command.hpp"
#include "data/dataset.hpp"
#include "data/registration.hpp"
#include "fit/statistics.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal eval ROBOT.yaml CALIB.yaml|nominal DATA.csv [--json]";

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
        std::string note;
        model = nominal_in_measurement_frame(robot, data, &note);
        std::cerr << note;
        label = "nominal";
    } else {
        const Calibration cal = load_calibration(which);
        check_calibration_matches(cal, robot, which);
        model = measurement_chain(cal);
        label = "calibrated";
    }
    const PoseErrors errors = compute_pose_errors(model, data);
    if (args.flag("json")) {
        std::cout << statistics_json(summarize(errors)).dump(2) << "\n";
        return 0;
    }
    std::cout << format_eval(robot, label, data, errors);
    return 0;
}

const RegisterCommand reg("eval", run);

}  // namespace
}  // namespace rcal
