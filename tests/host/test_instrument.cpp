// The laser tracker's noise model (fit/instrument.hpp, issue 16 item 3) against
// independent truth: the covariance and whitening of a point built by hand from the
// beam direction; then simulated UR5 campaigns (position data) measured by a tracker
// 3-4 m away with anisotropic noise drawn per point (10 um + 1 um/m along the beam,
// 15 um + 6 um/m across it): the fit that weighs each point by its own covariance
// gets closer to the true robot at the control poses than the isotropic fit of the
// same data, and its reduced chi-square is about 1 (the weights are right). Also the
// options' usage errors.
#include <cmath>
#include <cstdio>
#include <string>

#include "data/simulate.hpp"
#include "fit/identify.hpp"
#include "fit/instrument.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_instrument_covariance_and_whitening_of_a_point(void** state)
{
    (void)state;
    rcal::TrackerNoise t;
    t.at = Eigen::Vector3d(1.0, -2.0, 0.5);
    const Eigen::Vector3d point(3.0, 1.0, -0.5);
    const Eigen::Vector3d v = point - t.at;
    const double d = v.norm();
    const Eigen::Vector3d u = v / d;
    // Two directions across the beam, by hand.
    const Eigen::Vector3d a = u.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d b = u.cross(a);
    const double sr = 10e-6 + 1e-6 * d;
    const double st = 15e-6 + 6e-6 * d;
    const Eigen::Matrix3d S = sr * sr * u * u.transpose() + st * st * (a * a.transpose() + b * b.transpose());
    const Eigen::Matrix3d C = t.covariance(point);
    for (int i = 0; i < 9; ++i) {
        RCAL_ASSERT_NEAR(C.data()[i], S.data()[i], 1e-22, 1e-9);
    }
    const Eigen::Matrix3d W = t.whitening(point);
    const Eigen::Matrix3d I = W * S * W.transpose();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            RCAL_ASSERT_NEAR(I(i, j), i == j ? 1.0 : 0.0, 1e-9, 0.0);
        }
    }
    RCAL_ASSERT_NEAR((W * u).norm(), 1.0 / sr, 0.0, 1e-9);
    RCAL_ASSERT_NEAR((W * a).norm(), 1.0 / st, 0.0, 1e-9);
}

struct Outcome {
    double true_error = 0.0;  ///< mean |p_true - p_fitted| at the control poses [m]
    double measured = 0.0;    ///< mean measured control error [m]
    double chi2_reduced = 0.0;
};

Outcome run(const rcal::Robot& robot, const rcal::Dataset& data, const rcal_model_t& truth,
            const rcal::IdentifyOptions& o)
{
    const rcal::Identification id = rcal::identify(robot, data, o);
    const std::string why = rcal::meaningless(id, 0);
    if (!why.empty()) {
        fail_msg("%s", why.c_str());
    }
    const rcal_model_t fitted = id.model.chain.compile(id.runs[0].fit.delta);
    Outcome out;
    for (const size_t k : id.split.control) {
        const Eigen::VectorXd q = data.poses[k].q;
        out.true_error += (rcal_test::chain_fk(truth, q).position() - rcal_test::chain_fk(fitted, q).position()).norm();
    }
    out.true_error /= static_cast<double>(id.split.control.size());
    out.measured = id.runs[0].after.control.position_mm.mean * 1e-3;
    out.chi2_reduced = id.runs[0].fit.resolution.chi2_reduced;
    return out;
}

void test_instrument_tracker_weights_beat_isotropic_ones(void** state)
{
    (void)state;
    rcal::Robot robot = rcal::load_robot("tests/data/robots/ur5.yaml");
    robot.measure = rcal::Measure::Position;
    const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::TrackerNoise tracker;
    tracker.at = Eigen::Vector3d(3.0, 1.5, 0.8);
    constexpr int kCampaigns = 4;
    double iso = 0.0;
    double weighted = 0.0;
    int wins = 0;
    for (int c = 0; c < kCampaigns; ++c) {
        const auto seed = static_cast<std::uint64_t>(40 + c);
        rcal::Rng rng(rcal::error_seed(seed));
        const Eigen::VectorXd truth = rcal::random_errors(model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
        const rcal_model_t true_chain = model.chain.compile(truth);
        rcal::SimulationOptions so;
        so.poses = 250;
        so.noise_position = 0.0;
        so.seed = seed;
        rcal::Dataset data = rcal_test::reference_poses(robot, true_chain, so);
        data.has_set = true;
        rcal::Rng noise(seed * 31 + 7);
        for (size_t k = 0; k < data.poses.size(); ++k) {
            rcal::Pose& p = data.poses[k];
            p.set = k < 150 ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
            // The tracker's noise, drawn in the beam's own directions.
            const Eigen::Vector3d v = p.position - tracker.at;
            const double d = v.norm();
            const Eigen::Vector3d u = v / d;
            const Eigen::Vector3d a = u.cross(Eigen::Vector3d::UnitZ()).normalized();
            const Eigen::Vector3d b = u.cross(a);
            p.position += tracker.radial(d) * noise.normal() * u + tracker.across(d) * noise.normal() * a +
                          tracker.across(d) * noise.normal() * b;
        }
        rcal::IdentifyOptions o;
        o.outliers.mode = rcal::OutlierMode::Off;
        o.sigma.position = 0.03e-3;  // about the rms of the tracker's noise over these distances
        const Outcome i = run(robot, data, true_chain, o);
        o.instrument = rcal::Instrument::LaserTracker;
        o.tracker = tracker;
        const Outcome w = run(robot, data, true_chain, o);
        std::printf("  campaign %d: the calibration's own error at the control poses: isotropic %.2f um, tracker "
                    "weights %.2f um; measured control error %.2f / %.2f um; reduced chi-square %.3f\n",
                    c + 1, i.true_error * 1e6, w.true_error * 1e6, i.measured * 1e6, w.measured * 1e6, w.chi2_reduced);
        iso += i.true_error / kCampaigns;
        weighted += w.true_error / kCampaigns;
        wins += w.true_error < i.true_error ? 1 : 0;
        // 150 x 3 rows: the reduced chi-square's spread is sqrt(2 / 420) = 0.07.
        RCAL_ASSERT_NEAR(w.chi2_reduced, 1.0, 0.25, 0.0);
    }
    std::printf("  mean over %d campaigns: isotropic %.2f um, tracker weights %.2f um (%d wins)\n", kCampaigns,
                iso * 1e6, weighted * 1e6, wins);
    assert_true(weighted < 0.9 * iso);
    assert_true(wins >= kCampaigns - 1);
}

void test_instrument_options_usage_errors(void** state)
{
    (void)state;
    rcal::TrackerNoise t;
    rcal::parse_tracker_options(rcal::Instrument::LaserTracker, t, std::string("1000,-500,250"),
                                std::string("0.02,0.002"), std::string("0.03,0.01"));
    RCAL_ASSERT_NEAR(t.at.x(), 1.0, 0.0, 1e-12);
    RCAL_ASSERT_NEAR(t.at.y(), -0.5, 0.0, 1e-12);
    RCAL_ASSERT_NEAR(t.radial(2.0), 0.02e-3 + 2.0 * 0.002e-3, 0.0, 1e-12);
    RCAL_ASSERT_NEAR(t.across(2.0), 0.03e-3 + 2.0 * 0.01e-3, 0.0, 1e-12);
    assert_true(rcal::parse_instrument("laser-tracker") == rcal::Instrument::LaserTracker);
    int refused = 0;
    const auto expect = [&refused](const std::function<void()>& f, const char* part) {
        try {
            f();
            fail_msg("accepted (expected an error naming %s)", part);
        } catch (const rcal::UsageError& e) {
            if (std::string(e.what()).find(part) == std::string::npos) {
                fail_msg("'%s' does not name %s", e.what(), part);
            }
            ++refused;
        }
    };
    rcal::TrackerNoise u;
    expect([&] { rcal::parse_instrument("theodolite"); }, "theodolite");
    expect([&] { rcal::parse_tracker_options(rcal::Instrument::Isotropic, u, std::string("0,0,0"), {}, {}); },
           "--instrument laser-tracker");
    expect([&] { rcal::parse_tracker_options(rcal::Instrument::LaserTracker, u, std::string("1,2"), {}, {}); },
           "--tracker-at");
    expect([&] { rcal::parse_tracker_options(rcal::Instrument::LaserTracker, u, {}, std::string("0.01,x"), {}); },
           "--sigma-radial");
    expect([&] { rcal::parse_tracker_options(rcal::Instrument::LaserTracker, u, {}, {}, std::string("0,0.006")); },
           "--sigma-angular");
    assert_int_equal(refused, 5);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_instrument_covariance_and_whitening_of_a_point),
        cmocka_unit_test(test_instrument_tracker_weights_beat_isotropic_ones),
        cmocka_unit_test(test_instrument_options_usage_errors),
    };
    return cmocka_run_group_tests_name("instrument", tests, nullptr, nullptr);
}
