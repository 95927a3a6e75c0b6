#include "calibration/simulated_truth.hpp"

#include <cstdio>

#include "calibration/robot_frame.hpp"
#include "data/simulate.hpp"
#include "model/chain.hpp"
#include "util/format.hpp"
#include "util/random.hpp"

namespace rcal {

SimulatedTruth draw_truth(const Robot& robot, const Approach approach, const double error_length,
                          const double error_angle, const std::uint64_t seed)
{
    SimulatedTruth t;
    Calibration& truth = t.calibration;
    truth = calibration_for(robot, "simulate");
    const ErrorModel model = build_error_model(robot, approach, ModelDetail::Parameters);
    Rng rng(error_seed(seed));
    const Eigen::VectorXd delta = random_errors(model, error_length, error_angle, rng);
    truth.approach = approach_name(approach);
    for (size_t k = 0; k < model.params.size(); ++k) {
        const Parameter& p = model.params[k];
        CalibrationParameter c;
        c.name = p.name;
        c.kind = kind_name(p.kind);
        const bool rotation = p.kind == ParamKind::Rotation;
        c.value = delta[static_cast<Eigen::Index>(k)] / (rotation ? robot.units.angle_to_si : robot.units.length_to_si);
        c.unit = rotation ? robot.units.angle : robot.units.length;
        truth.parameters.push_back(c);
    }
    t.chain = model.chain.compile(delta);
    truth.calibrated = in_link_frames_of(t.chain, truth.nominal);
    char buf[160];
    std::snprintf(buf, sizeof(buf), "true robot: %s model, errors N(0, %g mm) and N(0, %g deg)", truth.approach.c_str(),
                  error_length * 1e3, error_angle / kRadPerDeg);
    t.what = buf;
    return t;
}

SimulatedTruth truth_from_file(const Robot& robot, const std::string& file)
{
    SimulatedTruth t;
    t.calibration = calibration_for(robot, "simulate");
    const Calibration given = load_calibration(file);
    check_calibration_matches(given, robot, file);
    t.calibration.approach = given.approach;
    t.calibration.parameters = given.parameters;
    t.calibration.calibrated = given.calibrated;
    t.calibration.registration = given.registration;
    t.chain = measurement_chain(given);
    t.what = "true robot from " + file;
    return t;
}

}  // namespace rcal
