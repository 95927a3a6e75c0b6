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
        cmocka_unit_test(test_sparse_basic_solution_recovers_known_x),
        cmocka_unit_test(test_sparse_min_norm_matches_closed_form),
        cmocka_unit_test(test_sparse_bad_sizes_throw),
    };
    return cmocka_run_group_tests_name("sparse", tests, nullptr, nullptr);
}
