// The host's factor chain against closed forms, and its compiled chain against the
// firmware's FK (the issue's 1e-12 agreement, double build).
#include <cmath>
#include <random>

#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "rcal_test_robots.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kMdh = R"(name: mdh7
units: {length: mm, angle: deg}
convention: mdh
base: {xyz: [100, -50, 20], rpy: [3, -4, 30]}
joints:
  - {type: R, theta: 0, d: 340, a: 0, alpha: 0}
  - {type: R, theta: 0, d: 0, a: 0, alpha: -90}
  - {type: R, theta: 0, d: 400, a: 0, alpha: 90}
  - {type: P, theta: 10, d: 20, a: 30, alpha: 90}
  - {type: R, theta: 0, d: 400, a: 0, alpha: -90}
  - {type: R, theta: 0, d: 0, a: 0, alpha: 90}
  - {type: R, theta: 0, d: 126, a: 0, alpha: -90}
tool: {xyz: [10, 20, 30], rpy: [40, 50, 60]}
measure: pose
)";

const std::string kPlanar = rcal_test::planar_2r_yaml("position");

void test_chain_planar_matches_closed_form(void**)
{
    const rcal::Chain c = rcal::nominal_chain(rcal::parse_robot(kPlanar, "p"));
    Eigen::VectorXd q(2);
    q << 0.3, -1.1;
    const Eigen::Isometry3d T = c.fk(q);
    RCAL_ASSERT_NEAR(T.translation().x(), 0.7 * std::cos(0.3) + 0.4 * std::cos(0.3 - 1.1), 1e-15, 0);
    RCAL_ASSERT_NEAR(T.translation().y(), 0.7 * std::sin(0.3) + 0.4 * std::sin(0.3 - 1.1), 1e-15, 0);
}

void test_chain_compiled_fk_agrees_with_firmware_fk(void**)
{
    const rcal::Robot robot = rcal::parse_robot(kMdh, "mdh7.yaml");
    const rcal::Chain c = rcal::nominal_chain(robot);
    const rcal_model_t m = c.compile();
    assert_int_equal(rcal_model_validate(&m), RCAL_OK);
    assert_int_equal(m.joint_count, 7);
    assert_int_equal(m.joint_type[3], RCAL_JOINT_PRISMATIC);
    rcal_data_t data;
    rcal_data_init(&data, &m);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 200; ++k) {
        Eigen::VectorXd q(7);
        rcal_real_t qr[7];
        for (int i = 0; i < 7; ++i) {
            q[i] = (i == 3) ? u(rng) * 0.1 : u(rng);
            qr[i] = q[i];
        }
        const Eigen::Isometry3d want = c.fk(q);
        assert_int_equal(rcal_compute_fk(&m, &data, qr), RCAL_OK);
        const Eigen::Isometry3d got = rcal::from_firmware(data.world_T_tool);
        const double scale = want.translation().norm();
        for (int r = 0; r < 3; ++r) {
            RCAL_ASSERT_NEAR(got.translation()[r], want.translation()[r], 1e-12 * scale, 0);
            for (int col = 0; col < 3; ++col) {
                RCAL_ASSERT_NEAR(got.linear()(r, col), want.linear()(r, col), 1e-12, 0);
            }
        }
    }
}

void test_chain_parameters_add_to_their_factor(void**)
{
    rcal::Chain c = rcal::nominal_chain(rcal::parse_robot(kPlanar, "p"));
    // Give the second link length (Tx(a) of joint 2) a parameter.
    int found = 0;
    for (auto& f : c.factors) {
        if (f.kind == rcal::Factor::Kind::Trans && f.axis == rcal::Axis::X && std::abs(f.value - 0.4) < 1e-15) {
            f.param = 0;
            ++found;
        }
    }
    assert_int_equal(found, 1);
    assert_int_equal(c.param_count(), 1);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
    Eigen::VectorXd d(1);
    d << 0.05;
    RCAL_ASSERT_NEAR(c.fk(q, d).translation().x(), 1.15, 1e-15, 0);
    const rcal_model_t m = c.compile(d);
    RCAL_ASSERT_NEAR(m.link[2].p[0], 0.45, 1e-15, 0);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chain_planar_matches_closed_form),
        cmocka_unit_test(test_chain_compiled_fk_agrees_with_firmware_fk),
        cmocka_unit_test(test_chain_parameters_add_to_their_factor),
    };
    return cmocka_run_group_tests_name("chain", tests, nullptr, nullptr);
}
