// A simulated true robot for the host tests and the integration tools: the calibration
// file of a robot whose every link is off its nominal one by known small errors. Include
// before rcal_test.h.
#pragma once

#include <cstdint>

#include "calibration/calibration_file.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/random.hpp"

namespace rcal_test {

/// The calibration of robot whose calibrated chain is the nominal one with every link
/// i = 0..n followed by a translation and a rotation vector, each component uniform in
/// +-max_translation [m] and +-max_rotation [rad] (drawn from seed): what a perfect
/// fit of that true robot would give. created = now, solver "simulate", no parameters.
inline rcal::Calibration simulated_truth(const rcal::Robot& robot, const std::uint64_t seed,
                                         const double max_translation, const double max_rotation)
{
    rcal::Rng rng(seed);
    rcal::Calibration cal = rcal::calibration_for(robot, "simulate");
    cal.approach = "modinc";
    const double t = max_translation;
    const double r = max_rotation;
    for (std::uint32_t i = 0; i <= cal.nominal.joint_count; ++i) {
        Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
        error.translation() = Eigen::Vector3d(rng.uniform(-t, t), rng.uniform(-t, t), rng.uniform(-t, t));
        error.linear() = rcal::rotation_exp(Eigen::Vector3d(rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r)));
        cal.calibrated.link[i] = rcal::to_firmware(rcal::from_firmware(cal.nominal.link[i]) * error);
    }
    return cal;
}

}  // namespace rcal_test
