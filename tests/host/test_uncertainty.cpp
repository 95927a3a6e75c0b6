// Standard deviations that mean what they say (issue 16 item 2), against simulated
// campaigns with known errors: a parameter held by its bound is named and its std
// marked unreliable (the parameters whose true error is far beyond the bound are
// exactly among those), none with the default bounds; the std of amoeba's and the
// Kalman filter's answers are labelled a linearisation; the degrees of freedom count only the resolved
// parameters; errors in variables come on by default once the encoder noise is known.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/simulate.hpp"
#include "fit/fit_report.hpp"
#include "fit/identify.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/format.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

struct Campaign {
    rcal::Robot robot;
    rcal::ErrorModel model;
    Eigen::VectorXd truth;
    rcal::Dataset data;
};

// 200 calibration + 50 control poses, errors N(0, 0.5 mm) / N(0, 0.05 deg), noise
// 0.05 mm / 0.01 deg.
Campaign campaign(const std::string& name, const rcal::Measure measure, const std::uint64_t seed,
                  const double limit6 = -1.0)
{
    Campaign c;
    c.robot = rcal::load_robot("tests/data/robots/" + name + ".yaml");
    c.robot.measure = measure;
    c.model = rcal::build_error_model(c.robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(seed));
    c.truth = rcal::random_errors(c.model, 0.5e-3, 0.05 * rcal::kRadPerDeg, rng);
    rcal::Robot sim = c.robot;
    if (limit6 >= 0.0) {  // joint 6 held at one value: what its zero offset does, the tool does too
        sim.joints[5].lower = sim.joints[5].upper = limit6;
    }
    rcal::SimulationOptions so;
    so.poses = 250;
    so.seed = seed;
    c.data = rcal::simulate_poses(sim, c.model.chain.compile(c.truth), so);
    c.data.has_set = true;
    for (size_t k = 0; k < c.data.poses.size(); ++k) {
        c.data.poses[k].set = k < 200 ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
    }
    return c;
}

rcal::IdentifyOptions options()
{
    rcal::IdentifyOptions o;
    o.outliers.mode = rcal::OutlierMode::Off;
    return o;
}

bool mentions(const std::vector<std::string>& warnings, const std::string& name, const std::string& what)
{
    for (const std::string& w : warnings) {
        if (w.rfind(name + " ", 0) == 0 && w.find(what) != std::string::npos) {
            return true;
        }
    }
    return false;
}

void test_uncertainty_parameters_at_their_bound_are_named(void** state)
{
    (void)state;
    const Campaign c = campaign("ur5", rcal::Measure::Position, 7);
    // The default bounds (50 mm, 5 deg): nothing is near them.
    const rcal::Identification free = rcal::identify(c.robot, c.data, options());
    assert_true(free.runs[0].fit.at_bound.empty());
    // Bounds of 0.25 mm / 0.025 deg against true errors of 0.5 mm / 0.05 deg.
    rcal::IdentifyOptions o = options();
    o.bound_length = 0.25e-3;
    o.bound_angle = 0.025 * rcal::kRadPerDeg;
    const rcal::Identification id = rcal::identify(c.robot, c.data, o);
    const rcal::IdentifyRun& run = id.runs[0];
    const std::vector<std::string> warnings = rcal::fit_warnings(id);
    const nlohmann::ordered_json j = rcal::fit_json(id, c.robot, warnings, nullptr, {});
    int far = 0;
    for (size_t a = 0; a < run.selected.size(); ++a) {
        const int k = run.selected[a];
        const rcal::Parameter& p = c.model.params[static_cast<size_t>(k)];
        const double bound = p.kind == rcal::ParamKind::Rotation ? o.bound_angle : o.bound_length;
        const bool held = run.fit.at_its_bound(static_cast<int>(a));
        assert_true(j["parameters"][a]["at_bound"].get<bool>() == held);
        if (std::abs(c.truth[k]) > 2.0 * bound) {
            ++far;
            if (!held) {
                fail_msg("%s: true error %.4g, bound %.4g, fitted %.4g: not flagged", p.name.c_str(), c.truth[k], bound,
                         run.fit.delta[k]);
            }
        }
        if (held) {
            assert_true(std::abs(run.fit.delta[k]) >= rcal::kNearBound * bound * (1.0 - 1e-9));
            assert_true(mentions(warnings, p.name, "ends at its bound"));
            assert_true(mentions(warnings, p.name, "std is unreliable"));
        }
    }
    assert_true(far >= 3);
    assert_int_equal(j["at_bound"].size(), run.fit.at_bound.size());
    std::printf("  UR5 with bounds 0.25 mm / 0.025 deg: %zu of %zu parameters at their bound (%d of them true "
                "errors beyond twice the bound)\n",
                run.fit.at_bound.size(), run.selected.size(), far);
    assert_true(rcal::format_fit(id, c.robot, c.data, warnings, nullptr).find("(at its bound: std unreliable)") !=
                std::string::npos);
}

void test_uncertainty_std_of_other_estimators_are_labelled_a_linearisation(void** state)
{
    (void)state;
    const Campaign c = campaign("puma560", rcal::Measure::Pose, 8);
    rcal::IdentifyOptions o = options();
    o.solvers = {rcal::Solver::Ipopt, rcal::Solver::Linear, rcal::Solver::Kalman};
    const rcal::Identification id = rcal::identify(c.robot, c.data, o);
    const nlohmann::ordered_json j = rcal::fit_json(id, c.robot, rcal::fit_warnings(id), nullptr, {});
    assert_string_equal(j["std_from"].get<std::string>().c_str(), "least-squares");
    assert_string_equal(j["runs"][0]["std_from"].get<std::string>().c_str(), "least-squares");
    assert_string_equal(j["runs"][1]["std_from"].get<std::string>().c_str(), "linearisation");
    assert_true(id.runs[0].fit.least_squares() && id.runs[1].fit.least_squares() && !id.runs[2].fit.least_squares());
    rcal::IdentifyOptions k = options();
    k.solvers = {rcal::Solver::Kalman};
    const rcal::Identification idk = rcal::identify(c.robot, c.data, k);
    const std::string text = rcal::format_fit(idk, c.robot, c.data, rcal::fit_warnings(idk), nullptr);
    assert_true(text.find("a Gauss-Newton linearisation at kalman's answer") != std::string::npos);
}

void test_uncertainty_dof_count_only_resolved_parameters(void** state)
{
    (void)state;
    // Joint 6 never moves: its zero offset and the tool's turn about its axis do the
    // same, one of them is unresolved.
    const Campaign c = campaign("puma560", rcal::Measure::Pose, 9, 0.3);
    const rcal::Identification id = rcal::identify(c.robot, c.data, options());
    const rcal::Resolution& res = id.runs[0].fit.resolution;
    const int m = static_cast<int>(id.runs[0].selected.size());
    const int unresolved = static_cast<int>(res.unresolved.size());
    std::printf("  PUMA 560, joint 6 fixed: %d of %d parameters unresolved, dof %d of %d rows\n", unresolved, m, res.dof,
                res.rows);
    assert_true(unresolved >= 1);
    assert_int_equal(res.rows, 6 * 200);
    assert_int_equal(res.dof, res.rows - (m - unresolved));
    RCAL_ASSERT_NEAR(res.chi2_reduced, res.chi2 / res.dof, 0.0, 1e-12);
}

void test_uncertainty_known_encoder_noise_turns_on_errors_in_variables(void** state)
{
    (void)state;
    const Campaign c = campaign("puma560", rcal::Measure::Pose, 10);
    rcal::IdentifyOptions o = options();
    assert_false(rcal::identify(c.robot, c.data, o).eiv);
    o.sigma_joint_stated = true;
    assert_true(rcal::identify(c.robot, c.data, o).eiv);
    o.eiv = false;  // --no-eiv still wins
    assert_false(rcal::identify(c.robot, c.data, o).eiv);
}

void test_uncertainty_robot_encoder_noise_is_the_default(void** state)
{
    (void)state;
    // A PUMA 560 campaign whose joint readings carry 0.02 deg of encoder noise (at the
    // tool about 0.2 mm, against 0.01 mm / 0.002 deg of the instrument): the robot's
    // encoder_noise (ROBOT.yaml) is the fit's sigma_joint and turns errors in variables
    // on, as --sigma-joint does; a stated sigma wins; the chi-square is then honest.
    const double sj = 0.02 * rcal::kRadPerDeg;
    Campaign c = campaign("puma560", rcal::Measure::Pose, 11);
    rcal::SimulationOptions so;
    so.poses = 250;
    so.seed = 11;
    so.noise_joint = sj;
    so.noise_position = 0.01e-3;
    so.noise_angle = 0.002 * rcal::kRadPerDeg;
    c.data = rcal::simulate_poses(c.robot, c.model.chain.compile(c.truth), so);
    c.data.has_set = true;
    for (size_t k = 0; k < c.data.poses.size(); ++k) {
        c.data.poses[k].set = k < 200 ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
    }
    rcal::IdentifyOptions o = options();
    o.sigma.position = so.noise_position;
    o.sigma.angle = so.noise_angle;

    const rcal::Identification plain = rcal::identify(c.robot, c.data, o);
    rcal::Robot known = c.robot;
    known.encoder_noise.revolute = sj;
    const rcal::Identification from_robot = rcal::identify(known, c.data, o);
    rcal::IdentifyOptions stated = o;
    stated.sigma.joint = sj;
    stated.sigma_joint_stated = true;
    const rcal::Identification from_option = rcal::identify(c.robot, c.data, stated);

    const auto chi2 = [](const rcal::Identification& id) { return id.runs[0].fit.resolution.chi2_reduced; };
    std::printf("  PUMA 560, encoder noise 0.02 deg: reduced chi2 %.2f without it, %.3f with the robot's\n", chi2(plain),
                chi2(from_robot));
    assert_false(plain.eiv);
    assert_true(from_robot.eiv && from_option.eiv);
    RCAL_ASSERT_NEAR(from_robot.problem.sigma.joint, sj, 0.0, 0.0);
    assert_true(from_robot.runs[0].fit.x == from_option.runs[0].fit.x);  // the same fit, bit for bit
    assert_true(chi2(plain) > 10.0);                                    // the encoders unweighted
    assert_true(chi2(from_robot) > 0.8 && chi2(from_robot) < 1.25);     // honest with them

    rcal::IdentifyOptions louder = o;  // a stated sigma wins over the robot's
    louder.sigma.joint = 2.0 * sj;
    louder.sigma_joint_stated = true;
    RCAL_ASSERT_NEAR(rcal::with_encoder_noise(known, louder).sigma.joint, 2.0 * sj, 0.0, 0.0);
    o.eiv = false;  // --no-eiv still wins
    assert_false(rcal::identify(known, c.data, o).eiv);
}


}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uncertainty_parameters_at_their_bound_are_named),
        cmocka_unit_test(test_uncertainty_std_of_other_estimators_are_labelled_a_linearisation),
        cmocka_unit_test(test_uncertainty_dof_count_only_resolved_parameters),
        cmocka_unit_test(test_uncertainty_known_encoder_noise_turns_on_errors_in_variables),
        cmocka_unit_test(test_uncertainty_robot_encoder_noise_is_the_default),
    };
    return cmocka_run_group_tests_name("uncertainty", tests, nullptr, nullptr);
}
