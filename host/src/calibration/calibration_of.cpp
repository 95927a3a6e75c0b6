#include "calibration/calibration_of.hpp"

#include <cmath>
#include <limits>

#include "calibration/robot_frame.hpp"
#include "model/chain.hpp"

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

}  // namespace rcal
