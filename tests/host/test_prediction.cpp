// The predicted position error (fit/prediction.hpp) against independent truth:
// E|e| of a Gaussian in closed form (three equal, two equal, one nonzero eigenvalue),
// and, on the PUMA 560 (pose), the Stanford arm (a prismatic joint) and the UR5
// (position), a Monte Carlo of parameter draws from the covariance, each compiled
// and run through the tests' own forward kinematics (rcal_test_fk.hpp), per
// configuration; the same for the encoders' noise drawn into the joint values; and
// the usage errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "data/simulate.hpp"
#include "fit/identify.hpp"
#include "fit/prediction.hpp"
#include "model/error_model.hpp"
#include "model/identifiability.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kConfigurations = 12;
constexpr int kDraws = 4000;

rcal::Robot arm(const std::string& name, const rcal::Measure measure)
{
    rcal::Robot r = rcal::load_robot("tests/data/robots/" + name + ".yaml");
    r.measure = measure;
    return r;
}

void test_prediction_expected_norm_closed_forms(void** state)
{
    (void)state;
    const double s = 3e-5;
    // Maxwell: 2 sqrt(2 / pi) s; Rayleigh: s sqrt(pi / 2); half-normal: s sqrt(2 / pi).
    RCAL_ASSERT_NEAR(rcal::expected_norm(Eigen::Vector3d(s * s, s * s, s * s)), 2.0 * std::sqrt(2.0 / kPi) * s, 0.0,
                     1e-9);
    RCAL_ASSERT_NEAR(rcal::expected_norm(Eigen::Vector3d(0.0, s * s, s * s)), s * std::sqrt(kPi / 2.0), 0.0, 1e-9);
    RCAL_ASSERT_NEAR(rcal::expected_norm(Eigen::Vector3d(0.0, 0.0, s * s)), s * std::sqrt(2.0 / kPi), 0.0, 1e-9);
    RCAL_ASSERT_NEAR(rcal::expected_norm(Eigen::Vector3d(0.0, 0.0, 0.0)), 0.0, 0.0, 0.0);
    // Scale invariance across 10 decades: E|e| of k^2 S is k E|e| of S.
    const Eigen::Vector3d l(1e-12, 4e-10, 9e-10);
    RCAL_ASSERT_NEAR(rcal::expected_norm(1e10 * l), 1e5 * rcal::expected_norm(l), 0.0, 1e-9);
}

// A correlated covariance of the selected parameters: D (B B^T / m) D, D 0.03 mm per
// translation and 0.003 deg per rotation, B standard normal.
Eigen::MatrixXd random_covariance(const rcal::ErrorModel& model, const std::vector<int>& selected, rcal::Rng& rng)
{
    const auto m = static_cast<Eigen::Index>(selected.size());
    Eigen::MatrixXd B(m, m);
    for (Eigen::Index a = 0; a < m; ++a) {
        for (Eigen::Index b = 0; b < m; ++b) {
            B(a, b) = rng.normal();
        }
    }
    Eigen::VectorXd D(m);
    for (Eigen::Index a = 0; a < m; ++a) {
        const bool rot = model.params[static_cast<size_t>(selected[static_cast<size_t>(a)])].kind ==
                         rcal::ParamKind::Rotation;
        D[a] = rot ? 0.003 * rcal::kRadPerDeg : 0.03e-3;
    }
    return D.asDiagonal() * (B * B.transpose() / static_cast<double>(m)) * D.asDiagonal();
}

struct MonteCarlo {
    std::vector<double> mean;  ///< per configuration: mean |e| over the draws
    std::vector<double> rms;   ///< sqrt(mean |e|^2)
};

// Per configuration, |p(draw) - p(centre)| by the tests' FK over kDraws draws; draw(i)
// gives the chain and joint values of draw i.
MonteCarlo monte_carlo(const std::vector<Eigen::VectorXd>& configs, const rcal_model_t& centre,
                       const std::function<void(rcal_model_t&, std::vector<Eigen::VectorXd>&)>& draw)
{
    MonteCarlo mc;
    mc.mean.assign(configs.size(), 0.0);
    mc.rms.assign(configs.size(), 0.0);
    std::vector<Eigen::Vector3d> p0;
    for (const Eigen::VectorXd& q : configs) {
        p0.push_back(rcal_test::chain_fk(centre, q).position());
    }
    rcal_model_t chain{};
    std::vector<Eigen::VectorXd> q;
    for (int d = 0; d < kDraws; ++d) {
        q = configs;
        chain = centre;
        draw(chain, q);
        for (size_t k = 0; k < configs.size(); ++k) {
            const double e = (rcal_test::chain_fk(chain, q[k]).position() - p0[k]).norm();
            mc.mean[k] += e / kDraws;
            mc.rms[k] += e * e / kDraws;
        }
    }
    for (double& r : mc.rms) {
        r = std::sqrt(r);
    }
    return mc;
}

void expect_agrees(const rcal::PositionPrediction& p, const MonteCarlo& mc, const char* what)
{
    double worst = 0.0;
    for (size_t k = 0; k < mc.mean.size(); ++k) {
        const auto i = static_cast<Eigen::Index>(k);
        // Monte Carlo error of the mean of |e|: under 0.7 / sqrt(4000) = 1.1% (|e| has a
        // coefficient of variation below 0.76 for any 3-D Gaussian); 4% is > 3.5 sigma.
        const double rel = std::abs(p.expected[i] / mc.mean[k] - 1.0);
        const double rel_rms = std::abs(p.rms[i] / mc.rms[k] - 1.0);
        worst = std::max(worst, std::max(rel, rel_rms));
        if (rel > 0.04 || rel_rms > 0.04) {
            fail_msg("%s, configuration %zu: predicted E|e| %.4g um, rms %.4g um; Monte Carlo %.4g um, %.4g um", what,
                     k + 1, p.expected[i] * 1e6, p.rms[i] * 1e6, mc.mean[k] * 1e6, mc.rms[k] * 1e6);
        }
    }
    std::printf("  %s: predicted mean %.4f um (p95 %.4f um), worst departure from the Monte Carlo %.2f%%\n", what,
                p.mean * 1e6, p.p95 * 1e6, 100.0 * worst);
}

void check_arm(const std::string& name, const rcal::Measure measure, const std::uint64_t seed)
{
    const rcal::Robot robot = arm(name, measure);
    const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(seed);
    const Eigen::VectorXd delta = rcal::random_errors(model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
    // Every other parameter: the covariance need not be of all of them.
    std::vector<int> selected;
    for (int j = 0; j < static_cast<int>(model.params.size()); j += (j % 3 == 2 ? 2 : 1)) {
        selected.push_back(j);
    }
    const Eigen::MatrixXd C = random_covariance(model, selected, rng);
    const std::vector<Eigen::VectorXd> configs = rcal::sample_configurations(robot, kConfigurations, seed + 1);
    const rcal::PositionPrediction p = rcal::predict_position_error(model, delta, selected, C, configs);
    assert_int_equal(p.expected.size(), kConfigurations);

    const rcal_model_t centre = model.chain.compile(delta);
    const Eigen::MatrixXd L = C.llt().matrixL();
    rcal::Rng draws(seed + 2);
    const MonteCarlo mc = monte_carlo(configs, centre, [&](rcal_model_t& chain, std::vector<Eigen::VectorXd>&) {
        Eigen::VectorXd n(L.rows());
        for (Eigen::Index a = 0; a < n.size(); ++a) {
            n[a] = draws.normal();
        }
        const Eigen::VectorXd d = L * n;
        Eigen::VectorXd full = delta;
        for (size_t a = 0; a < selected.size(); ++a) {
            full[selected[a]] += d[static_cast<Eigen::Index>(a)];
        }
        chain = model.chain.compile(full);
    });
    expect_agrees(p, mc, (name + ", parameters").c_str());

    // The summary: the mean of the per-configuration values and their nearest-rank 95th
    // percentile (of 12: the 12th, ceil(11.4)).
    double sum = 0.0;
    double largest = 0.0;
    for (Eigen::Index k = 0; k < p.expected.size(); ++k) {
        sum += p.expected[k];
        largest = std::max(largest, p.expected[k]);
    }
    RCAL_ASSERT_NEAR(p.mean, sum / kConfigurations, 0.0, 1e-12);
    RCAL_ASSERT_NEAR(p.p95, largest, 0.0, 0.0);

    // The measurement's noise alone: isotropic position noise gives Maxwell's mean
    // everywhere; the encoders' noise, against joint values drawn with it.
    rcal::PredictionNoise noise;
    noise.position = 0.02e-3;
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(C.rows(), C.cols());
    const rcal::PositionPrediction pn = rcal::predict_position_error(model, delta, selected, zero, configs, noise);
    for (Eigen::Index k = 0; k < pn.expected.size(); ++k) {
        RCAL_ASSERT_NEAR(pn.expected[k], 2.0 * std::sqrt(2.0 / kPi) * noise.position, 0.0, 1e-9);
        RCAL_ASSERT_NEAR(pn.rms[k], std::sqrt(3.0) * noise.position, 0.0, 1e-12);
    }
    noise.position = 0.0;
    const int n = robot.joint_count();
    noise.joints.resize(n);
    for (int i = 0; i < n; ++i) {
        noise.joints[i] = robot.joints[static_cast<size_t>(i)].type == rcal::JointType::Revolute
                              ? 0.01 * rcal::kRadPerDeg
                              : 0.02e-3;
    }
    const rcal::PositionPrediction pj = rcal::predict_position_error(model, delta, selected, zero, configs, noise);
    const MonteCarlo mj = monte_carlo(configs, centre, [&](rcal_model_t&, std::vector<Eigen::VectorXd>& q) {
        for (Eigen::VectorXd& v : q) {
            for (int i = 0; i < n; ++i) {
                v[i] += noise.joints[i] * draws.normal();
            }
        }
    });
    expect_agrees(pj, mj, (name + ", encoders").c_str());
}

void test_prediction_matches_a_monte_carlo_through_the_reference_fk(void** state)
{
    (void)state;
    check_arm("puma560", rcal::Measure::Pose, 11);
    check_arm("stanford", rcal::Measure::Pose, 12);
    check_arm("ur5", rcal::Measure::Position, 13);
}

void test_prediction_nominal_robot_and_usage_errors(void** state)
{
    (void)state;
    const rcal::Robot robot = arm("ur5", rcal::Measure::Position);
    const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    std::vector<int> all(model.params.size());
    for (size_t j = 0; j < all.size(); ++j) {
        all[j] = static_cast<int>(j);
    }
    const auto m = static_cast<Eigen::Index>(all.size());
    const std::vector<Eigen::VectorXd> configs = rcal::sample_configurations(robot, 5, 3);
    // The planner's use: the nominal robot (empty delta), a covariance of every parameter.
    const Eigen::MatrixXd C = 1e-10 * Eigen::MatrixXd::Identity(m, m);
    const rcal::PositionPrediction p = rcal::predict_position_error(model, Eigen::VectorXd(), all, C, configs);
    assert_true(p.mean > 0.0 && p.p95 >= p.mean);
    const rcal::PositionPrediction none = rcal::predict_position_error(model, Eigen::VectorXd(), all, C, {});
    assert_true(none.expected.size() == 0 && std::isnan(none.mean));
    int refused = 0;
    const auto expect_usage = [&](const std::function<void()>& f) {
        try {
            f();
        } catch (const rcal::UsageError& e) {
            assert_true(std::string(e.what()).find("predict_position_error") != std::string::npos);
            ++refused;
        }
    };
    expect_usage([&] { rcal::predict_position_error(model, Eigen::VectorXd::Zero(3), all, C, configs); });
    expect_usage([&] { rcal::predict_position_error(model, Eigen::VectorXd(), all, C.topLeftCorner(3, 3), configs); });
    Eigen::MatrixXd bad = C;
    bad(0, 0) = std::nan("");
    expect_usage([&] { rcal::predict_position_error(model, Eigen::VectorXd(), all, bad, configs); });
    expect_usage([&] { rcal::predict_position_error(model, Eigen::VectorXd(), all, C, {Eigen::VectorXd::Zero(2)}); });
    expect_usage([&] {
        std::vector<int> wrong = all;
        wrong[0] = 999;
        rcal::predict_position_error(model, Eigen::VectorXd(), wrong, C, configs);
    });
    assert_int_equal(refused, 5);
}

// rcal fit's prediction against what its calibration really gets wrong: over 8
// simulated UR5 campaigns (position data, 150 calibration and 100 control poses,
// noise 0.05 mm), the calibrated chain's own error at the control configurations
// (|p_true - p_fitted| by the tests' FK, no noise) averages what the parameter
// covariance predicts there; and the predicted total (with the noise) is what the
// control poses measure. One campaign's parameter error is a single draw, so the
// comparison is over the 8 (their ratio's spread is about 1 / sqrt(2 * 8 * m / 3)).
void test_prediction_of_a_fit_matches_its_real_error(void** state)
{
    (void)state;
    const rcal::Robot robot = arm("ur5", rcal::Measure::Position);
    const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    double actual = 0.0;
    double predicted = 0.0;
    double measured = 0.0;
    double total = 0.0;
    constexpr std::uint64_t kCampaigns = 8;
    for (std::uint64_t c = 0; c < kCampaigns; ++c) {
        rcal::Rng rng(rcal::error_seed(100 + c));
        const Eigen::VectorXd truth = rcal::random_errors(model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
        const rcal_model_t true_chain = model.chain.compile(truth);
        rcal::SimulationOptions so;
        so.poses = 250;
        so.noise_position = 0.05e-3;
        so.seed = 100 + c;
        rcal::Dataset data = rcal_test::reference_poses(robot, true_chain, so);
        data.has_set = true;
        for (size_t k = 0; k < data.poses.size(); ++k) {
            data.poses[k].set = k < 150 ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
        }
        rcal::IdentifyOptions o;
        o.outliers.mode = rcal::OutlierMode::Off;
        const rcal::Identification id = rcal::identify(robot, data, o);
        const rcal::IdentifyRun& run = id.runs[0];
        assert_true(run.predicted);
        const rcal_model_t fitted = id.model.chain.compile(run.fit.delta);
        double err = 0.0;
        for (const size_t k : id.split.control) {
            const Eigen::VectorXd q = data.poses[k].q;
            err += (rcal_test::chain_fk(true_chain, q).position() - rcal_test::chain_fk(fitted, q).position()).norm();
        }
        actual += err / static_cast<double>(id.split.control.size()) / static_cast<double>(kCampaigns);
        predicted += run.parameters.mean / static_cast<double>(kCampaigns);
        measured += run.after.control.position_mm.mean * 1e-3 / static_cast<double>(kCampaigns);
        total += run.total.mean / static_cast<double>(kCampaigns);
    }
    std::printf("  UR5, 8 campaigns: the calibration's own error at the control poses %.2f um, predicted %.2f um; "
                "measured control error %.2f um, predicted %.2f um\n",
                actual * 1e6, predicted * 1e6, measured * 1e6, total * 1e6);
    RCAL_ASSERT_NEAR(predicted, actual, 0.0, 0.25);
    RCAL_ASSERT_NEAR(total, measured, 0.0, 0.05);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_prediction_expected_norm_closed_forms),
        cmocka_unit_test(test_prediction_matches_a_monte_carlo_through_the_reference_fk),
        cmocka_unit_test(test_prediction_nominal_robot_and_usage_errors),
        cmocka_unit_test(test_prediction_of_a_fit_matches_its_real_error),
    };
    return cmocka_run_group_tests_name("prediction", tests, nullptr, nullptr);
}
