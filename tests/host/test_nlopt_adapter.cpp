// Nelder-Mead (NLopt's LN_NELDERMEAD) on functions with known minima: a quadratic,
// Rosenbrock, an optimum on a bound; limits and errors.
#include <cmath>
#include <stdexcept>
#include <string>

#include "fit/nlopt_adapter.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

double quadratic(const Eigen::VectorXd& x)
{
    // Minimum 0.75 at (1, -2, 0.5), different curvature per axis.
    return (x[0] - 1) * (x[0] - 1) + 10 * (x[1] + 2) * (x[1] + 2) + 0.1 * (x[2] - 0.5) * (x[2] - 0.5) + 0.75;
}

double rosenbrock(const Eigen::VectorXd& x)
{
    return 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1 - x[0]) * (1 - x[0]);
}

void test_nelder_mead_finds_the_quadratic_minimum(void**)
{
    rcal::NelderMeadOptions o;
    o.initial_step = Eigen::Vector3d(0.5, 0.5, 0.5);
    const rcal::SolveReport r = rcal::minimize_nelder_mead(quadratic, Eigen::Vector3d::Zero(), o);
    assert_true(r.termination == rcal::Termination::Converged);
    RCAL_ASSERT_NEAR(r.x[0], 1.0, 1e-6, 0);
    RCAL_ASSERT_NEAR(r.x[1], -2.0, 1e-6, 0);
    RCAL_ASSERT_NEAR(r.x[2], 0.5, 1e-5, 0);
    RCAL_ASSERT_NEAR(r.final_cost, 0.75, 1e-11, 0);
    RCAL_ASSERT_NEAR(r.initial_cost, quadratic(Eigen::Vector3d::Zero()), 0, 0);
    assert_true(r.evaluations > 10 && r.seconds >= r.evaluation_seconds);
}

void test_nelder_mead_follows_the_rosenbrock_valley(void**)
{
    rcal::NelderMeadOptions o;
    o.xtol_rel = 1e-12;
    o.ftol_rel = 0;
    const rcal::SolveReport r = rcal::minimize_nelder_mead(rosenbrock, Eigen::Vector2d(-1.2, 1.0), o);
    assert_true(r.success());
    RCAL_ASSERT_NEAR(r.x[0], 1.0, 1e-6, 0);
    RCAL_ASSERT_NEAR(r.x[1], 1.0, 2e-6, 0);
}

void test_nelder_mead_respects_bounds(void**)
{
    rcal::NelderMeadOptions o;
    o.lower = Eigen::Vector3d(-10, -1, -10);  // the free minimum has x1 = -2
    o.upper = Eigen::Vector3d(0.5, 10, 10);   // ... and x0 = 1
    const rcal::SolveReport r = rcal::minimize_nelder_mead(quadratic, Eigen::Vector3d::Zero(), o);
    assert_true(r.success());
    RCAL_ASSERT_NEAR(r.x[0], 0.5, 1e-6, 0);
    RCAL_ASSERT_NEAR(r.x[1], -1.0, 1e-6, 0);
    RCAL_ASSERT_NEAR(r.x[2], 0.5, 1e-4, 0);
    assert_true(r.x[0] <= 0.5 && r.x[1] >= -1.0);
}

void test_nelder_mead_limits_and_errors(void**)
{
    rcal::NelderMeadOptions o;
    o.max_evaluations = 25;
    rcal::SolveReport r = rcal::minimize_nelder_mead(rosenbrock, Eigen::Vector2d(-1.2, 1.0), o);
    assert_true(r.termination == rcal::Termination::MaxIterations);
    assert_false(r.success());
    assert_true(r.evaluations <= 26);
    assert_int_equal(r.x.size(), 2);
    // A start outside the bounds, bad sizes and tolerances: a failure report, no run.
    o = {};
    o.lower = Eigen::Vector2d(0, 0);
    r = rcal::minimize_nelder_mead(rosenbrock, Eigen::Vector2d(-1.2, 1.0), o);
    assert_true(r.termination == rcal::Termination::Failure);
    assert_int_equal(r.x.size(), 0);
    o = {};
    o.initial_step = Eigen::Vector3d(1, 1, 1);
    r = rcal::minimize_nelder_mead(rosenbrock, Eigen::Vector2d(-1.2, 1.0), o);
    assert_true(r.termination == rcal::Termination::Failure);
    assert_true(r.message.find("initial_step") != std::string::npos);
    o = {};
    o.xtol_rel = -1;
    r = rcal::minimize_nelder_mead(rosenbrock, Eigen::Vector2d(-1.2, 1.0), o);
    assert_true(r.termination == rcal::Termination::Failure);
    // NaN counts as +infinity: the search avoids x0 > 2 and still converges.
    r = rcal::minimize_nelder_mead([](const Eigen::VectorXd& x) { return x[0] > 2 ? NAN : quadratic(x); },
                                   Eigen::Vector3d::Zero(), {});
    assert_true(r.success());
    RCAL_ASSERT_NEAR(r.x[0], 1.0, 1e-5, 0);
    // An exception from the function stops the search and propagates.
    int calls = 0;
    try {
        (void)rcal::minimize_nelder_mead(
            [&](const Eigen::VectorXd& x) {
                if (++calls == 5) {
                    throw std::runtime_error("model failed");
                }
                return quadratic(x);
            },
            Eigen::Vector3d::Zero(), {});
        fail_msg("no exception");
    } catch (const std::runtime_error& e) {
        assert_string_equal(e.what(), "model failed");
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nelder_mead_finds_the_quadratic_minimum),
        cmocka_unit_test(test_nelder_mead_follows_the_rosenbrock_valley),
        cmocka_unit_test(test_nelder_mead_respects_bounds),
        cmocka_unit_test(test_nelder_mead_limits_and_errors),
    };
    return cmocka_run_group_tests_name("nlopt_adapter", tests, nullptr, nullptr);
}
