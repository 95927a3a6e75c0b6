// rcal compensate: corrected joint commands for a table of nominal joint targets,
// computed by the firmware library a controller runs (INTERFACE §3).
#include <cmath>
#include <iostream>
#include <optional>

#include "calibration/calibration_file.hpp"
#include "calibration/compensation.hpp"
#include "command.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/csv.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/io.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal compensate ROBOT.yaml CALIB.yaml TARGETS.csv -o CORRECTED.csv [--trajectory [--rate HZ] [--max-correction-rate RAD_PER_S]]";

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"o", true, "output CSV of corrected joint commands (required)"},
        {"trajectory", false, "rows are consecutive ticks of the controller's loop: tracking mode, rate limited"},
        {"rate", true, "with --trajectory: the loop rate [Hz] (default 1000)"},
        {"max-correction-rate", true,
         std::string("with --trajectory: the fastest a joint's correction may change [rad/s; m/s for a "
                     "prismatic joint] (default ") +
             fmt("%g", default_max_correction_rate()) + ", the firmware's)"},
    };
    const Args args("compensate", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Corrects nominal joint targets (TARGETS.csv: q1..qn in robot units, what the nominal\n"
            "inverse kinematics gives; an optional id column is echoed) so that the calibrated\n"
            "robot reaches the pose the nominal model promised, in the calibration's measured\n"
            "task coordinates G. The correction is the firmware's rcal_correct_joints with its\n"
            "defaults, bit for bit what a controller computes, after the controller's own check\n"
            "of the calibration. CORRECTED.csv: id (if given), q1..qn, status (converged,\n"
            "orientation_limited, clamped, singular, not_converged); a summary goes to stderr.\n"
            "With --trajectory the rows are consecutive ticks at --rate Hz, corrected as the\n"
            "controller's loop does (rcal_correct_joints_tracking): the correction changes by at\n"
            "most --max-correction-rate x the period per row and starts from zero at the first row.",
            specs);
        return 0;
    }
    args.expect_positional(3, 3, kUsage);
    const auto out_path = args.value("o");
    if (!out_path || out_path->empty()) {
        throw UsageError("rcal compensate needs -o CORRECTED.csv; usage: " + std::string(kUsage));
    }
    const bool trajectory = args.flag("trajectory");
    if (args.value("rate") && !trajectory) {
        throw UsageError("--rate needs --trajectory; usage: " + std::string(kUsage));
    }
    if (args.value("max-correction-rate") && !trajectory) {
        throw UsageError("--max-correction-rate needs --trajectory; usage: " + std::string(kUsage));
    }
    const double rate_hz = args.number("rate").value_or(kDefaultLoopRateHz);
    if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
        throw UsageError("--rate must be a positive number of Hz");
    }
    const std::optional<double> max_rate = args.number("max-correction-rate");
    if (max_rate && !(*max_rate > 0.0)) {
        throw UsageError("--max-correction-rate must be a positive number of rad/s (m/s for a prismatic joint)");
    }
    rcal_correction_config_t config;
    try {
        config = correction_config(rate_hz, max_rate);
    } catch (const ComputeError& e) {
        throw UsageError(std::string("--rate / --max-correction-rate: ") + e.what());
    }
    const std::string& robot_file = args.positional()[0];
    const std::string& cal_file = args.positional()[1];
    const std::string& targets_file = args.positional()[2];
    const Robot robot = load_robot(robot_file);
    const Calibration cal = load_calibration(cal_file);
    const rcal_calibration_t record = calibration_record(cal, robot, cal_file);
    const CsvTable targets = CsvTable::load(targets_file);
    const CompensationTable table =
        compensate_table(record, robot, targets, config, trajectory, rate_hz, cal_file, cal.task_dim);
    write_file_atomic(*out_path, table.csv);
    std::cerr << format_compensation_summary(table.summary, robot, trajectory, rate_hz, config);
    return 0;
}

const RegisterCommand reg("compensate", run);

}  // namespace
}  // namespace rcal
