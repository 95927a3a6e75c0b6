// The identification rows of Sec. 9 against the firmware's geometric Jacobian (a
// joint offset's column is the joint's own Jacobian column), the elimination on a
// chain with known redundancy, and the deterministic sampling.
#include <cmath>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "model/chain.hpp"
#include "model/identifiability.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "rcal_test.h"  // last: see its comment

namespace {

// An arm with a prismatic joint (the Stanford arm of the chapter's Sec. 10).
rcal::Robot arm() { return rcal::load_robot("tests/data/robots/stanford.yaml"); }

// The nominal chain with an offset parameter right after each joint's motion:
// parameter j then moves exactly like joint j.
rcal::Chain chain_with_offsets(const rcal::Robot& robot)
{
    const rcal::Chain nom = rcal::nominal_chain(robot);
    rcal::Chain c;
    c.joint_types = nom.joint_types;
    for (const rcal::Factor& f : nom.factors) {
        c.factors.push_back(f);
        if (f.kind == rcal::Factor::Kind::Joint) {
            const bool rev = nom.joint_types[static_cast<size_t>(f.joint)] == rcal::JointType::Revolute;
            c.factors.push_back(rev ? rcal::Factor::rot(rcal::Axis::Z, 0.0, f.joint)
                                    : rcal::Factor::trans(rcal::Axis::Z, 0.0, f.joint));
        }
    }
    return c;
}

void test_sample_configurations_within_limits_and_repeatable(void**)
{
    const rcal::Robot robot = arm();
    const auto a = rcal::sample_configurations(robot, 50, 7);
    const auto b = rcal::sample_configurations(robot, 50, 7);
    assert_int_equal(a.size(), 50);
    for (size_t k = 0; k < a.size(); ++k) {
        for (int i = 0; i < robot.joint_count(); ++i) {
            const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
            assert_true(a[k][i] >= j.lower && a[k][i] < j.upper);
            assert_true(a[k][i] == b[k][i]);
        }
    }
}

void test_rows_of_joint_offsets_equal_firmware_jacobian(void**)
{
    const rcal::Robot robot = arm();
    const rcal::Chain c = chain_with_offsets(robot);
    const int n = robot.joint_count();
    const rcal::ParamFrames f = rcal::param_frames(c, n, 6, Eigen::VectorXd());
    rcal_data_t data;
    rcal_data_init(&data, &f.model);
    for (const Eigen::VectorXd& q : rcal::sample_configurations(robot, 20, 11)) {
        rcal_real_t qr[RCAL_MAX_JOINTS];
        for (int i = 0; i < n; ++i) {
            qr[i] = q[i];
        }
        assert_int_equal(rcal_compute_jacobian(&f.model, &data, qr), RCAL_OK);
        double rows[6 * 6];
        rcal::identification_rows(f, data, rows);
        for (int r = 0; r < 6; ++r) {
            for (int j = 0; j < n; ++j) {
                RCAL_ASSERT_NEAR(rows[r * n + j], data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + j], 1e-12, 0);
            }
        }
        // G = 5 and 3 pick rows of the same motion: the point rows, then the rotation
        // seen about the tool's x and y axes.
        rcal::ParamFrames f5 = f;
        f5.G = 5;
        double rows5[5 * 6];
        rcal::identification_rows(f5, data, rows5);
        const Eigen::Isometry3d T = rcal::from_firmware(data.world_T_tool);
        for (int j = 0; j < n; ++j) {
            const Eigen::Vector3d w(rows[3 * n + j], rows[4 * n + j], rows[5 * n + j]);
            for (int r = 0; r < 3; ++r) {
                RCAL_ASSERT_NEAR(rows5[r * n + j], rows[r * n + j], 1e-15, 0);
            }
            RCAL_ASSERT_NEAR(rows5[3 * n + j], w.dot(T.linear().col(0)), 1e-14, 0);
            RCAL_ASSERT_NEAR(rows5[4 * n + j], w.dot(T.linear().col(1)), 1e-14, 0);
        }
    }
}

void test_eliminate_drops_a_duplicate_and_an_unseen_column(void**)
{
    // Parameters 0..5 are the joint offsets; 6 rotates about joint 1's axis again,
    // right after its offset: the same column as 0. Parameter 7 turns the tool about
    // its own point: seen in the pose (G = 6), invisible to the position (G = 3).
    const rcal::Robot robot = arm();
    rcal::Chain c = chain_with_offsets(robot);
    size_t at = 0;
    while (c.factors[at].param != 0) {
        ++at;
    }
    c.factors.insert(c.factors.begin() + static_cast<long>(at) + 1, rcal::Factor::rot(rcal::Axis::Z, 0.0, 6));
    c.factors.push_back(rcal::Factor::rot(rcal::Axis::X, 0.0, 7));
    const auto qs = rcal::sample_configurations(robot, 60, 3);
    const double L = rcal::length_scale(robot);
    const std::vector<int> order = {0, 1, 2, 3, 4, 5, 6, 7};
    const rcal::ParamFrames f6 = rcal::param_frames(c, 8, 6, Eigen::VectorXd());
    const rcal::ColumnElimination e = rcal::eliminate_columns(f6, order, qs, L);
    assert_int_equal(e.rank, 7);
    assert_true(e.dead[6]);
    assert_int_equal(e.relation[6].size(), 1);
    assert_int_equal(e.relation[6][0].param, 0);
    RCAL_ASSERT_NEAR(e.relation[6][0].coefficient, 1.0, 1e-12, 0);
    assert_false(e.dead[7]);
    // In the opposite order the later duplicate goes instead.
    const rcal::ColumnElimination r =
        rcal::eliminate_columns(f6, {6, 1, 2, 3, 4, 5, 0, 7}, qs, L);
    assert_true(r.dead[0]);
    assert_false(r.dead[6]);
    const rcal::ParamFrames f3 = rcal::param_frames(c, 8, 3, Eigen::VectorXd());
    const rcal::ColumnElimination p = rcal::eliminate_columns(f3, order, qs, L);
    assert_true(p.dead[7]);
    assert_true(p.column_norm[7] == 0.0);
    assert_true(p.relation[7].empty());
}

// n numbers uniform in [-1, 1).
Eigen::VectorXd random_vector(rcal::Rng& rng, const Eigen::Index n)
{
    return Eigen::VectorXd::NullaryExpr(n, [&rng] { return 2.0 * rng.uniform() - 1.0; });
}

// The fixed-order rank-revealing QR (moved here from the SPQR layer, with its tests)
// against constructed truth: columns made dependent on known earlier ones.
void test_fixed_order_qr_dead_columns_in_given_order_and_relations(void**)
{
    rcal::Rng rng(1);
    const Eigen::VectorXd a = random_vector(rng, 30);
    const Eigen::VectorXd b = random_vector(rng, 30);
    const Eigen::VectorXd c = random_vector(rng, 30);
    Eigen::MatrixXd A(30, 7);
    A << a, b, 2 * a - b, c, Eigen::VectorXd::Zero(30), a + c, b.normalized();
    const rcal::FixedOrderQr r = rcal::fixed_order_qr(A, 1e-10, true);
    assert_int_equal(r.live.size(), 3);
    const bool want[7] = {false, false, true, false, true, true, true};
    for (int j = 0; j < 7; ++j) {
        assert_int_equal(r.dead[static_cast<size_t>(j)], want[j]);
    }
    // The relations, by construction: 2a - b, 0, a + c and b / |b| on the live a, b, c.
    const double rel[4][3] = {{2, -1, 0}, {0, 0, 0}, {1, 0, 1}, {0, 1 / b.norm(), 0}};
    const int dead_col[4] = {2, 4, 5, 6};
    for (int k = 0; k < 4; ++k) {
        const size_t j = static_cast<size_t>(dead_col[k]);
        assert_int_equal(r.coefficients[j].size(), 3);
        for (Eigen::Index i = 0; i < 3; ++i) {
            RCAL_ASSERT_NEAR(r.coefficients[j][i], rel[k][i], 1e-12, 0);
        }
        RCAL_ASSERT_NEAR(r.residual[j], 0.0, 1e-12, 0);
    }
    assert_int_equal(r.coefficients[0].size(), 0);
    // The order decides which one goes: the combination first, then its parts.
    Eigen::MatrixXd B(30, 3);
    B << a + b, a, b;
    const rcal::FixedOrderQr s = rcal::fixed_order_qr(B, 1e-10, false);
    assert_int_equal(s.live.size(), 2);
    assert_false(s.dead[0]);
    assert_false(s.dead[1]);
    assert_true(s.dead[2]);
}

void test_fixed_order_qr_tolerance_separates_near_dependence(void**)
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
    const rcal::FixedOrderQr kept = rcal::fixed_order_qr(A, 1e-8, false);
    assert_false(kept.dead[2]);
    const rcal::FixedOrderQr dropped = rcal::fixed_order_qr(A, 1e-5, true);
    assert_true(dropped.dead[2]);
    // What the relation a + b leaves is the 1e-6 e put in.
    RCAL_ASSERT_NEAR(dropped.residual[2], 1e-6, 1e-15, 0);
    RCAL_ASSERT_NEAR(dropped.coefficients[2][0], 1.0, 1e-12, 0);
    RCAL_ASSERT_NEAR(dropped.coefficients[2][1], 1.0, 1e-12, 0);
}

// Columns each far beyond the tolerance from the span of those before them can still
// be nearly dependent together (a Kahan-like set: column j = e_j - sum_{i<j} e_i, made
// unit, each at least 1/sqrt(14) from the span before it, yet the fourteen of them have
// a smallest singular value under 1e-3: the inverse's entries grow as 2^(j-i)). With sigma_floor the kept set's smallest singular
// value (by an independent SVD) stays above the floor, and each column it drops would
// have brought the kept set to the floor or below.
double smallest_singular_value_of(const Eigen::MatrixXd& A, const std::vector<Eigen::Index>& cols)
{
    Eigen::MatrixXd S(A.rows(), static_cast<Eigen::Index>(cols.size()));
    for (size_t k = 0; k < cols.size(); ++k) {
        S.col(static_cast<Eigen::Index>(k)) = A.col(cols[k]);
    }
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(S).singularValues();
    return sv(sv.size() - 1);
}

void test_fixed_order_qr_sigma_floor_breaks_a_joint_near_dependence(void**)
{
    const Eigen::Index n = 14;
    rcal::Rng rng(3);
    // An orthonormal basis of 30-space from a random matrix, so the columns are not
    // aligned with the coordinate axes.
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::NullaryExpr(
                                  30, 30, [&rng]() { return rng.normal(); }))
                                  .householderQ();
    Eigen::MatrixXd A(30, n);
    for (Eigen::Index j = 0; j < n; ++j) {
        Eigen::VectorXd c = Q.col(j);
        for (Eigen::Index i = 0; i < j; ++i) {
            c -= Q.col(i);
        }
        A.col(j) = c.normalized();
    }
    std::vector<Eigen::Index> all;
    for (Eigen::Index j = 0; j < n; ++j) {
        all.push_back(j);
    }
    const double tol = 1e-2;
    const double floor = 2e-3;
    assert_true(smallest_singular_value_of(A, all) < floor);
    const rcal::FixedOrderQr plain = rcal::fixed_order_qr(A, tol, false);
    assert_int_equal(plain.live.size(), n);  // no column within tol of the span before it
    const rcal::FixedOrderQr guarded = rcal::fixed_order_qr(A, tol, true, floor);
    assert_true(guarded.live.size() < static_cast<size_t>(n));
    assert_true(guarded.live.size() >= 2);
    assert_true(smallest_singular_value_of(A, guarded.live) > floor);
    for (Eigen::Index j = 0; j < n; ++j) {
        if (guarded.dead[static_cast<size_t>(j)]) {
            std::vector<Eigen::Index> with = guarded.live;
            with.push_back(j);
            assert_true(smallest_singular_value_of(A, with) <= floor * (1 + 1e-6));
        }
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sample_configurations_within_limits_and_repeatable),
        cmocka_unit_test(test_rows_of_joint_offsets_equal_firmware_jacobian),
        cmocka_unit_test(test_eliminate_drops_a_duplicate_and_an_unseen_column),
        cmocka_unit_test(test_fixed_order_qr_dead_columns_in_given_order_and_relations),
        cmocka_unit_test(test_fixed_order_qr_tolerance_separates_near_dependence),
        cmocka_unit_test(test_fixed_order_qr_sigma_floor_breaks_a_joint_near_dependence),
    };
    return cmocka_run_group_tests_name("identifiability", tests, nullptr, nullptr);
}
