// The SuiteSparseQR layer against constructed truth: columns made dependent on known
// earlier ones, a consistent system with a known solution, and the closed-form
// minimum-norm solution of an underdetermined system.
#include <cmath>

#include "util/errors.hpp"
#include "util/random.hpp"
#include "util/sparse.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

Eigen::VectorXd random_vector(rcal::Rng& rng, const Eigen::Index n)
{
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        v[i] = 2.0 * rng.uniform() - 1.0;
    }
    return v;
}

void test_sparse_dependent_columns_are_dead_in_given_order(void**)
{
    rcal::Rng rng(1);
    const Eigen::VectorXd a = random_vector(rng, 30);
    const Eigen::VectorXd b = random_vector(rng, 30);
    const Eigen::VectorXd c = random_vector(rng, 30);
    Eigen::MatrixXd A(30, 7);
    A << a, b, 2 * a - b, c, Eigen::VectorXd::Zero(30), a + c, b.normalized();
    rcal::SparseQr qr;
    const rcal::RankReport r = qr.rank_fixed_order(rcal::sparse_from_dense(A), 1e-10);
    assert_int_equal(r.rank, 3);
    const bool want[7] = {false, false, true, false, true, true, true};
    for (int j = 0; j < 7; ++j) {
        assert_int_equal(r.dead[static_cast<size_t>(j)], want[j]);
    }
    // The order decides which one goes: the combination first, then its parts.
    Eigen::MatrixXd B(30, 3);
    B << a + b, a, b;
    const rcal::RankReport s = qr.rank_fixed_order(rcal::sparse_from_dense(B), 1e-10);
    assert_int_equal(s.rank, 2);
    assert_false(s.dead[0]);
    assert_false(s.dead[1]);
    assert_true(s.dead[2]);
}

void test_sparse_tolerance_separates_near_dependence(void**)
{
    rcal::Rng rng(2);
    const Eigen::VectorXd a = random_vector(rng, 40).normalized();
    const Eigen::VectorXd b = random_vector(rng, 40).normalized();
    // A unit vector orthogonal to span(a, b) (Gram-Schmidt), so a + b + 1e-6 e lies
    // exactly 1e-6 from that span.
    const Eigen::VectorXd b1 = (b - a.dot(b) * a).normalized();
    Eigen::VectorXd e = random_vector(rng, 40);
    e -= a.dot(e) * a;
    e -= b1.dot(e) * b1;
    e.normalize();
    Eigen::MatrixXd A(40, 3);
    A << a, b, (a + b + 1e-6 * e).eval();
    rcal::SparseQr qr;
    assert_false(qr.rank_fixed_order(rcal::sparse_from_dense(A), 1e-8).dead[2]);
    assert_true(qr.rank_fixed_order(rcal::sparse_from_dense(A), 1e-5).dead[2]);
}

void test_sparse_basic_solution_recovers_known_x(void**)
{
    rcal::Rng rng(3);
    Eigen::MatrixXd A(25, 4);
    for (int j = 0; j < 4; ++j) {
        A.col(j) = random_vector(rng, 25);
    }
    A(3, 2) = 0.0;  // some structural zeros
    A(7, 0) = 0.0;
    Eigen::MatrixXd X0(4, 2);
    X0 << 1, -2, 0.5, 3, -4, 0.25, 2, 1;
    rcal::SparseQr qr;
    const rcal::LeastSquares ls = qr.solve_basic(rcal::sparse_from_dense(A), A * X0, 1e-12);
    assert_int_equal(ls.rank, 4);
    RCAL_ASSERT_VEC_NEAR(ls.x.data(), X0.data(), 8, 1e-12, 0);

    // Rank deficient: the dead third column's unknown is set to zero.
    Eigen::MatrixXd D(25, 3);
    D << A.col(0), A.col(1), (A.col(0) + A.col(1)).eval();
    const Eigen::MatrixXd rhs = A.col(0) + 2 * A.col(1);
    const rcal::LeastSquares basic = qr.solve_basic(rcal::sparse_from_dense(D), rhs, 1e-10);
    assert_int_equal(basic.rank, 2);
    const double want[3] = {1, 2, 0};
    RCAL_ASSERT_VEC_NEAR(basic.x.data(), want, 3, 1e-12, 0);
}

void test_sparse_min_norm_matches_closed_form(void**)
{
    // x = A' (A A')^-1 b for A = [1 0 1; 0 1 1], b = [1; 1]: (1/3, 1/3, 2/3).
    Eigen::MatrixXd A(2, 3);
    A << 1, 0, 1, 0, 1, 1;
    const Eigen::MatrixXd b = Eigen::Vector2d(1, 1);
    rcal::SparseQr qr;
    const rcal::LeastSquares ls = qr.solve_min_norm(rcal::sparse_from_dense(A), b, -1);
    const double want[3] = {1.0 / 3, 1.0 / 3, 2.0 / 3};
    RCAL_ASSERT_VEC_NEAR(ls.x.data(), want, 3, 1e-14, 0);
}

void test_sparse_bad_sizes_throw(void**)
{
    rcal::SparseQr qr;
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
    bool threw = false;
    try {
        (void)qr.solve_basic(rcal::sparse_from_dense(A), Eigen::MatrixXd::Zero(4, 1), 0);
    } catch (const rcal::ComputeError&) {
        threw = true;
    }
    assert_true(threw);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sparse_dependent_columns_are_dead_in_given_order),
        cmocka_unit_test(test_sparse_tolerance_separates_near_dependence),
        cmocka_unit_test(test_sparse_basic_solution_recovers_known_x),
        cmocka_unit_test(test_sparse_min_norm_matches_closed_form),
        cmocka_unit_test(test_sparse_bad_sizes_throw),
    };
    return cmocka_run_group_tests_name("sparse", tests, nullptr, nullptr);
}
