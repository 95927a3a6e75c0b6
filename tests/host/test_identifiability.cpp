// The identification rows of Sec. 9 against the firmware's geometric Jacobian (a
// joint offset's column is the joint's own Jacobian column), the elimination on a
// chain with known redundancy, and the deterministic sampling.
#include <cmath>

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

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sample_configurations_within_limits_and_repeatable),
        cmocka_unit_test(test_rows_of_joint_offsets_equal_firmware_jacobian),
        cmocka_unit_test(test_eliminate_drops_a_duplicate_and_an_unseen_column),
    };
    return cmocka_run_group_tests_name("identifiability", tests, nullptr, nullptr);
}
