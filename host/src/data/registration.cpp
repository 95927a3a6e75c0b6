#include "data/registration.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "data/split.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/errors.hpp"

namespace rcal {

RigidRegistration register_points(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to)
{
    const Eigen::Index k = from.cols();
    if (k < 3 || to.cols() != k) {
        throw ComputeError("registration needs at least 3 corresponding points (got " + std::to_string(k) + " and " +
                           std::to_string(to.cols()) + ")");
    }
    if (!from.allFinite() || !to.allFinite()) {
        throw ComputeError("registration: a point is not finite");
    }
    const Eigen::Vector3d cf = from.rowwise().mean();
    const Eigen::Vector3d ct = to.rowwise().mean();
    const Eigen::Matrix3Xd a = from.colwise() - cf;
    const Eigen::Matrix3Xd b = to.colwise() - ct;
    // Collinear (or coincident) points leave the rotation about their line free: the
    // second principal spread of `from` must not vanish against the first.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(a * a.transpose(), Eigen::EigenvaluesOnly);
    const Eigen::Vector3d s2 = spread.eigenvalues();  // ascending, squared spreads
    if (!(s2[1] > 1e-18 * s2[2])) {
        throw ComputeError("registration: the " + std::to_string(k) +
                           " points lie on one line (or one point); the frame cannot be registered");
    }
    const Eigen::Matrix3d H = a * b.transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d U = svd.matrixU();
    const Eigen::Matrix3d V = svd.matrixV();
    // The reflection fix: if V U^T is a reflection, flip the axis of least
    // correlation, which gives the best proper rotation (Umeyama 1991).
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    RigidRegistration out;
    out.to_T_from.linear() = V * D * U.transpose();
    out.to_T_from.translation() = ct - out.to_T_from.linear() * cf;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) {
        const double d = (out.to_T_from * Eigen::Vector3d(from.col(i)) - to.col(i)).norm();
        sum += d * d;
        out.max = std::max(out.max, d);
    }
    out.rms = std::sqrt(sum / static_cast<double>(k));
    return out;
}

rcal_model_t register_base(const rcal_model_t& model, const Dataset& data, const std::vector<size_t>& poses,
                           RigidRegistration* registration)
{
    const size_t k = poses.empty() ? data.poses.size() : poses.size();
    Eigen::Matrix3Xd predicted(3, static_cast<Eigen::Index>(k));
    Eigen::Matrix3Xd measured(3, static_cast<Eigen::Index>(k));
    rcal_data_t work;
    rcal_data_init(&work, &model);
    for (size_t i = 0; i < k; ++i) {
        const Pose& p = data.poses[poses.empty() ? i : poses[i]];
        rcal_real_t q[RCAL_MAX_JOINTS];
        for (Eigen::Index j = 0; j < p.q.size(); ++j) {
            q[j] = static_cast<rcal_real_t>(p.q[j]);
        }
        if (rcal_compute_fk(&model, &work, q) != RCAL_OK) {
            throw ComputeError("registration: forward kinematics failed at line " + std::to_string(p.line));
        }
        const rcal_transform_t* T = rcal_get_tool_pose(&work);
        predicted.col(static_cast<Eigen::Index>(i)) << T->p[0], T->p[1], T->p[2];
        measured.col(static_cast<Eigen::Index>(i)) = p.position;
    }
    const RigidRegistration reg = register_points(predicted, measured);
    if (registration != nullptr) {
        *registration = reg;
    }
    rcal_model_t out = model;
    out.link[0] = to_firmware(reg.to_T_from * from_firmware(model.link[0]));
    return out;
}

Robot register_robot_base(const Robot& robot, const Dataset& data, const std::vector<size_t>& poses,
                          const double threshold, BaseRegistration* out)
{
    BaseRegistration info;
    const rcal_model_t nominal = nominal_chain(robot).compile();
    if (robot.base_auto) {
        info.nominal_mean = std::numeric_limits<double>::quiet_NaN();
        info.reason = "base: auto";
    } else {
        const size_t k = poses.empty() ? data.poses.size() : poses.size();
        rcal_data_t work;
        rcal_data_init(&work, &nominal);
        double sum = 0.0;
        for (size_t i = 0; i < k; ++i) {
            const Pose& p = data.poses[poses.empty() ? i : poses[i]];
            rcal_real_t q[RCAL_MAX_JOINTS];
            for (Eigen::Index j = 0; j < p.q.size(); ++j) {
                q[j] = p.q[j];
            }
            if (rcal_compute_fk(&nominal, &work, q) != RCAL_OK) {
                throw ComputeError("registration: forward kinematics failed at line " + std::to_string(p.line));
            }
            const Eigen::Vector3d t(work.world_T_tool.p[0], work.world_T_tool.p[1], work.world_T_tool.p[2]);
            sum += (p.position - t).norm();
        }
        info.nominal_mean = sum / static_cast<double>(std::max<size_t>(k, 1));
        if (!(info.nominal_mean > threshold)) {
            if (out != nullptr) {
                *out = info;
            }
            return robot;
        }
        char buf[96];
        std::snprintf(buf, sizeof(buf), "nominal mean error %.1f mm > %.0f mm", info.nominal_mean * 1e3, threshold * 1e3);
        info.reason = buf;
    }
    register_base(nominal, data, poses, &info.registration);
    info.registered = true;
    Robot r = robot;
    r.base_auto = false;
    r.world_T_base = info.registration.to_T_from * robot.world_T_base;
    if (out != nullptr) {
        *out = info;
    }
    return r;
}

rcal_model_t nominal_in_measurement_frame(const Robot& robot, const Dataset& data, std::string* note)
{
    if (note != nullptr) {
        note->clear();
    }
    rcal_model_t model = nominal_chain(robot).compile();
    if (!robot.base_auto) {
        return model;
    }
    std::vector<size_t> on;
    if (data.has_set) {
        on = split_by_set_column(data).calibration;
    }
    RigidRegistration reg;
    model = register_base(model, data, on, &reg);
    const Eigen::Isometry3d base = from_firmware(model.link[0]);
    const Eigen::Vector3d p = base.translation() / robot.units.length_to_si;
    const Eigen::Vector3d rpy = matrix_to_rpy(base.linear()) / robot.units.angle_to_si;
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "rcal: note: %s has base: auto; registered it on %zu tool points (Horn/Kabsch): "
                  "xyz [%.3f, %.3f, %.3f] %s, rpy [%.4f, %.4f, %.4f] %s, rms %.3f mm\n",
                  robot.source.c_str(), on.empty() ? data.poses.size() : on.size(), p.x(), p.y(), p.z(),
                  robot.units.length.c_str(), rpy.x(), rpy.y(), rpy.z(), robot.units.angle.c_str(), reg.rms * 1e3);
    if (note != nullptr) {
        *note = buf;
    }
    return model;
}

}  // namespace rcal
