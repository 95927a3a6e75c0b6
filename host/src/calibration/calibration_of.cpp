#include "calibration/calibration_of.hpp"

#include <cmath>
#include <limits>

#include "model/chain.hpp"

namespace rcal {

Calibration calibration_of(const Identification& id, const Robot& described, const size_t r)
{
    const IdentifyRun& run = id.runs[r];
    Calibration cal = calibration_for(described, solver_name(run.fit.solver));
    cal.G = id.model.G;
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
    // The controller corrects towards the nominal chain in the measurement frame, so
    // both chains carry the frame as fitted.
    cal.nominal = nominal_chain(id.robot).compile();
    cal.calibrated = id.model.chain.compile(run.fit.delta);
    if (id.registration.registered) {
        // What a controller of the described robot needs to re-express both chains in
        // its own frame (in_robot_frame).
        cal.robot_link0 = nominal_chain(described).compile().link[0];
    }
    return cal;
}

}  // namespace rcal
