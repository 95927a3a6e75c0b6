// rcal model: the MCPC error-parameter set of a robot description by one of the three
// approaches of the reference chapter (Sec. 4-10), with the eliminated candidates and
// the external/internal split (INTERFACE §3-4).
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "model/error_model.hpp"
#include "model/model_report.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal model ROBOT.yaml [--approach edh|inc|modinc] [--internal] [--json]";

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"approach", true, "edh | inc | modinc (default modinc)"},
        {"internal", false, "list only the internal parameters (Eq. 13)"},
        {"json", false, "print one JSON object instead of the table"},
    };
    const Args args("model", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Prints the minimal, complete, parametrically continuous error-parameter set of\n"
            "the robot (N = 4R + 2P + G, Eq. 11-12; G from `measure`) by the chosen approach:\n"
            "edh (Extended D&H, Sec. 5), inc (Incremental, Sec. 6) or modinc (Modified\n"
            "Incremental with explicit joint offsets, Sec. 8). Each parameter has its kind,\n"
            "frame, nominal value (robot units) and class (external / internal, Eq. 13). The\n"
            "candidates eliminated as redundant (Sec. 9) are listed with the relation of their\n"
            "identification-Jacobian columns to the kept ones (Table 2's relations): J(db2) =\n"
            "0.2 deg/mm J(dq2) says 1 mm of db2 moves the tool as 0.2 deg of dq2 does. Minimality is\n"
            "proved numerically: a rank-revealing QR of the identification Jacobian over 96\n"
            "deterministic configurations within the joint limits; the condition number shown\n"
            "is that of the column-normalised Jacobian. --internal lists only the parameters\n"
            "that are not in the span of a rigid motion of the base or of the tool.\n"
            "If this particular geometry cannot identify the complete model (e.g. G = 3 with the\n"
            "tool point on the last joint axis), the model printed is the identifiable part,\n"
            "and a warning on stderr names the parameters lost; the exit code is still 0 (fit\n"
            "refuses such parameters).",
            specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const Robot robot = load_robot(args.positional()[0]);
    const Approach approach = parse_approach(args.value_or("approach", "modinc"));
    const bool internal_only = args.flag("internal");
    const ErrorModel m = build_error_model(robot, approach);

    const std::string warning = model_warning(robot, m);
    if (!warning.empty()) {
        std::cerr << "rcal: warning: " << warning << "\n";
    }
    std::cout << (args.flag("json") ? format_model_json(robot, m, approach, internal_only)
                                    : format_model_table(robot, m, approach, internal_only));
    return 0;
}

const RegisterCommand reg("model", run);

}  // namespace
}  // namespace rcal
