// rcal fk: nominal forward kinematics of a robot description, through the same
// compiled chain and firmware FK the controller runs.
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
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
    const rcal_model_t model = nominal_chain(robot).compile();
    if (rcal_model_validate(&model) != RCAL_OK) {
        throw ComputeError("the compiled chain of " + robot.name + " is invalid");
    }
    rcal_data_t data;
    rcal_data_init(&data, &model);
    const Eigen::VectorXd q = joints_to_si(robot, q_file);
    rcal_real_t qr[RCAL_MAX_JOINTS];
    for (size_t i = 0; i < n; ++i) {
        qr[i] = static_cast<rcal_real_t>(q[static_cast<Eigen::Index>(i)]);
    }
    if (rcal_compute_fk(&model, &data, qr) != RCAL_OK) {
        throw UsageError("joint values must be finite");
    }
    const Eigen::Isometry3d T = from_firmware(*rcal_get_tool_pose(&data));
    const Eigen::Vector3d p = T.translation() / robot.units.length_to_si;
    const Eigen::Vector3d rpy = matrix_to_rpy(T.linear()) / robot.units.angle_to_si;
    const Eigen::Vector3d z = T.linear().col(2);
    char buf[512];
    if (args.flag("json")) {
        std::snprintf(buf, sizeof(buf),
                      "{\"robot\": \"%s\", \"xyz\": [%.9g, %.9g, %.9g], \"rpy\": [%.9g, %.9g, %.9g], "
                      "\"axis\": [%.9g, %.9g, %.9g], \"length_unit\": \"%s\", \"angle_unit\": \"%s\"}\n",
                      robot.name.c_str(), p.x(), p.y(), p.z(), rpy.x(), rpy.y(), rpy.z(), z.x(), z.y(), z.z(),
                      robot.units.length.c_str(), robot.units.angle.c_str());
        std::cout << buf;
        return 0;
    }
    std::cout << "robot " << robot.name << " (" << robot.joint_string() << "), nominal tool pose in G\n";
    std::snprintf(buf, sizeof(buf), "  xyz  [%s]  %12.4f %12.4f %12.4f\n", robot.units.length.c_str(), p.x(),
                  p.y(), p.z());
    std::cout << buf;
    std::snprintf(buf, sizeof(buf), "  rpy  [%s] %12.4f %12.4f %12.4f\n", robot.units.angle.c_str(), rpy.x(),
                  rpy.y(), rpy.z());
    std::cout << buf;
    std::snprintf(buf, sizeof(buf), "  axis        %12.6f %12.6f %12.6f\n", z.x(), z.y(), z.z());
    std::cout << buf;
    return 0;
}

const RegisterCommand reg("fk", run);

}  // namespace
}  // namespace rcal
