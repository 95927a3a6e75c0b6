#include "data/simulate.hpp"

#include <cmath>

#include "model/geometry.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/errors.hpp"

namespace rcal {

bool SimulationOptions::validate(std::string* why) const
{
    std::string what;
    if (poses < 1) {
        what = "the pose count must be at least 1";
    }
    for (const double v : {noise_joint, noise_joint_length, noise_position, noise_angle}) {
        if (!(v >= 0.0) || !std::isfinite(v)) {
            what = "every noise must be finite and >= 0";
        }
    }
    if (what.empty()) {
        return true;
    }
    if (why != nullptr) {
        *why = what;
    }
    return false;
}

Eigen::VectorXd random_errors(const ErrorModel& model, const double error_length, const double error_angle, Rng& rng)
{
    Eigen::VectorXd d(static_cast<Eigen::Index>(model.params.size()));
    for (size_t k = 0; k < model.params.size(); ++k) {
        const double s = model.params[k].kind == ParamKind::Rotation ? error_angle : error_length;
        d[static_cast<Eigen::Index>(k)] = s * rng.normal();
    }
    return d;
}

std::uint64_t error_seed(std::uint64_t seed)
{
    // One SplitMix64 step away from the pose stream's seed.
    return splitmix64(seed) ^ 0x7275746845727273ULL;
}

Dataset simulate_poses(const Robot& robot, const rcal_model_t& truth, const SimulationOptions& options)
{
    std::string why;
    if (!options.validate(&why)) {
        throw ComputeError("simulate: " + why);
    }
    const int n = robot.joint_count();
    if (static_cast<int>(truth.joint_count) != n || rcal_model_validate(&truth) != RCAL_OK) {
        throw ComputeError("simulate: the true chain does not fit robot '" + robot.name + "'");
    }
    Dataset d;
    d.G = robot.G();
    d.joint_count = n;
    d.has_id = true;
    d.poses.resize(static_cast<size_t>(options.poses));
    Rng rng(options.seed);
    rcal_data_t work;
    rcal_data_init(&work, &truth);
    for (int k = 0; k < options.poses; ++k) {
        Pose& p = d.poses[static_cast<size_t>(k)];
        p.q.resize(n);
        rcal_real_t q[RCAL_MAX_JOINTS];
        for (int i = 0; i < n; ++i) {
            const JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
        }
        for (int i = 0; i < n; ++i) {
            const bool revolute = robot.joints[static_cast<size_t>(i)].type == JointType::Revolute;
            p.q[i] = q[i] + (revolute ? options.noise_joint : options.noise_joint_length) * rng.normal();
        }
        if (rcal_compute_fk(&truth, &work, q) != RCAL_OK) {
            throw ComputeError("simulate: forward kinematics failed");
        }
        const Eigen::Isometry3d T = from_firmware(work.world_T_tool);
        p.position = T.translation();
        for (int i = 0; i < 3; ++i) {
            p.position[i] += options.noise_position * rng.normal();
        }
        if (d.G == 5) {
            const double a = options.noise_angle * rng.normal();
            const double b = options.noise_angle * rng.normal();
            const Eigen::Vector3d w = a * T.linear().col(0) + b * T.linear().col(1);
            p.axis = (rotation_exp(w) * T.linear().col(2)).normalized();
            p.rotation = rotation_with_z(p.axis);
        } else if (d.G == 6) {
            Eigen::Vector3d w;
            for (int i = 0; i < 3; ++i) {
                w[i] = options.noise_angle * rng.normal();
            }
            p.rotation = rotation_exp(w) * T.linear();
            p.axis = p.rotation.col(2);
        }
        p.id = std::to_string(k + 1);
        p.line = k + 1;
    }
    return d;
}

}  // namespace rcal
