// Ipopt on least-squares problems with known solutions: an exact exponential fit,
// Rosenbrock, an optimum on a bound, and an errors-in-variables arrowhead against a
// Gauss-Newton solution computed independently in plain Eigen. Also: silence, callbacks, bad input.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "fit/ipopt_adapter.hpp"
#include "rcal_test_lsq.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void expect_success(const rcal::SolveReport& r)
{
    if (!r.success()) {
        fail_msg("not converged: %s (%s)", r.message.c_str(), rcal::termination_name(r.termination));
    }
    assert_true(r.iterations > 0);
    assert_true(r.final_cost <= r.initial_cost);
    assert_true(r.seconds > 0 && r.evaluation_seconds <= r.seconds);
}

void test_ipopt_exponential_fit_recovers_the_parameters(void**)
{
    const rcal_test::FnProblem p = rcal_test::exponential_fit();
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, {});
    expect_success(r);
    RCAL_ASSERT_NEAR(r.x[0], 2.5, 1e-9, 0);
    RCAL_ASSERT_NEAR(r.x[1], -1.3, 1e-9, 0);
    RCAL_ASSERT_NEAR(r.final_cost, 0, 1e-18, 0);
}

void test_ipopt_rosenbrock_reaches_the_valley_floor(void**)
{
    const rcal_test::FnProblem p = rcal_test::rosenbrock();
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, {});
    expect_success(r);
    RCAL_ASSERT_NEAR(r.x[0], 1.0, 1e-8, 0);
    RCAL_ASSERT_NEAR(r.x[1], 1.0, 1e-8, 0);
}

void test_ipopt_optimum_on_a_bound_stays_feasible(void**)
{
    // r = (x0 - 3, x1 + 2, x2 + 5) with x0 <= 1 and x2 >= 0: the optimum (1, -2, 0).
    rcal::LeastSquaresSpec s(3);
    s.add_block(3, {0, 1, 2});
    s.upper[0] = 1.0;
    s.lower[2] = 0.0;
    s.start << 0.0, 0.0, 0.5;
    const rcal_test::FnProblem p(s, [](size_t, const double* x, double* r, double* J) {
        r[0] = x[0] - 3.0;
        r[1] = x[1] + 2.0;
        r[2] = x[2] + 5.0;
        if (J != nullptr) {
            for (int i = 0; i < 9; ++i) {
                J[i] = (i % 4 == 0) ? 1.0 : 0.0;
            }
        }
    });
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, {});
    expect_success(r);
    RCAL_ASSERT_NEAR(r.x[0], 1.0, 1e-7, 0);
    RCAL_ASSERT_NEAR(r.x[1], -2.0, 1e-9, 0);
    RCAL_ASSERT_NEAR(r.x[2], 0.0, 1e-7, 0);
    assert_true(r.x[0] <= 1.0 && r.x[2] >= 0.0);
    RCAL_ASSERT_NEAR(r.final_cost, 0.5 * (4.0 + 25.0), 1e-6, 0);
}

void test_ipopt_arrowhead_matches_reference_gauss_newton(void**)
{
    const rcal_test::Arrowhead p(400);
    const Eigen::VectorXd ref = rcal_test::reference_gauss_newton(p);
    rcal::IpoptOptions o;
    o.threads = 2;
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    expect_success(r);
    assert_int_equal(r.x.size(), ref.size());
    // The reference converged to the truth's neighbourhood ...
    RCAL_ASSERT_NEAR(ref[0], 2.0, 0.05, 0);
    RCAL_ASSERT_NEAR(ref[1], -0.7, 0.05, 0);
    RCAL_ASSERT_NEAR(ref[2], 0.3, 0.05, 0);
    // ... and Ipopt to the same minimum, globals and every local.
    RCAL_ASSERT_NEAR((r.x - ref).cwiseAbs().maxCoeff(), 0, 1e-8, 0);
}

void test_ipopt_is_silent_and_calls_back_every_iteration(void**)
{
    // Catch anything written to stdout or stderr during the solve.
    std::fflush(stdout);
    std::fflush(stderr);
    std::FILE* capture = std::tmpfile();
    assert_non_null(capture);
    const int out = dup(1);
    const int err = dup(2);
    dup2(fileno(capture), 1);
    dup2(fileno(capture), 2);
    int calls = 0;
    int last = -1;
    rcal::IpoptOptions o;
    o.on_iteration = [&](const rcal::IterationInfo& info) {
        ++calls;
        last = info.iteration;
        return !rcal::format_progress(info).empty();
    };
    const rcal_test::FnProblem p = rcal_test::rosenbrock();
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    std::fflush(stdout);
    std::fflush(stderr);
    dup2(out, 1);
    dup2(err, 2);
    close(out);
    close(err);
    const long written = std::ftell(capture);
    std::fclose(capture);
    assert_int_equal(written, 0);
    expect_success(r);
    assert_int_equal(calls, r.iterations + 1);  // iteration 0 too
    assert_int_equal(last, r.iterations);
}

void test_ipopt_callback_can_stop_and_limits_hold(void**)
{
    const rcal_test::FnProblem p = rcal_test::rosenbrock();
    rcal::IpoptOptions o;
    o.on_iteration = [](const rcal::IterationInfo& info) { return info.iteration < 2; };
    rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    assert_true(r.termination == rcal::Termination::UserStop);
    assert_false(r.success());
    assert_int_equal(r.x.size(), 2);
    o = {};
    o.max_iterations = 1;
    r = rcal::solve_with_ipopt(p, o);
    assert_true(r.termination == rcal::Termination::MaxIterations);
}

void test_ipopt_stops_on_a_vanishing_cost_change(void**)
{
    // An optimality tolerance no double-precision cost can verify: the cost test ends
    // the solve as converged, at the reference minimum.
    const rcal_test::Arrowhead p(400);
    rcal::IpoptOptions o;
    o.tolerance = 1e-18;
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    expect_success(r);
    assert_true(r.termination == rcal::Termination::Converged);
    assert_true(r.message.find("cost") != std::string::npos);
    RCAL_ASSERT_NEAR((r.x - rcal_test::reference_gauss_newton(p)).cwiseAbs().maxCoeff(), 0, 1e-7, 0);
}

void test_ipopt_stops_when_the_next_step_is_below_the_resolution(void**)
{
    // The extrapolated test ends a fast-converging solve one iteration before the cost
    // test can (which needs to see the vanishing change), at the same minimum.
    const rcal_test::Arrowhead p(400);
    rcal::IpoptOptions o;
    o.tolerance = 1e-18;
    const rcal::SolveReport plain = rcal::solve_with_ipopt(p, o);
    o.extrapolated_tolerance = 1e-10;
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    expect_success(r);
    assert_true(r.termination == rcal::Termination::Converged);
    assert_true(r.message.find("extrapolated") != std::string::npos);
    assert_true(r.iterations < plain.iterations);
    RCAL_ASSERT_NEAR((r.x - rcal_test::reference_gauss_newton(p)).cwiseAbs().maxCoeff(), 0, 1e-7, 0);
    o.extrapolated_tolerance = -1.0;
    assert_true(rcal::solve_with_ipopt(p, o).termination == rcal::Termination::Failure);
}

void test_ipopt_passes_further_options_by_type(void**)
{
    rcal::IpoptOptions o;
    o.ipopt_options = {{"mumps_pivot_order", "0"}, {"bound_push", "0.001"}, {"nlp_scaling_method", "none"}};
    const rcal::SolveReport r = rcal::solve_with_ipopt(rcal_test::rosenbrock(), o);
    expect_success(r);
    for (const auto& bad : std::vector<std::pair<std::string, std::string>>{
             {"no_such_option", "1"}, {"max_iter", "ten"}, {"tol", "1e-8x"}, {"mu_strategy", "sometimes"}}) {
        o.ipopt_options = {bad};
        const rcal::SolveReport f = rcal::solve_with_ipopt(rcal_test::rosenbrock(), o);
        assert_true(f.termination == rcal::Termination::Failure);
        assert_true(f.message.find(bad.first) != std::string::npos);
    }
}

void test_ipopt_bad_input_is_a_failure_not_a_crash(void**)
{
    rcal_test::FnProblem p = rcal_test::rosenbrock();
    p.mutable_spec().lower[0] = 2.0;
    p.mutable_spec().upper[0] = 1.0;
    rcal::SolveReport r = rcal::solve_with_ipopt(p, {});
    assert_true(r.termination == rcal::Termination::Failure);
    assert_true(r.message.find("bounds") != std::string::npos);
    assert_int_equal(r.x.size(), 0);
    const rcal::SolveReport never;
    assert_true(never.termination == rcal::Termination::NotRun && !never.success());
    rcal::IpoptOptions o;
    o.tolerance = 0;
    r = rcal::solve_with_ipopt(rcal_test::rosenbrock(), o);
    assert_true(r.termination == rcal::Termination::Failure);
    // A residual that cannot be evaluated at the start.
    rcal::LeastSquaresSpec s(1);
    s.add_block(1, {0});
    const rcal_test::FnProblem nan_problem(s, [](size_t, const double*, double* res, double* J) {
        res[0] = NAN;
        if (J != nullptr) {
            J[0] = 1.0;
        }
    });
    r = rcal::solve_with_ipopt(nan_problem, {});
    assert_true(r.termination == rcal::Termination::EvaluationError);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ipopt_exponential_fit_recovers_the_parameters),
        cmocka_unit_test(test_ipopt_rosenbrock_reaches_the_valley_floor),
        cmocka_unit_test(test_ipopt_optimum_on_a_bound_stays_feasible),
        cmocka_unit_test(test_ipopt_arrowhead_matches_reference_gauss_newton),
        cmocka_unit_test(test_ipopt_is_silent_and_calls_back_every_iteration),
        cmocka_unit_test(test_ipopt_callback_can_stop_and_limits_hold),
        cmocka_unit_test(test_ipopt_stops_on_a_vanishing_cost_change),
        cmocka_unit_test(test_ipopt_stops_when_the_next_step_is_below_the_resolution),
        cmocka_unit_test(test_ipopt_passes_further_options_by_type),
        cmocka_unit_test(test_ipopt_bad_input_is_a_failure_not_a_crash),
    };
    return cmocka_run_group_tests_name("ipopt_adapter", tests, nullptr, nullptr);
}
