#include "calibration/calibration_of.hpp"

#include <cmath>
#include <limits>

#include "calibration/robot_frame.hpp"
#include "model/chain.hpp"
#include "util/errors.hpp"

namespace rcal {

Calibration calibration_of(const Identification& id, const Robot& described, const size_t r)
{
    const IdentifyRun& run = id.runs[r];
    Calibration cal = calibration_for(described, solver_name(run.fit.solver));
    cal.task_dim = id.model.G;
    cal.approach = approach_name(id.model.approach);
    for (size_t j = 0; j < run.selected.size(); ++j) {
        const Parameter& p = id.model.params[static_cast<size_t>(run.selected[j])];
        const bool rotation = p.kind == ParamKind::Rotation;
        const double to_file = 1.0 / (rotation ? described.units.angle_to_si : described.units.length_to_si);
        CalibrationParameter c;
        c.name = p.name;
        c.kind = kind_name(p.kind);
        c.value = run.fit.delta[run.selected[j]] * to_file;
        const double sd = run.fit.resolution.std.size() > static_cast<Eigen::Index>(j)
                              ? run.fit.resolution.std[static_cast<Eigen::Index>(j)]
                              : 0.0;
        c.std = std::isfinite(sd) ? sd * to_file : std::numeric_limits<double>::quiet_NaN();
        c.unit = rotation ? described.units.angle : described.units.length;
        cal.parameters.push_back(c);
    }
    // The one frame conversion: from the error model's link frames and the fit's
    // measurement frame to the record's (robot frame, nominal link frames).
    const RobotFrameChain chain =
        to_robot_frame(id.model.chain.compile(run.fit.delta), nominal_chain(id.robot).compile(), cal.nominal,
                       id.registration.registered);
    cal.calibrated = chain.calibrated;
    cal.registration = chain.registration;
    return cal;
}

Truth load_truth(const std::string& file, const Robot& robot, const Approach approach)
{
    const Calibration t = load_calibration(file);
    check_calibration_matches(t, robot, file);
    if (t.approach != approach_name(approach)) {
        throw UsageError("--truth " + file + " holds " + t.approach + " parameters; fit with --approach " + t.approach +
                         " to compare them");
    }
    Truth truth;
    for (const CalibrationParameter& p : t.parameters) {
        truth.names.push_back(p.name);
        truth.values.push_back(p.value);
    }
    return truth;
}

}  // namespace rcal
