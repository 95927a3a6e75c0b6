// Gross errors in the calibration poses (issue 16) against known truth: simulated
// campaigns of the PUMA 560 (pose data), the Stanford arm (pose data) and the UR5
// (position data), 200 calibration and 100 control poses each, with 5% of the
// calibration poses given a 5-50 mm error in a random direction and two neighbouring
// rows' joint readings swapped. The default fit names at least 90% of them, raises
// at most one false alarm per 100 clean poses and reaches the clean fit's control
// error within 10%; without the test the same data is far worse (so the test can
// fail). Also: the chi-square quantiles against tables, a refusal to remove more
// than the allowed share (exit 1 naming them), --outliers LIST, and a clean campaign
// left as it is.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>
#include <set>
#include <string>
#include <vector>

#include "data/simulate.hpp"
#include "fit/identify.hpp"
#include "fit/outliers.hpp"
#include "fit/statistics.hpp"
#include "model/error_model.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

constexpr int kCalibration = 200;
constexpr int kControl = 100;

struct Campaign {
    rcal::Robot robot;
    rcal::Dataset clean;
    rcal::Dataset dirty;
    std::set<std::string> injected;  ///< ids of the poses made bad
};

rcal::Robot arm(const std::string& name, const int G)
{
    rcal::Robot r = rcal::load_robot("tests/data/robots/" + name + ".yaml");
    r.measure = G == 3 ? rcal::Measure::Position : rcal::Measure::Pose;
    return r;
}

// A true robot with errors N(0, 0.5 mm) / N(0, 0.05 deg), noise 0.05 mm / 0.01 deg
// (the fit's default sigmas); the first kCalibration rows calibrate.
Campaign campaign(const rcal::Robot& robot, const std::uint64_t seed, const double bad_share = 0.05)
{
    Campaign c;
    c.robot = robot;
    const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(seed));
    const Eigen::VectorXd truth = rcal::random_errors(model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
    rcal::SimulationOptions so;
    so.poses = kCalibration + kControl;
    so.noise_position = 0.05e-3;
    so.noise_angle = 0.01 * rcal::kRadPerDeg;
    so.seed = seed;
    c.clean = rcal::simulate_poses(robot, model.chain.compile(truth), so);
    c.clean.has_set = true;
    for (int k = 0; k < kCalibration + kControl; ++k) {
        c.clean.poses[static_cast<size_t>(k)].set = k < kCalibration ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
    }
    c.dirty = c.clean;
    // Gross position errors on distinct calibration poses, then a swapped pair of
    // neighbouring rows' joint readings among the others.
    const int gross = static_cast<int>(std::lround(bad_share * kCalibration));
    rcal::Rng pick(seed * 7919 + 11);
    std::vector<int> rows;
    while (static_cast<int>(rows.size()) < gross + 2) {
        const int k = std::min(kCalibration - 2, static_cast<int>(pick.uniform(0.0, kCalibration - 1)));
        const bool pair = static_cast<int>(rows.size()) == gross;
        const auto used = [&rows](const int r) { return std::find(rows.begin(), rows.end(), r) != rows.end(); };
        if (used(k) || (pair && used(k + 1))) {
            continue;
        }
        rows.push_back(k);
        if (pair) {
            rows.push_back(k + 1);
        }
    }
    for (int i = 0; i < gross; ++i) {
        rcal::Pose& p = c.dirty.poses[static_cast<size_t>(rows[static_cast<size_t>(i)])];
        const Eigen::Vector3d u = Eigen::Vector3d(pick.normal(), pick.normal(), pick.normal()).normalized();
        p.position += pick.uniform(5e-3, 50e-3) * u;
        c.injected.insert(p.id);
    }
    rcal::Pose& a = c.dirty.poses[static_cast<size_t>(rows[static_cast<size_t>(gross)])];
    rcal::Pose& b = c.dirty.poses[static_cast<size_t>(rows[static_cast<size_t>(gross) + 1])];
    std::swap(a.q, b.q);
    c.injected.insert(a.id);
    c.injected.insert(b.id);
    return c;
}

rcal::Identification fit(const Campaign& c, const rcal::Dataset& data, const rcal::OutlierMode mode)
{
    rcal::IdentifyOptions o;
    o.outliers.mode = mode;
    rcal::Identification id = rcal::identify(c.robot, data, o);
    const std::string why = rcal::meaningless(id, 0);
    if (!why.empty()) {
        fail_msg("%s: %s", c.robot.name.c_str(), why.c_str());
    }
    return id;
}

double control_mm(const rcal::Identification& id) { return id.runs[0].after.control.position_mm.mean; }

void test_outliers_chi2_quantiles_match_the_tables(void**)
{
    // Abramowitz & Stegun Table 26.8 / any chi-square table.
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(3, 0.5), 2.366, 0, 2e-4);
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(3, 0.95), 7.815, 0, 2e-4);
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(3, 0.999), 16.266, 0, 2e-4);
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(5, 0.999), 20.515, 0, 2e-4);
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(6, 0.5), 5.348, 0, 2e-4);
    RCAL_ASSERT_NEAR(rcal::chi2_quantile(6, 0.999), 22.458, 0, 2e-4);
}

void test_outliers_are_named_and_the_fit_reaches_the_clean_one(void**)
{
    struct Arm {
        const char* name;
        int G;
    };
    int injected = 0;
    int named = 0;
    int false_alarms = 0;
    int clean_poses = 0;
    for (const Arm& a : {Arm{"puma560", 6}, Arm{"stanford", 6}, Arm{"ur5", 3}}) {
        for (const std::uint64_t seed : {1u, 2u}) {
            const Campaign c = campaign(arm(a.name, a.G), seed);
            const rcal::Identification clean = fit(c, c.clean, rcal::OutlierMode::Off);
            const rcal::Identification plain = fit(c, c.dirty, rcal::OutlierMode::Off);
            const rcal::Identification robust = fit(c, c.dirty, rcal::OutlierMode::Auto);
            int hits = 0;
            for (const rcal::RemovedPose& r : robust.outliers.removed) {
                hits += c.injected.count(r.id) ? 1 : 0;
            }
            const int alarms = static_cast<int>(robust.outliers.removed.size()) - hits;
            std::printf("  %-8s seed %d: control %.3f mm nominal, %.4f mm clean, %.3f mm plain, %.4f mm with the test "
                        "(%.3fx); named %d of %zu, %d false alarms; %d rounds\n",
                        a.name, static_cast<int>(seed), clean.before.control.position_mm.mean, control_mm(clean), control_mm(plain), control_mm(robust),
                        control_mm(robust) / control_mm(clean), hits, c.injected.size(), alarms,
                        robust.outliers.detection.rounds);
            assert_true(robust.outliers.tested);
            // The injection matters: the plain fit bends to it.
            assert_true(control_mm(plain) > 3.0 * control_mm(clean));
            assert_true(control_mm(robust) <= 1.10 * control_mm(clean));
            assert_int_equal(robust.split.calibration.size(), kCalibration - robust.outliers.removed.size());
            injected += static_cast<int>(c.injected.size());
            named += hits;
            false_alarms += alarms;
            clean_poses += kCalibration - static_cast<int>(c.injected.size());
            // The clean campaign: at most one false alarm per 100 poses here too.
            const rcal::Identification untouched = fit(c, c.clean, rcal::OutlierMode::Auto);
            false_alarms += static_cast<int>(untouched.outliers.removed.size());
            clean_poses += kCalibration;
        }
    }
    std::printf("  named %d of %d injected outliers; %d false alarms in %d clean poses\n", named, injected,
                false_alarms, clean_poses);
    assert_true(named >= 0.9 * injected);
    assert_true(false_alarms <= clean_poses / 100);
}

void test_outliers_more_than_the_share_are_refused_by_name(void**)
{
    const Campaign c = campaign(arm("ur5", 3), 3, 0.15);
    rcal::IdentifyOptions o;
    try {
        (void)rcal::identify(c.robot, c.dirty, o);
        fail_msg("30 gross errors of 200 were accepted");
    } catch (const rcal::ComputeError& e) {
        const std::string what = e.what();
        assert_true(what.find("more than the 10%") != std::string::npos);
        for (const std::string& id : c.injected) {
            if (what.find(" " + id + " (line ") == std::string::npos && what.find(": " + id + " (line ") == std::string::npos) {
                fail_msg("pose %s not named in: %s", id.c_str(), what.c_str());
            }
        }
        assert_true(e.context().find("\"outlier_test\"") != std::string::npos);
    }
    // A larger share allowed: removed, and the fit is good again.
    o.outliers.max_share = 0.2;
    const rcal::Identification id = rcal::identify(c.robot, c.dirty, o);
    assert_true(10 * id.outliers.removed.size() >= 9 * c.injected.size());
    const Campaign clean = campaign(arm("ur5", 3), 3, 0.0);
    rcal::IdentifyOptions off;
    off.outliers.mode = rcal::OutlierMode::Off;
    const rcal::Identification reference = rcal::identify(clean.robot, clean.clean, off);
    assert_true(control_mm(id) <= 1.10 * control_mm(reference));
}

// Few poses per parameter, as a planned campaign has (30 poses for seed5's 25
// parameters, 36 for the PUMA 560's 30): every pose carries a large share of the fit
// (leverage), which a scale from the raw residuals' median mistakes for a small noise;
// the test's scale comes out near 1 (the simulated noise is the sigmas) and clean
// poses stay (at most one false alarm per 100).
void test_outliers_few_poses_per_parameter_raise_no_false_alarm(void**)
{
    int alarms = 0;
    int poses = 0;
    double scales = 0.0;
    int campaigns = 0;
    for (const auto& [name, K] : {std::pair<const char*, int>{"seed5", 30}, {"puma560", 36}}) {
        const rcal::Robot robot = rcal::load_robot(std::string("tests/data/robots/") + name + ".yaml");
        const rcal::ErrorModel model = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
        for (const std::uint64_t seed : {11u, 12u, 13u, 14u, 15u}) {
            rcal::Rng rng(rcal::error_seed(seed));
            const Eigen::VectorXd truth = rcal::random_errors(model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
            rcal::SimulationOptions so;
            so.poses = K;
            so.noise_position = 0.05e-3;
            so.noise_angle = 0.01 * rcal::kRadPerDeg;
            so.seed = seed;
            const rcal::Dataset data = rcal::simulate_poses(robot, model.chain.compile(truth), so);
            rcal::IdentifyOptions o;
            const rcal::Identification id = rcal::identify(robot, data, o);
            assert_true(id.outliers.tested);
            const double scale = id.outliers.detection.scale;
            std::printf("  %-8s %d poses, %zu parameters, seed %d: robust scale %.3f, %zu removed\n", name, K,
                        model.params.size(), static_cast<int>(seed), scale, id.outliers.removed.size());
            assert_true(scale > 0.75 && scale < 1.3);
            scales += scale;
            ++campaigns;
            alarms += static_cast<int>(id.outliers.removed.size());
            poses += K;
        }
    }
    // Unbiased on average (a scale from the raw residuals: 0.887 on these campaigns).
    std::printf("  mean robust scale %.3f; %d false alarms in %d clean poses\n", scales / campaigns, alarms, poses);
    assert_true(scales / campaigns > 0.92 && scales / campaigns < 1.08);
    assert_true(alarms <= poses / 100);
}

void test_outliers_list_removes_the_poses_named(void**)
{
    const Campaign c = campaign(arm("puma560", 6), 4);
    rcal::IdentifyOptions o = rcal::IdentifyOptions{};
    o.outliers = rcal::parse_outlier_policy(std::string(*c.injected.begin()) + ",17");
    assert_true(o.outliers.mode == rcal::OutlierMode::List);
    const rcal::Identification id = rcal::identify(c.robot, c.dirty, o);
    assert_int_equal(id.outliers.removed.size(), 2);
    assert_false(id.outliers.tested);
    assert_int_equal(id.split.calibration.size(), kCalibration - 2);
    assert_string_equal(id.outliers.removed[1].id.c_str(), "17");
    assert_int_equal(id.outliers.removed[1].line, c.dirty.poses[16].line);
    // A control pose, an unknown id, an empty item: usage errors.
    for (const std::string bad : {"250", "nope", "3,,4"}) {
        try {
            o.outliers = rcal::parse_outlier_policy(bad);
            (void)rcal::identify(c.robot, c.dirty, o);
            fail_msg("--outliers %s was accepted", bad.c_str());
        } catch (const rcal::UsageError& e) {
            assert_true(std::string(e.what()).find("--outliers") != std::string::npos);
        }
    }
}

// The test's answer does not depend on the thread count (fixed slabs of poses, sums in
// slab order), and the fit after it, which Ipopt starts from the robust solution, is
// the same minimum as a fit from the nominal without the same poses (--outliers LIST).
void test_outliers_threads_and_the_warm_refit_agree(void**)
{
    const Campaign c = campaign(arm("puma560", 6), 1);
    std::vector<rcal::Identification> ids;
    for (const int threads : {1, 3}) {
        rcal::IdentifyOptions o;
        o.fit.threads = threads;
        ids.push_back(rcal::identify(c.robot, c.dirty, o));
    }
    const rcal::OutlierReport& a = ids[0].outliers;
    const rcal::OutlierReport& b = ids[1].outliers;
    assert_true(a.tested && b.tested);
    assert_int_equal(a.removed.size(), b.removed.size());
    assert_true(a.removed.size() >= 10);
    for (size_t i = 0; i < a.removed.size(); ++i) {
        assert_string_equal(a.removed[i].id.c_str(), b.removed[i].id.c_str());
        assert_true(std::memcmp(&a.removed[i].standardised, &b.removed[i].standardised, sizeof(double)) == 0);
    }
    assert_true(std::memcmp(&a.detection.scale, &b.detection.scale, sizeof(double)) == 0);
    assert_true(a.detection.x == b.detection.x);
    std::string list;
    for (const rcal::RemovedPose& r : a.removed) {
        list += (list.empty() ? "" : ",") + r.id;
    }
    rcal::IdentifyOptions o;
    o.outliers = rcal::parse_outlier_policy(list);
    const rcal::Identification cold = rcal::identify(c.robot, c.dirty, o);
    const rcal::FitResult& warm = ids[0].runs[0].fit;
    const rcal::FitResult& nominal = cold.runs[0].fit;
    assert_int_equal(warm.delta.size(), nominal.delta.size());
    double worst = 0.0;  // the largest parameter difference in units of its std
    for (size_t j = 0; j < ids[0].problem.selected.size(); ++j) {
        const auto k = static_cast<Eigen::Index>(ids[0].problem.selected[j]);
        const double sd = nominal.resolution.std[static_cast<Eigen::Index>(j)];  // SI
        worst = std::max(worst, std::abs(warm.delta[k] - nominal.delta[k]) / sd);
    }
    std::printf("    warm refit (%d Ipopt iterations) against the nominal start (%d): largest difference %.2e std, "
                "control %.6f / %.6f mm\n",
                warm.report.iterations, nominal.report.iterations, worst, control_mm(ids[0]), control_mm(cold));
    assert_true(worst < 1e-3);
    RCAL_ASSERT_NEAR(control_mm(ids[0]), control_mm(cold), 1e-6, 1e-6);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_outliers_chi2_quantiles_match_the_tables),
        cmocka_unit_test(test_outliers_are_named_and_the_fit_reaches_the_clean_one),
        cmocka_unit_test(test_outliers_more_than_the_share_are_refused_by_name),
        cmocka_unit_test(test_outliers_list_removes_the_poses_named),
        cmocka_unit_test(test_outliers_few_poses_per_parameter_raise_no_false_alarm),
        cmocka_unit_test(test_outliers_threads_and_the_warm_refit_agree),
    };
    return cmocka_run_group_tests_name("outliers", tests, nullptr, nullptr);
}
