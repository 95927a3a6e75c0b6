// The forward selection of Sec. 11.3 (issue 16 item 4) against independent truth: a
// simulated UR5 (position data, the tests' own FK: rcal_test_fk.hpp) whose true
// errors are in four parameters only. Started from one of them, the in-sample
// selection (mean position error, the 5% rule) adds the other three and stops; the
// cross-validated one stops at the true count too. Every point of the curve equals an
// independent evaluation: the set refitted on its own, and the mean position error
// of the calibration poses (held out: of each fold's poses under the fit without
// them) by the reference FK. The folds are a deterministic, balanced deal; the CLI
// takes `--select`, `--select cv`, `--folds` and shows the curve in --json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/identify.hpp"
#include "fit/selection.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

constexpr int kCalibration = 150;
constexpr int kControl = 100;

struct Campaign {
    rcal::Robot robot;
    rcal::ErrorModel model;
    Eigen::VectorXd truth;
    rcal_model_t true_chain{};
    rcal::Dataset data;             ///< calibration rows first, then control (set column)
    std::vector<std::string> errs;  ///< the parameters with a true error
};

int index_of(const rcal::ErrorModel& m, const std::string& name)
{
    for (size_t k = 0; k < m.params.size(); ++k) {
        if (m.params[k].name == name) {
            return static_cast<int>(k);
        }
    }
    fail_msg("no parameter %s", name.c_str());
    return -1;
}

// UR5 measured by position; true errors only in dq2 (0.1 deg), da3 (1 mm), dalpha4
// (0.1 deg), db4 (0.8 mm); noise 0.02 mm.
Campaign campaign(const std::uint64_t seed)
{
    Campaign c;
    c.robot = rcal::load_robot("tests/data/robots/ur5.yaml");
    c.robot.measure = rcal::Measure::Position;
    c.model = rcal::build_error_model(c.robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    c.truth = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.model.params.size()));
    c.errs = {"dq2", "da3", "dalpha4", "db4"};
    const double value[] = {0.1 * rcal::kRadPerDeg, 1e-3, -0.1 * rcal::kRadPerDeg, 0.8e-3};
    for (size_t i = 0; i < c.errs.size(); ++i) {
        c.truth[index_of(c.model, c.errs[i])] = value[i];
    }
    c.true_chain = c.model.chain.compile(c.truth);
    rcal::SimulationOptions so;
    so.poses = kCalibration + kControl;
    so.seed = seed;
    so.noise_position = 0.02e-3;
    c.data = rcal_test::reference_poses(c.robot, c.true_chain, so);
    c.data.file = "ur5.csv";
    c.data.has_set = true;
    for (int k = 0; k < so.poses; ++k) {
        c.data.poses[static_cast<size_t>(k)].set = k < kCalibration ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
    }
    return c;
}

rcal::IdentifyOptions options(const std::vector<std::string>& params)
{
    rcal::IdentifyOptions o;
    o.outliers.mode = rcal::OutlierMode::Off;
    o.params = params;
    o.sigma.position = 0.02e-3;
    return o;
}

std::vector<std::size_t> rows(const int from, const int to)
{
    std::vector<std::size_t> r;
    for (int k = from; k < to; ++k) {
        r.push_back(static_cast<std::size_t>(k));
    }
    return r;
}

std::vector<std::string> names(const rcal::ErrorModel& m, const std::vector<int>& idx)
{
    std::vector<std::string> out;
    for (const int k : idx) {
        out.push_back(m.params[static_cast<size_t>(k)].name);
    }
    return out;
}

// The set fitted alone on `poses` of c.data (all as calibration poses): its chain.
rcal_model_t refit(const Campaign& c, const std::vector<std::string>& set, const std::vector<std::size_t>& poses)
{
    rcal::Dataset d = c.data;
    d.has_set = false;
    d.poses.clear();
    for (const std::size_t k : poses) {
        d.poses.push_back(c.data.poses[k]);
    }
    const rcal::Identification id = rcal::identify(c.robot, d, options(set));
    assert_true(id.runs[0].fit.meaningful());
    return id.model.chain.compile(id.runs[0].fit.delta);
}

// The sets along the curve: the starting set, then each step's addition to the sets
// kept before it.
std::vector<std::vector<std::string>> curve_sets(const rcal::Identification& id, const std::vector<std::string>& start)
{
    std::vector<std::vector<std::string>> sets = {start};
    std::vector<std::string> kept = start;
    for (size_t i = 1; i < id.runs[0].steps.size(); ++i) {
        const rcal::SelectionStep& s = id.runs[0].steps[i];
        std::vector<std::string> next = kept;
        next.push_back(id.model.params[static_cast<size_t>(s.added)].name);
        sets.push_back(next);
        if (s.accepted) {
            kept = next;
        }
    }
    return sets;
}

void test_selection_in_sample_adds_the_true_errors_and_stops(void**)
{
    for (const std::uint64_t seed : {11u, 12u}) {
        const Campaign c = campaign(seed);
        rcal::IdentifyOptions o = options({"dq2"});
        o.select.mode = rcal::SelectMode::InSample;
        const rcal::Identification id = rcal::identify(c.robot, c.data, o);
        const rcal::IdentifyRun& run = id.runs[0];
        std::vector<std::string> got = names(id.model, run.selected);
        std::string list;
        for (const std::string& n : got) {
            list += " " + n;
        }
        std::printf("  seed %d: selected%s (%zu points on the curve; %s)\n", static_cast<int>(seed), list.c_str(),
                    run.steps.size(), run.stop.c_str());
        for (const std::string& e : c.errs) {
            if (std::find(got.begin(), got.end(), e) == got.end()) {
                fail_msg("seed %d: %s (a true error) not selected", static_cast<int>(seed), e.c_str());
            }
        }
        assert_int_equal(got.size(), c.errs.size());
        assert_false(run.steps.back().accepted);
        assert_true(run.steps.back().gain < 0.05);
        assert_true(run.stop.find("under 5%") != std::string::npos);
        // The curve against an independent evaluation.
        const std::vector<std::vector<std::string>> sets = curve_sets(id, {"dq2"});
        for (size_t i = 0; i < sets.size(); ++i) {
            const rcal::SelectionStep& s = run.steps[i];
            assert_int_equal(s.parameters, sets[i].size());
            const double mean = rcal_test::reference_mean_mm(refit(c, sets[i], rows(0, kCalibration)), c.data,
                                                             rows(0, kCalibration));
            RCAL_ASSERT_NEAR(s.calibration * 1e3, mean, 1e-4 * mean, 1e-7);
            assert_true(std::isnan(s.held_out));
            if (i > 0) {
                const double before = run.steps[i - 1].calibration;
                RCAL_ASSERT_NEAR(s.gain, (before - s.calibration) / before, 0.0, 1e-12);
            }
        }
        // The control error reaches the floor (the true robot's on the same poses).
        const double floor = rcal_test::reference_mean_mm(c.true_chain, c.data, rows(kCalibration, kCalibration + kControl));
        const double after = run.after.control.position_mm.mean;
        std::printf("  seed %d: control %.4f mm, floor %.4f mm\n", static_cast<int>(seed), after, floor);
        assert_true(after < 1.05 * floor);
    }
}

void cross_validated(const std::uint64_t seed)
{
    const Campaign c = campaign(seed);
    rcal::IdentifyOptions o = options({"dq2"});
    o.select.mode = rcal::SelectMode::CrossValidated;
    o.select.folds = 5;
    o.seed = 3;
    const rcal::Identification id = rcal::identify(c.robot, c.data, o);
    const rcal::IdentifyRun& run = id.runs[0];
    const std::vector<std::string> got = names(id.model, run.selected);
    std::printf("  cv, seed %d: %zu selected (true 4), %zu points, %d fits; %s\n", static_cast<int>(seed), got.size(),
                run.steps.size(), run.fits, run.stop.c_str());
    // Held-out values: each fold's poses under the set fitted without them, by the
    // reference FK, pooled.
    const std::vector<int> fold = rcal::assign_folds(kCalibration, 5, 3);
    const std::vector<std::vector<std::string>> sets = curve_sets(id, {"dq2"});
    for (size_t i = 0; i < sets.size(); ++i) {
        double sum = 0.0;
        for (int f = 0; f < 5; ++f) {
            std::vector<std::size_t> train;
            std::vector<std::size_t> test;
            for (int k = 0; k < kCalibration; ++k) {
                (fold[static_cast<size_t>(k)] == f ? test : train).push_back(static_cast<std::size_t>(k));
            }
            sum += rcal_test::reference_mean_mm(refit(c, sets[i], train), c.data, test) * static_cast<double>(test.size());
        }
        const double held_out = sum / kCalibration;
        const rcal::SelectionStep& s = run.steps[i];
        std::printf("    %d parameters: calibration %.5f mm, held out %.5f mm (independent %.5f)\n", s.parameters,
                    s.calibration * 1e3, s.held_out * 1e3, held_out);
        RCAL_ASSERT_NEAR(s.held_out * 1e3, held_out, 1e-4 * held_out, 1e-7);
    }
    assert_true(got.size() >= c.errs.size() && got.size() <= c.errs.size() + 1);
    for (const std::string& e : c.errs) {
        assert_true(std::find(got.begin(), got.end(), e) != got.end());
    }
    assert_false(run.steps.back().accepted);
    assert_true(run.stop.find("standard error") != std::string::npos);
}

void test_selection_cross_validated_stops_at_the_true_count(void**)
{
    cross_validated(13);
    cross_validated(14);
}

void test_selection_folds_are_a_balanced_deterministic_deal(void**)
{
    const std::vector<int> a = rcal::assign_folds(103, 5, 7);
    assert_true(a == rcal::assign_folds(103, 5, 7));
    assert_false(a == rcal::assign_folds(103, 5, 8));
    int size[5] = {};
    for (const int f : a) {
        assert_true(f >= 0 && f < 5);
        ++size[f];
    }
    for (const int s : size) {
        assert_true(s == 20 || s == 21);
    }
    bool threw = false;
    try {
        (void)rcal::assign_folds(4, 5, 1);
    } catch (const rcal::UsageError&) {
        threw = true;
    }
    assert_true(threw);
}

void test_selection_cli_options_and_json(void**)
{
    const std::string dir = rcal_test::scratch_dir();
    const std::string robot = "tests/data/robots/ur5.yaml";
    assert_int_equal(rcal_test::run_rcal("simulate " + robot + " -n 60 --seed 5 -o " + dir + "/d.csv").status, 0);
    const std::string fit = "fit " + robot + " " + dir + "/d.csv --params dq2,da3 --outliers off --json ";
    for (const std::string& variant : {std::string("--select"), std::string("--select cv --folds 4"),
                                       std::string("--select=in-sample")}) {
        const rcal_test::Run r = rcal_test::run_rcal(fit + variant);
        if (r.status != 0) {
            fail_msg("%s: %d %s", variant.c_str(), r.status, r.err.c_str());
        }
        const nlohmann::json j = nlohmann::json::parse(r.out);
        const nlohmann::json& s = j["selection"];
        const bool cv = variant.find("cv") != std::string::npos;
        assert_string_equal(s["mode"].get<std::string>().c_str(), cv ? "cv" : "in-sample");
        assert_string_equal(s["criterion"].get<std::string>().c_str(), "mean_position_error");
        assert_true(s["curve"].size() >= 2);
        assert_true(s["curve"][0]["added"].is_null());
        assert_int_equal(s["curve"][0]["parameters"].get<int>(), 2);
        assert_true(s["curve"][1]["calibration_mm"].is_number());
        assert_true(s["curve"][1]["held_out_mm"].is_number() == cv);
        assert_true(cv ? s["folds"].get<int>() == 4 : s["folds"].is_null());
        assert_true(j["selected"] == s["added"]);
    }
    assert_true(nlohmann::json::parse(rcal_test::run_rcal(fit).out)["selection"].is_null());
    assert_int_equal(rcal_test::run_rcal(fit + "--select=bogus").status, 2);
    assert_int_equal(rcal_test::run_rcal(fit + "--folds 3").status, 2);            // without cv
    assert_int_equal(rcal_test::run_rcal(fit + "--select cv --folds 1").status, 2);
    assert_int_equal(rcal_test::run_rcal(fit + "--select cv --folds 99").status, 2);  // more than the poses
}

int setup(void**) { return rcal_test::make_scratch_dir("selection"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_selection_in_sample_adds_the_true_errors_and_stops),
        cmocka_unit_test(test_selection_cross_validated_stops_at_the_true_count),
        cmocka_unit_test(test_selection_folds_are_a_balanced_deterministic_deal),
        cmocka_unit_test(test_selection_cli_options_and_json),
    };
    return cmocka_run_group_tests_name("selection", tests, setup, teardown);
}
