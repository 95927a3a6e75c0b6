// rcal plan (issue 15's targets):
//   accuracy per pose: K = 30 planned poses against 30 random ones, on the pure
//   calibration error (the calibrated chain against the truth at 300 noise-free
//   control configurations of the working volume: mean tool-point distance), mean
//   over 10 simulated campaigns (each a new true robot, errors N(0, 0.5 mm) and
//   N(0, 0.05 deg), and new noise of the fit's default sigmas), fitted by the iterative
//   linearisation; PUMA 560 with pose data (G = 6) and with position data (G = 3),
//   over the whole joint range and with --box a 0.5 m cube; target <= 0.85 x;
//   speed: 50 poses from 10 000 random candidates, 6-DOF, G = 6 (30 parameters), D
//   and I, best of 3 (the process's CPU time and the wall time); target <= 2 s.
// usage: bench_plan [accuracy|speed]   (default both)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "fit/identify.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "plan/campaign.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/format.hpp"
#include "util/io.hpp"
#include "util/random.hpp"

namespace {

constexpr int kPoses = 30;
constexpr int kCampaigns = 10;
constexpr int kControl = 300;

rcal::Robot puma(const std::string& measure)
{
    std::string text = rcal::read_file("tests/data/robots/puma560.yaml");
    const size_t at = text.find("measure: pose");
    text.replace(at, std::string("measure: pose").size(), "measure: " + measure);
    return rcal::parse_robot(text, "puma560 (" + measure + ")");
}

Eigen::Isometry3d fk(const rcal_model_t& chain, const Eigen::VectorXd& q)
{
    rcal_data_t data;
    rcal_data_init(&data, &chain);
    rcal_real_t qa[RCAL_MAX_JOINTS] = {};
    for (Eigen::Index i = 0; i < q.size(); ++i) {
        qa[i] = q[i];
    }
    rcal_compute_fk(&chain, &data, qa);
    return rcal::from_firmware(data.world_T_tool);
}

// Measurements of the true chain at qs with the fit's default sigmas.
rcal::Dataset measure(const rcal::Robot& robot, const rcal_model_t& truth, const std::vector<Eigen::VectorXd>& qs,
                      const rcal::Sigmas& s, rcal::Rng& rng)
{
    rcal::Dataset d;
    d.G = robot.G();
    d.joint_count = robot.joint_count();
    for (const Eigen::VectorXd& q : qs) {
        const Eigen::Isometry3d T = fk(truth, q);
        rcal::Pose p;
        p.q = q;
        p.position = T.translation() + s.position * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
        const Eigen::Vector3d w = s.angle * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
        const double a = w.norm();
        const Eigen::Matrix3d R = a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
        p.rotation = R * T.linear();
        p.axis = p.rotation.col(2);
        d.poses.push_back(p);
    }
    return d;
}

// Mean pure calibration error [m] of a fit of the poses qs over 10 campaigns.
double campaigns_error(const rcal::Robot& robot, const rcal::PlanModel& pm, const std::vector<Eigen::VectorXd>* planned,
                       const std::optional<rcal::Box>& box, const std::vector<Eigen::VectorXd>& control)
{
    rcal::IdentifyOptions o;
    o.solvers = {rcal::Solver::Linear};
    o.outliers.mode = rcal::OutlierMode::Off;
    const rcal::ErrorModel& model = pm.model;
    const auto p = static_cast<Eigen::Index>(model.params.size());
    double sum = 0.0;
    for (int c = 0; c < kCampaigns; ++c) {
        rcal::Rng rng(500 + static_cast<std::uint64_t>(c));
        Eigen::VectorXd delta(p);
        for (Eigen::Index j = 0; j < p; ++j) {
            delta[j] =
                (model.params[static_cast<size_t>(j)].kind == rcal::ParamKind::Rotation ? 0.05 * rcal::kRadPerDeg : 0.5e-3) *
                rng.normal();
        }
        const rcal_model_t truth = model.chain.compile(delta);
        const std::vector<Eigen::VectorXd> qs =
            planned != nullptr ? *planned
                               : rcal::random_configurations(robot, kPoses, 9000 + static_cast<std::uint64_t>(c), box);
        const rcal::Dataset data = measure(robot, truth, qs, o.sigma, rng);
        const rcal::Identification id = rcal::identify(robot, data, o);
        const rcal_model_t fitted = model.chain.compile(id.runs[0].fit.delta);
        double e = 0.0;
        for (const Eigen::VectorXd& q : control) {
            e += (fk(fitted, q).translation() - fk(truth, q).translation()).norm();
        }
        sum += e / static_cast<double>(control.size());
    }
    return sum / kCampaigns;
}

void accuracy(const std::string& measure_name, const std::optional<rcal::Box>& box, const char* where)
{
    const rcal::Robot robot = puma(measure_name);
    const std::vector<Eigen::VectorXd> control = rcal::random_configurations(robot, kControl, 31337, box);
    rcal::PlanRequest req;
    req.poses = kPoses;
    req.box = box;
    const rcal::PlanModel pm = rcal::plan_model(robot, req.fit);
    const double random = campaigns_error(robot, pm, nullptr, box, control);
    for (const rcal::Criterion c : {rcal::Criterion::D, rcal::Criterion::I}) {
        req.criterion = c;
        const rcal::Plan plan = rcal::plan_campaign(robot, req);
        const double planned = campaigns_error(robot, pm, &plan.poses, box, control);
        std::printf("plan accuracy: puma560 G = %d, %s, %s-optimal: %d planned poses %.4f mm, %d random %.4f mm: "
                    "%.3f x (target <= 0.85)\n",
                    robot.G(), where, rcal::criterion_name(c), kPoses, planned * 1e3, kPoses, random * 1e3,
                    planned / random);
    }
}

}  // namespace

int main(int argc, char** argv)
{
    const char* part = argc > 1 ? argv[1] : "";
    if (argc > 2 || (argc == 2 && std::strcmp(part, "accuracy") != 0 && std::strcmp(part, "speed") != 0)) {
        std::fprintf(stderr, "usage: bench_plan [accuracy|speed]\n");
        return 2;
    }
    rcal::Box box;  // a 0.5 m cube in front of the PUMA (its base at z = 672 mm)
    box.lo = Eigen::Vector3d(0.2, -0.25, 0.4);
    box.hi = Eigen::Vector3d(0.7, 0.25, 0.9);
    for (const char* m : {"pose", "position"}) {
        if (std::strcmp(part, "speed") == 0) {
            break;
        }
        accuracy(m, std::nullopt, "whole range");
        accuracy(m, box, "0.5 m box");
    }
    if (std::strcmp(part, "accuracy") == 0) {
        return 0;
    }
    const rcal::Robot robot = puma("pose");
    for (const rcal::Criterion c : {rcal::Criterion::D, rcal::Criterion::I}) {
        rcal::PlanRequest req;
        req.poses = 50;
        req.random_candidates = 10000;
        req.criterion = c;
        double best = 1e9;
        double best_cpu = 1e9;
        int exchanges = 0;
        for (int r = 0; r < 3; ++r) {
            const rcal::Clock::time_point t = rcal::Clock::now();
            const std::clock_t c0 = std::clock();
            const rcal::Plan plan = rcal::plan_campaign(robot, req);
            best_cpu = std::min(best_cpu, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
            best = std::min(best, rcal::since(t));
            exchanges = plan.selection.exchanges;
        }
        std::printf("plan speed: 50 poses from 10000 candidates, puma560 G = 6 (30 parameters), %s-optimal, "
                    "%d exchanges: %.3f s CPU, %.3f s wall (target <= 2 s)\n",
                    rcal::criterion_name(c), exchanges, best_cpu, best);
    }
    return 0;
}
