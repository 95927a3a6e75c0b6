// The block least-squares layout and its Gauss-Newton assembly against a reference
// built from the residual blocks alone: gradient J^T r, the lower triangle
// of J^T J (arrowhead pattern with priors), the same bits on any thread count, and
// the Jacobian triplets.
#include <cmath>
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "fit/least_squares.hpp"
#include "rcal_test_lsq.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

// A random point near the start, so no entry is special.
Eigen::VectorXd near_start(const rcal::LeastSquaresProblem& p)
{
    rcal::Rng rng(77);
    Eigen::VectorXd x = p.spec().start;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        x[i] += 0.05 * rng.normal();
    }
    return x;
}

// The lower-triangle triplets as a dense symmetric matrix; checks row >= col and
// that no entry repeats.
Eigen::MatrixXd dense_hessian(const rcal::GaussNewton& gn, const std::vector<double>& values, const int n)
{
    std::vector<int> rows(gn.hessian_nonzeros());
    std::vector<int> cols(gn.hessian_nonzeros());
    gn.hessian_structure(rows.data(), cols.data());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXi seen = Eigen::MatrixXi::Zero(n, n);
    for (size_t e = 0; e < rows.size(); ++e) {
        assert_true(rows[e] >= cols[e]);
        assert_int_equal(seen(rows[e], cols[e]), 0);
        seen(rows[e], cols[e]) = 1;
        H(rows[e], cols[e]) = values[e];
        H(cols[e], rows[e]) = values[e];
    }
    return H;
}

void test_least_squares_block_jacobian_matches_finite_differences(void**)
{
    // The test problem itself: its analytic block Jacobians against central differences.
    const rcal_test::Arrowhead p(20);
    const Eigen::VectorXd x = near_start(p);
    Eigen::VectorXd r;
    Eigen::SparseMatrix<double> Js;
    rcal_test::reference_system(p, x, r, Js);
    const Eigen::MatrixXd J(Js);
    const double h = 1e-6;
    for (Eigen::Index v = 0; v < x.size(); ++v) {
        Eigen::VectorXd xp = x;
        Eigen::VectorXd xm = x;
        xp[v] += h;
        xm[v] -= h;
        Eigen::VectorXd rp;
        Eigen::VectorXd rm;
        Eigen::SparseMatrix<double> unused;
        rcal_test::reference_system(p, xp, rp, unused);
        rcal_test::reference_system(p, xm, rm, unused);
        const Eigen::VectorXd fd = (rp - rm) / (2 * h);
        RCAL_ASSERT_NEAR((fd - J.col(v)).norm(), 0, 1e-7, 0);
    }
}

// Gradient and Hessian of linearize against the reference's J^T r and J^T J.
void check_normal_equations(const rcal::LeastSquaresProblem& p)
{
    const rcal::LeastSquaresSpec& s = p.spec();
    const rcal::GaussNewton gn(p, 2);
    const Eigen::VectorXd x = near_start(p);
    double cost = 0.0;
    std::vector<double> g(static_cast<size_t>(s.variable_count));
    std::vector<double> h(gn.hessian_nonzeros());
    assert_true(gn.linearize(x.data(), &cost, g.data(), h.data()));
    Eigen::VectorXd r;
    Eigen::SparseMatrix<double> J;
    rcal_test::reference_system(p, x, r, J);
    RCAL_ASSERT_NEAR(cost, 0.5 * r.squaredNorm(), 0, 1e-13);
    const Eigen::VectorXd g_ref = J.transpose() * r;
    RCAL_ASSERT_VEC_NEAR(g.data(), g_ref.data(), g.size(), 1e-12, 1e-12);
    const Eigen::MatrixXd H_ref(Eigen::SparseMatrix<double>(J.transpose() * J));
    const Eigen::MatrixXd H = dense_hessian(gn, h, s.variable_count);
    RCAL_ASSERT_NEAR((H - H_ref).cwiseAbs().maxCoeff(), 0, 1e-11, 0);
}

void test_least_squares_sparse_globals_assemble_block_by_block(void**)
{
    // Blocks that see 2 of 8 globals: the corner holds only the coupled pairs
    // (g, g + 3 mod 8, and the diagonal), assembled block by block.
    const rcal_test::FnProblem p = rcal_test::sparse_globals(600);
    const rcal::GaussNewton gn(p);
    assert_int_equal(gn.hessian_nonzeros(), 8 + 8 + 600 * 3);
    check_normal_equations(p);
}

void test_least_squares_normal_equations_match_the_reference(void**)
{
    const rcal_test::Arrowhead p(300);  // two chunks of blocks
    check_normal_equations(p);
    const rcal::LeastSquaresSpec& s = p.spec();
    const rcal::GaussNewton gn(p, 1);
    // 3x3 global corner (6) + per block 1 local x its globals + 1 diagonal.
    size_t expect = 6;
    for (size_t b = 0; b < s.block_count(); ++b) {
        expect += static_cast<size_t>(s.block_global_count(b)) + 1;
    }
    assert_int_equal(gn.hessian_nonzeros(), expect);
    // cost() alone agrees with linearize's cost.
    const Eigen::VectorXd x = near_start(p);
    double cost = 0.0;
    double c2 = 0.0;
    std::vector<double> g(static_cast<size_t>(s.variable_count));
    std::vector<double> h(gn.hessian_nonzeros());
    assert_true(gn.linearize(x.data(), &cost, g.data(), h.data()));
    assert_true(gn.cost(x.data(), &c2));
    RCAL_ASSERT_NEAR(c2, cost, 0, 1e-14);
}

void check_thread_independence(const rcal::LeastSquaresProblem& p)
{
    const Eigen::VectorXd x = near_start(p);
    const auto n = static_cast<size_t>(p.spec().variable_count);
    std::vector<std::vector<double>> g(3, std::vector<double>(n));
    std::vector<std::vector<double>> h;
    double cost[3] = {0, 0, 0};
    const int threads[3] = {1, 2, 5};
    for (int i = 0; i < 3; ++i) {
        const rcal::GaussNewton gn(p, threads[i]);
        h.emplace_back(gn.hessian_nonzeros());
        assert_true(gn.linearize(x.data(), &cost[i], g[static_cast<size_t>(i)].data(), h.back().data()));
    }
    for (size_t i = 1; i < 3; ++i) {
        assert_true(std::memcmp(&cost[0], &cost[i], sizeof(double)) == 0);
        assert_true(g[0] == g[i]);
        assert_true(h[0] == h[i]);
    }
}

void test_least_squares_threads_give_the_same_bits(void**)
{
    check_thread_independence(rcal_test::Arrowhead(1000));
    check_thread_independence(rcal_test::sparse_globals(1000));
}

void test_least_squares_jacobian_triplets_match_the_dense_jacobian(void**)
{
    const rcal_test::Arrowhead p(30);
    const rcal::GaussNewton gn(p);
    const Eigen::VectorXd x = near_start(p);
    Eigen::VectorXd r;
    std::vector<int> rows;
    std::vector<int> cols;
    std::vector<double> values;
    assert_true(gn.jacobian_triplets(x.data(), r, rows, cols, values));
    Eigen::VectorXd r_ref;
    Eigen::SparseMatrix<double> J_sparse;
    rcal_test::reference_system(p, x, r_ref, J_sparse);
    const Eigen::MatrixXd J_ref(J_sparse);
    assert_int_equal(r.size(), r_ref.size());
    RCAL_ASSERT_NEAR((r - r_ref).norm(), 0, 0, 0);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(J_ref.rows(), J_ref.cols());
    for (size_t e = 0; e < rows.size(); ++e) {
        J(rows[e], cols[e]) += values[e];
    }
    RCAL_ASSERT_NEAR((J - J_ref).norm(), 0, 0, 0);
}

// dense_jacobian on a problem without locals, some blocks over every global and some
// over two of three (zero columns to fill): the residuals are the blocks' own, the
// Jacobian central differences of them, the bits the same on any thread count; a
// problem with locals is refused.
void test_least_squares_dense_jacobian_matches_finite_differences(void**)
{
    rcal::LeastSquaresSpec s(3);
    const int B = 600;  // three chunks of blocks
    for (int b = 0; b < B; ++b) {
        s.add_block(2, b % 2 == 0 ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 2});
    }
    const rcal_test::FnProblem p(s, [](const size_t b, const double* x, double* r, double* J) {
        const double t = 0.01 * static_cast<double>(b);
        if (b % 2 == 0) {
            r[0] = std::sin(x[0] * t) + x[1] * x[2] * t - 0.3;
            r[1] = x[0] * x[0] - std::cos(x[2] + t);
            if (J != nullptr) {
                const double row0[3] = {t * std::cos(x[0] * t), x[2] * t, x[1] * t};
                const double row1[3] = {2 * x[0], 0.0, std::sin(x[2] + t)};
                std::copy(row0, row0 + 3, J);
                std::copy(row1, row1 + 3, J + 3);
            }
        } else {
            r[0] = x[0] * x[2] - t;
            r[1] = std::exp(0.5 * x[2]) - x[0] * t;
            if (J != nullptr) {
                const double rows[4] = {x[2], x[0], -t, 0.5 * std::exp(0.5 * x[2])};
                std::copy(rows, rows + 4, J);
            }
        }
    });
    const Eigen::Vector3d x(0.4, -0.7, 1.1);
    const auto rows = static_cast<Eigen::Index>(s.residual_count());
    const auto residuals_at = [&](const Eigen::Vector3d& at) {
        Eigen::VectorXd r(rows);
        for (size_t b = 0; b < s.block_count(); ++b) {
            assert_true(p.evaluate_block(b, at.data(), r.data() + s.residual_begin[b], nullptr));
        }
        return r;
    };
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    std::vector<Eigen::VectorXd> r(3, Eigen::VectorXd(rows));
    std::vector<RowMajor> J(3, RowMajor::Constant(rows, 3, 99.0));
    const int threads[3] = {1, 2, 5};
    for (int i = 0; i < 3; ++i) {
        const rcal::GaussNewton gn(p, threads[i]);
        assert_true(gn.dense_jacobian(x.data(), r[static_cast<size_t>(i)].data(), J[static_cast<size_t>(i)].data()));
    }
    RCAL_ASSERT_NEAR((r[0] - residuals_at(x)).norm(), 0, 0, 0);
    const double h = 1e-6;
    for (Eigen::Index v = 0; v < 3; ++v) {
        Eigen::Vector3d xp = x;
        Eigen::Vector3d xm = x;
        xp[v] += h;
        xm[v] -= h;
        const Eigen::VectorXd fd = (residuals_at(xp) - residuals_at(xm)) / (2 * h);
        RCAL_ASSERT_NEAR((fd - J[0].col(v)).lpNorm<Eigen::Infinity>(), 0, 1e-8, 0);
    }
    for (Eigen::Index row = 0; row < rows; ++row) {
        if ((row / 2) % 2 == 1) {
            RCAL_ASSERT_NEAR(J[0](row, 1), 0, 0, 0);  // the global the odd blocks do not see
        }
    }
    for (size_t i = 1; i < 3; ++i) {
        assert_true(std::memcmp(r[0].data(), r[i].data(), sizeof(double) * static_cast<size_t>(rows)) == 0);
        assert_true(std::memcmp(J[0].data(), J[i].data(), sizeof(double) * static_cast<size_t>(rows * 3)) == 0);
    }
    const rcal_test::Arrowhead with_locals(10);
    const rcal::GaussNewton gn(with_locals);
    Eigen::VectorXd rl(with_locals.spec().residual_count());
    RowMajor Jl(with_locals.spec().residual_count(), with_locals.spec().global_count);
    bool refused = false;
    try {
        gn.dense_jacobian(near_start(with_locals).data(), rl.data(), Jl.data());
    } catch (const std::logic_error&) {
        refused = true;
    }
    assert_true(refused);
}

void test_least_squares_spec_validation_names_the_fault(void**)
{
    std::string why;
    rcal::LeastSquaresSpec s(2);
    s.add_block(1, {0, 1});
    assert_true(s.validate(&why));
    rcal::LeastSquaresSpec bad = s;
    bad.add_block(1, {1, 0});
    assert_false(bad.validate(&why));
    assert_true(why.find("not increasing") != std::string::npos);
    bad = s;
    bad.add_block(1, {2});
    assert_false(bad.validate(&why));
    bad = s;
    bad.lower[0] = 1.0;
    bad.upper[0] = 0.0;
    assert_false(bad.validate(&why));
    assert_true(why.find("bounds") != std::string::npos);
    bad = s;
    bad.start[1] = NAN;
    assert_false(bad.validate(&why));
    bad = s;
    bad.set_prior(0, 0.0, 0.0);
    assert_false(bad.validate(&why));
    assert_true(why.find("prior") != std::string::npos);
    bad = s;
    bad.add_block(0, {0});
    assert_false(bad.validate(&why));
    assert_false(rcal::LeastSquaresSpec(0).validate(&why));
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_least_squares_block_jacobian_matches_finite_differences),
        cmocka_unit_test(test_least_squares_normal_equations_match_the_reference),
        cmocka_unit_test(test_least_squares_sparse_globals_assemble_block_by_block),
        cmocka_unit_test(test_least_squares_threads_give_the_same_bits),
        cmocka_unit_test(test_least_squares_jacobian_triplets_match_the_dense_jacobian),
        cmocka_unit_test(test_least_squares_dense_jacobian_matches_finite_differences),
        cmocka_unit_test(test_least_squares_spec_validation_names_the_fault),
    };
    return cmocka_run_group_tests_name("least_squares", tests, nullptr, nullptr);
}
