// rcal fk: nominal forward kinematics of a robot description, through the same
// compiled chain and firmware FK the controller runs.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "command.hpp"
#include "model/model_report.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal fk ROBOT.yaml [q1 ... qn]";

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {{"json", false, "print one JSON object instead of the table"}};
    const Args args("fk", specs, argv);
    if (args.help()) {
        std::cout << format_help(kUsage,
                                 "Prints the nominal tool pose for joint readings q (robot file units;\n"
                                 "all zero when omitted), computed with the firmware's compiled chain.",
                                 specs);
        return 0;
    }
    args.expect_positional(1, 9, kUsage);
    const Robot robot = load_robot(args.positional()[0]);
    const size_t n = static_cast<size_t>(robot.joint_count());
    const size_t given = args.positional().size() - 1;
    if (given != 0 && given != n) {
        throw UsageError(robot.name + " has " + std::to_string(n) + " joints; give all " + std::to_string(n) +
                         " values or none");
    }
    Eigen::VectorXd q_file = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    for (size_t i = 0; i < given; ++i) {
        const std::string& s = args.positional()[i + 1];
        char* end = nullptr;
        q_file[static_cast<Eigen::Index>(i)] = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(q_file[static_cast<Eigen::Index>(i)])) {
            throw UsageError("q" + std::to_string(i + 1) + " must be a finite number, not '" + s + "'");
        }
    }
    std::cout << format_tool_pose(robot, nominal_tool_pose(robot, q_file), args.flag("json"));
    return 0;
}

const RegisterCommand reg("fk", run);

}  // namespace
}  // namespace rcal
